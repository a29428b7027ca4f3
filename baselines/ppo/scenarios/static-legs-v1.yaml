# PPO training distribution (baselines/ppo): a route that turns, with a static obstacle on its legs, drawn by the
# built-in generator static-legs (marinetraffic/scenario/generate.py documents every parameter).  Own ship at the
# origin heading north at 1 U; 2-4 legs of 8-16 L, the first within 45 deg of north, each later one turning 45-120 deg
# to either side; each leg holds one circle (radius 0.25-1 L) with probability 0.8, 0.3-0.6 of the way along and up
# to 1 L off its line, clear of the waypoints and of the other legs.  The network shipped in session 14 trained on
# one-leg routes only and ran into the obstacle after the first turn of the paper's square test (square-v1).  Never
# the suite's files or seeds: square-v1 is one fixed route of this kind (four 15 L legs, 90 deg turns, obstacles on
# the lines); its held-out variants are drawn by the suite.
format_version: 2
id: static-legs-v1
description: "A 2-4 leg route turning 45-120 deg at each waypoint, with a static circle on most legs."
tags: [training, static, multi-waypoint, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  static-legs:
    name: own
    type: kcs
    speed: 1 U
    legs: [2, 4]
    leg_length: [8 L, 16 L]
    first_course: [-45 deg, 45 deg]
    turn: [45 deg, 120 deg]
    obstacle_probability: 0.8
    leg_fraction: [0.3, 0.6]     # at least 3.2 L of the leg left after the obstacle to regain the track before the
                                 # waypoint's 0.5 L circle (the paper rule below)
    lateral_offset: [0 L, 1 L]
    obstacle_radius: [0.25 L, 1 L]
    clearance: 1 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg (as square-v1)
  success_radius: 0.5 L
  waypoint_radius: 0.5 L
  time_limit: 100 L/U
