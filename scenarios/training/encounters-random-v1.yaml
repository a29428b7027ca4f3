# Random COLREG encounters (generator colregs-encounter): the own ship (kcs-mmg-standard, 1 U) sails north on a
# straight 30 L route; one scripted hull ship (autopilot kcs-mmg-standard) is drawn to meet it 10-18 L up the route,
# missing by at most 0.1 L centre to centre (less than a beam: the hulls touch) if neither gives way
# (marinetraffic/scenario/generate.py: SITUATION_GEOMETRY gives each situation's course and speed ranges).
# Until the scripted behaviours of issue 11 are merged, "port-turn" (like "sbmpc") runs the version-1 planner.
# All five situations, drawn uniformly; the target's behaviour: the rules (sbmpc) in a fifth of the episodes, holding
# course and speed in three fifths, turning to port (non-compliant) in a fifth, so that an own ship that leaves
# avoidance to the other is caught out.
format_version: 2
id: encounters-random-v1
description: "Random COLREG encounters (all five situations) with one scripted ship that may not give way."
tags: [training, colregs, random, encounters]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  colregs-encounter:
    type: kcs-mmg-standard
    speed: 1 U
    route_length: 30 L
    target_type: kcs-mmg-standard
    situations: [head-on, crossing-give-way, crossing-stand-on, overtaking, being-overtaken]
    meeting_distance: [10 L, 18 L]
    aim_offset: 0.1 L
    run_on: 15 L
    target_avoid: [sbmpc, none, port-turn]
    target_avoid_weights: [1, 3, 1]
    start_separation: 3 L

termination:
  time_limit: 50 L/U      # 30 L at 1 U plus room to manoeuvre
