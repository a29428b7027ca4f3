# Training-only variant of the library's paper-static-v1 for the second dqn-static-plus attempt (evaluation stays on
# paper-static-v1 and the paper's six static cases).  paper-static-plus-v1 with two changes:
# - a safety radius of 0.5 L instead of 1 L (an approach of the ship's centre within 0.5 L of the obstacle's edge
#   ends the episode as a collision): the first attempt's 1 L cost it the multi-leg Fig. 5 III / Fig. 6 paths,
#   whose obstacles sit close to the legs;
# - a narrower cross-track term: r1 = 2 exp(-d_c^2 / 2) - 1 (paper: / 12.5), so that holding the track within a
#   fraction of a ship length pays (with 12.5 L^2 r1 is 0.96 at 0.5 L off the track: the first attempt kept 0.49 L
#   RMS on the free 30 L route, the target is 0.3 L).
# As before: 15 % free-water episodes (no obstacle, destination 8-30 L away) and a -400 static-collision reward;
# the other 85 % of episodes are paper-static-v1's draw with its parameters.
format_version: 2
id: paper-static-plus-v2
description: "Paper static training distribution with 15 % free water, a 0.5 L safety radius, a -400 collision reward and a narrower cross-track reward."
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
  safety_radius: 0.5 L

rewards:
  cross_track_scale_L2: 2.0
  collision_static: -400
