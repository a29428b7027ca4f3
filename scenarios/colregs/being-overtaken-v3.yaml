# Being overtaken (COLREG Rules 13 and 17): the own ship proceeds at 0.6 U and a ship at 1 U comes up from
# astern on the same track.  The overtaking ship keeps clear with the COLREG-aware avoider; the agent stands on.
# The own ship's speed is a steady speed: the dynamics set its rpm for 0.6 U.
# v2 (0.2, issue 12): the own ship (0.6 U) sails off 24 kn, where the paper group's `kcs`
# model (hull forces scaled by the design speed, validated at 0.9-1.3 U0) turns wrongly; it is now
# `kcs-mmg-standard` (the same ship in the MMG standard's form, valid up to 1.3 U0).  v1 stays unchanged.
# v3 (0.2, issue 11): scenario format 2, where `avoid: true` is the land-aware SB-MPC v2 (format 1's
# `true` was the old planner, now `sbmpc-v1`), so the overtaking ship's manoeuvre changes.  v2 stays unchanged.
format_version: 2
id: being-overtaken-v3
description: A faster avoiding autopilot ship overtakes the own ship from astern (Rules 13, 17).
tags: [colregs, overtaking, stand-on, rule-13, rule-17]

vessels:
  - name: own
    type: kcs-mmg-standard
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 0.6 U
    route: [[30 L, 0 L]]
  - name: target
    type: kcs
    control: autopilot
    avoid: true
    position: [-8 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[60 L, 0 L]]

termination:
  time_limit: 70 L/U     # 30 L at 0.6 U = 50 L/U
