# The seed paper's dynamic-obstacle training distribution (Section 3.4), drawn by the built-in generator
# paper-dynamic: ship at the origin heading north at 1 U, destination 8-18 L away at a random bearing, obstacles
# 5-20 L from the origin moving at constant velocity (speed 0-1.67 U, random heading, radius 0-1 L).  The paper
# does not say how many obstacles: we draw 1-4 per episode.
format_version: 2
id: paper-dynamic-v1
description: "Paper training distribution, dynamic obstacles (Section 3.4): 1-4 moving circular obstacles."
tags: [paper, training, dynamic, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  paper-dynamic:
    distance: [8 L, 18 L]
    count: [1, 4]
    obstacle_distance: [5 L, 20 L]
    obstacle_speed: [0 U, 1.67 U]
    obstacle_radius: [0 L, 1 L]

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
