# Training-only variant of the library's paper-static-v1 for dqn-static-plus (evaluation stays on paper-static-v1):
# - 15 % free-water episodes (no obstacle, destination 8-30 L away), so that the network sees "nothing in view"
#   (the paper's placeholder: d_obs = 50 L) and learns to hold its track, on routes as long as the 30 L test route;
# - a collision is any approach of the ship's centre within 1 L of the obstacle's edge (safety radius 1 L), so
#   that the network learns to keep the hull at least 0.5 L clear, not to graze;
# - a static-collision reward of -400 (paper: -100; with r3 = -d_wp / 4 a -100 collision is barely worse than
#   finishing, see paper-static-collision400-v1).
# The other 85 % of episodes are paper-static-v1's draw with its parameters.
format_version: 2
id: paper-static-plus-v1
description: "Paper static training distribution with 15 % free water, a 1 L safety radius and a -400 collision reward."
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
    free_water_probability: 0.15
    free_water_distance: [8 L, 30 L]

termination:
  waypoint_acceptance: paper   # the paper's 0.5 L circle and eq. 11, stated (format 2)
  max_steps: 160
  safety_radius: 1 L

rewards:
  collision_static: -400
