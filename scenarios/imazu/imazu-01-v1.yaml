# Imazu problem, case 1 (Imazu 1987; numeric definition of Sawada, Sato & Majima 2021, J Mar Sci Technol
# 26:509-524, Table 4, in two independent public transcriptions that agree).  Geometry in ship lengths: the
# table's NM values x 8 (6 NM -> 48 L; a scaling of the geometry, not a unit conversion).  Own ship from
# (-48 L, 0) heading north at 1 U to (+48 L, 0); targets at constant velocity (1 U or 0.7 U of the
# reference KCS) on straight collision courses: every ship reaches the origin at t = 48 L/U.
# Own ship's role per target at t = 0 (two-angle scheme, head-on +-5 deg): HO.
format_version: 2
id: imazu-01-v1
description: "Imazu case 1: 1 target(s), own ship's roles HO."
tags: [imazu, targets-1]
units: {length: L, speed: U, angle: deg}   # bare numbers: ship lengths, design speeds of KCS, degrees

vessels:
  - {name: own, type: kcs, control: agent, position: [-48, 0], heading: 0, speed: 1, route: [[48, 0]]}
  - {name: target1, type: kcs, control: constant, position: [48, 0], heading: 180, speed: 1}

termination:
  time_limit: 120 L/U   # 96 L/U to the goal at 1 U, plus the avoidance manoeuvres
