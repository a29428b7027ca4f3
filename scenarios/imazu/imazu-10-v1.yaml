# Imazu problem, case 10 (Imazu 1987; numeric definition of Sawada, Sato & Majima 2021, J Mar Sci Technol
# 26:509-524, Table 4, in two independent public transcriptions that agree).  Geometry in ship lengths: the
# table's NM values x 8 (6 NM -> 48 L; a scaling of the geometry, not a unit conversion).  Own ship from
# (-48 L, 0) heading north at 1 U to (+48 L, 0); targets at constant velocity (1 U or 0.7 U of the
# reference KCS) on straight collision courses: every ship reaches the origin at t = 48 L/U.
# Own ship's role per target at t = 0 (two-angle scheme, head-on +-5 deg): CR-GW, CR-SO.
format_version: 2
id: imazu-10-v1
description: "Imazu case 10: 2 target(s), own ship's roles CR-GW, CR-SO."
tags: [imazu, targets-2]
units: {length: L, speed: U, angle: deg}   # bare numbers: ship lengths, design speeds of KCS, degrees

vessels:
  - {name: own, type: kcs, control: agent, position: [-48, 0], heading: 0, speed: 1, route: [[48, 0]]}
  - {name: target1, type: kcs, control: constant, position: [0, 48], heading: -90, speed: 1}
  - {name: target2, type: kcs, control: constant, position: [-46.368, -12.424], heading: 15, speed: 1}

termination:
  time_limit: 120 L/U   # 96 L/U to the goal at 1 U, plus the avoidance manoeuvres
