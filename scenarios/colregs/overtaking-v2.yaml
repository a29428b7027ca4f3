# Overtaking (COLREG Rule 13): own ship at 1 U comes up from astern of a slower ship (0.6 U) on the same course.
# The overtaken ship stands on (a plain autopilot); the agent must keep clear and pass it.
# v2 (0.2, issue 12): the overtaken target (0.6 U) sails off 24 kn, where the paper group's `kcs`
# model (hull forces scaled by the design speed, validated at 0.9-1.3 U0) turns wrongly; it is now
# `kcs-mmg-standard` (the same ship in the MMG standard's form, valid up to 1.3 U0).  v1 stays unchanged.
format_version: 2
id: overtaking-v2
description: Own ship overtakes a slower autopilot ship on the same course (Rule 13).
tags: [colregs, overtaking, give-way, rule-13]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[40 L, 0 L]]
  - name: target
    type: kcs-mmg-standard
    control: autopilot
    avoid: false
    position: [8 L, 0 L]
    heading: 0 deg
    speed: 0.6 U
    route: [[70 L, 0 L]]

termination:
  time_limit: 60 L/U
