# Head-on (COLREG Rule 14) in a rough sea: a JONSWAP sea of significant height 4 m and peak period 10 s (sea state
# 6) from the north, head seas for the own ship and following seas for the target.  The geometry is head-on-v1's.
# The added resistance slows the own ship at its fixed rpm (the target's speed hardly changes: following-sea added
# resistance is neglected), so the encounter happens north of the calm-water meeting point and the agent has less
# speed, and so less rudder force, to alter course with.  Both ships are kcs-mmg-standard, valid at the reduced
# speed.
# v2 (0.2, issue 11): scenario format 2, where `avoid: true` is the land-aware SB-MPC v2 (format 1's
# `true` was the old planner, now `sbmpc-v1`), so the target's manoeuvre changes.  v1 stays unchanged.
format_version: 2
id: head-on-head-seas-v2
description: Head-on encounter (Rule 14) in head seas (Hs 4 m, Tp 10 s) with an avoiding autopilot ship.
tags: [weather, waves, colregs, head-on, rule-14]

environment:
  waves: {significant_height: 4 m, peak_period: 10 s, from: 0 deg}   # from the north: the own ship's head seas

vessels:
  - name: own
    type: kcs-mmg-standard
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[40 L, 0 L]]
  - name: target
    type: kcs-mmg-standard
    control: autopilot
    avoid: true
    position: [40 L, 0 L]
    heading: 180 deg
    speed: 1 U
    route: [[0 L, 0 L], [-10 L, 0 L]]

termination:
  success_radius: 0.5 L
  time_limit: 70 L/U     # 40 L at the reduced speed plus room for the manoeuvre
