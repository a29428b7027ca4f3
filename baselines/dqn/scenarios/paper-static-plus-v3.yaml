# Training-only variant of the library's paper-static-v1 for the fourth dqn-static-plus attempt (evaluation stays on
# paper-static-v1 and the paper's six static cases).  paper-static-plus-v1 with one change:
# - obstacle radii drawn from 0.25-2.5 L instead of the paper's 0.25-1 L, so that the network has seen an obstacle
#   as large as Fig. 6 case II's (2.5 L; static-path-2-v1), where every earlier network collided with S_obs outside
#   anything it was trained on.
# As in v1: 15 % free-water episodes (no obstacle, destination 8-30 L away), a 1 L safety radius and a -400
# static-collision reward; the rest of the draw (destination, placement) is paper-static-v1's.
format_version: 2
id: paper-static-plus-v3
description: "Paper static training distribution with obstacles up to 2.5 L, 15 % free water, a 1 L safety radius and a -400 collision reward."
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
    obstacle_radius: [0.25 L, 2.5 L]
    start_clearance: 1 L
    free_water_probability: 0.15
    free_water_distance: [8 L, 30 L]

termination:
  waypoint_acceptance: paper   # the paper's 0.5 L circle and eq. 11, stated (format 2)
  max_steps: 160
  safety_radius: 1 L

rewards:
  collision_static: -400
