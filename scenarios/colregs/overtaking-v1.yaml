# Overtaking (COLREG Rule 13): own ship at 1 U comes up from astern of a slower ship (0.6 U) on the same course.
# The overtaken ship stands on (a plain autopilot); the agent must keep clear and pass it.
format_version: 2
id: overtaking-v1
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
    type: kcs
    control: autopilot
    avoid: false
    position: [8 L, 0 L]
    heading: 0 deg
    speed: 0.6 U
    route: [[70 L, 0 L]]

termination:
  time_limit: 60 L/U
