# Crossing, own ship gives way (COLREG Rules 15 and 16): the target approaches from the starboard side on a
# collision course (both reach (20 L, 0) at t = 20 L/U).  The target stands on (Rule 17: keeps course and speed),
# so it is a plain autopilot; the agent should alter to starboard early and pass astern of it.
format_version: 2
id: crossing-give-way-v1
description: Crossing from starboard (Rule 15); own ship gives way to a stand-on autopilot ship.
tags: [colregs, crossing, give-way, rule-15]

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
    position: [20 L, 20 L]
    heading: 270 deg
    speed: 1 U
    route: [[20 L, -20 L]]

termination:
  time_limit: 60 L/U
