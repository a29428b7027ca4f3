# Training-only variant of the library's paper-static-v1 (the seed paper's static training distribution): the
# same generator with the same parameters, so every seed draws the same ship, destination and obstacle; only the
# static-collision reward differs (-400 instead of the paper's -100).  With the paper's r3 = -d_wp / 4 every step
# costs up to 4.5, so a successful episode returns about -90 (up to -150 for far destinations) and a -100 collision
# is barely worse than finishing; -400 makes hitting the obstacle clearly the worst outcome.  Evaluation stays on
# paper-static-v1.
format_version: 2
id: paper-static-collision400-v1
description: "Paper static training distribution with a -400 static-collision reward (DQN training variant)."
tags: [paper, training, static, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  paper-static:
    name: own
    type: kcs
    speed: 1 U
    distance: [8 L, 18 L]
    on_line_probability: 0.6
    line_fraction: [0.25, 0.75]
    circle_fraction: [0.25, 0.75]
    obstacle_radius: [0.25 L, 1.0 L]
    start_clearance: 1 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160

rewards:
  collision_static: -400
