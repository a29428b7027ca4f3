# The seed paper's static-obstacle training distribution (Section 3.4), drawn by the built-in generator
# paper-static (marinetraffic/scenario/generate.py documents every parameter).  Ship at the origin heading +x
# (north) at 1 U; destination 8-18 L away at a uniformly random bearing; one circular obstacle, in 60 % of
# episodes on the line at 0.25-0.75 of the distance, otherwise inside a circle about the origin of radius
# 0.25-0.75 of the distance.  The obstacle radius (0.25-1 L) is our choice: the paper gives none.
format_version: 2
id: paper-static-v1
description: "Paper training distribution, static obstacle (Section 3.4): random destination and one obstacle."
tags: [paper, training, static, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]   # train on other seeds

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
