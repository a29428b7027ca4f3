# Crossing, own ship gives way (COLREG Rules 15 and 16), in a strong wind on the own ship's port beam: a near gale
# of 40 kn mean (Beaufort 8) from the west, with gusts (NPD spectrum, seeded from the episode seed).  The geometry is
# crossing-give-way-v1's: both ships reach (20 L, 0) at t = 20 L/U in calm water.  The wind sets the own ship to
# starboard (towards the target's track) and heads the target, which holds its track with ALOS; the agent has to
# crab to stay on its route and give way in good time.  Both ships are KCS with the MMG-standard hull scaling
# (kcs-mmg-standard), valid at the speeds a ship makes in a head wind or a hard turn.
format_version: 2
id: crossing-beam-wind-v1
description: Crossing from starboard (Rule 15) in a 40 kn gusting wind on the own ship's port beam.
tags: [weather, wind, colregs, crossing, give-way, rule-15]
eval_seeds: [1000, 1001, 1002, 1003, 1004]   # the gusts differ per seed

environment:
  wind: {speed: 40 kn, from: 270 deg, gusts: true}   # from the west: on own ship's port beam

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
    avoid: false
    position: [20 L, 20 L]
    heading: 270 deg
    speed: 1 U
    route: [[20 L, -20 L]]

termination:
  time_limit: 60 L/U
