# Head-on (COLREG Rule 14): a KCS autopilot ship on the reciprocal course.  Both ships should alter course to
# starboard and pass port to port; the target does so with the COLREG-aware avoider.
# v2 (0.2, issue 11): scenario format 2, where `avoid: true` is the land-aware SB-MPC v2 (format 1's
# `true` was the old planner, now `sbmpc-v1`), so the target's manoeuvre changes.  v1 stays unchanged.
format_version: 2
id: head-on-v2
description: Head-on encounter (Rule 14) with an avoiding autopilot ship on the reciprocal course.
tags: [colregs, head-on, rule-14]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[40 L, 0 L]]
  - name: target
    type: kcs
    control: autopilot
    avoid: true
    position: [40 L, 0 L]
    heading: 180 deg
    speed: 1 U
    route: [[0 L, 0 L], [-10 L, 0 L]]

termination:
  success_radius: 0.5 L
  time_limit: 60 L/U     # 40 L at 1 U plus room for the manoeuvre
