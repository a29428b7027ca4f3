# Crossing, own ship stands on (COLREG Rule 17): the target approaches from the port side on a collision course
# (both reach (20 L, 0) at t = 20 L/U) and gives way with the COLREG-aware avoider; the agent should keep course
# and speed, and act only if the give-way ship fails to.
# v2 (0.2, issue 11): scenario format 2, where `avoid: true` is the land-aware SB-MPC v2 (format 1's
# `true` was the old planner, now `sbmpc-v1`), so the give-way target's manoeuvre changes.  v1 stays unchanged.
format_version: 2
id: crossing-stand-on-v2
description: Crossing from port (Rule 17); own ship stands on while an avoiding autopilot ship gives way.
tags: [colregs, crossing, stand-on, rule-17]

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
    position: [20 L, -20 L]
    heading: 90 deg
    speed: 1 U
    route: [[20 L, 20 L]]

termination:
  time_limit: 60 L/U
