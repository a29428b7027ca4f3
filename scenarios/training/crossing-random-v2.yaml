# A crossing family written with distributions instead of a generator: the target's start (range and bearing
# from the origin) and speed are drawn from the reset seed.  It comes from the starboard side (Rule 15, own ship
# gives way), steers for the crossing point (15 L, 0) on the own ship's track and then on across it to the west;
# the random start and speed make it arrive there before, with or after the own ship (which passes at 15 L/U).
# v2 (0.2, issue 12): the target (0.7-1.0 U) sails off 24 kn, where the paper group's `kcs`
# model (hull forces scaled by the design speed, validated at 0.9-1.3 U0) turns wrongly; it is now
# `kcs-mmg-standard` (the same ship in the MMG standard's form, valid up to 1.3 U0).  v1 stays unchanged.
format_version: 2
id: crossing-random-v2
description: "Random starboard crossings (Rule 15): target start and speed drawn per episode."
tags: [training, colregs, crossing, give-way, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0, 0]
    heading: 0
    speed: 1
    route: [[30, 0]]
  - name: target
    type: kcs-mmg-standard
    control: autopilot
    avoid: false            # stand-on: keeps course and speed
    position: {range: {uniform: [14, 22]}, bearing: {uniform: [25, 80]}}
    heading: {towards: [15, 0]}
    speed: {choice: [0.7, 0.85, 1.0], weights: [1, 2, 1]}
    route: [[15, 0], [15, -25]]

termination:
  time_limit: 50 L/U
