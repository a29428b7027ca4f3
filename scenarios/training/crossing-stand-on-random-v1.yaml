# Random COLREG encounters (generator colregs-encounter): the own ship (kcs-mmg-standard, 1 U) sails north on a
# straight 30 L route; one scripted hull ship (autopilot kcs-mmg-standard) is drawn to meet it 10-18 L up the route,
# missing by at most 0.1 L centre to centre (less than a beam: the hulls touch) if neither gives way
# (marinetraffic/scenario/generate.py: SITUATION_GEOMETRY gives each situation's course and speed ranges).
# Until the scripted behaviours of issue 11 are merged, "port-turn" (like "sbmpc") runs the version-1 planner.
# Crossing from port (Rule 16 for the target, Rule 17 for the own ship: stand on, and act when the give-way ship
# does not): target course 45-135 deg to starboard of the own course at 0.6-1.2 U; it gives way by the rules in
# a fifth of the episodes, holds on in three fifths, turns to port in a fifth.
format_version: 2
id: crossing-stand-on-random-v1
description: "Random crossings from port (Rule 17: own ship stands on); the target may not give way."
tags: [training, colregs, random, encounters]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  colregs-encounter:
    type: kcs-mmg-standard
    speed: 1 U
    route_length: 30 L
    target_type: kcs-mmg-standard
    situations: [crossing-stand-on]
    meeting_distance: [10 L, 18 L]
    aim_offset: 0.1 L
    run_on: 15 L
    target_avoid: [sbmpc, none, port-turn]
    target_avoid_weights: [1, 3, 1]
    start_separation: 3 L

termination:
  time_limit: 50 L/U      # 30 L at 1 U plus room to manoeuvre
