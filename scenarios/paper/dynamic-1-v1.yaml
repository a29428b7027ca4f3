# Dynamic obstacle encounter like the seed paper's "Link 1" video (Section 5; the videos are not available, so
# the geometry is ours): a circular obstacle (radius 0.5 L) comes head-on at 0.5 U along the line to the
# destination.  Obstacles are the paper's dynamic obstacles: constant velocity, size S_obs read as the radius.
format_version: 2
id: dynamic-1-v1
description: "Paper dynamic encounter 1: a 0.5 L obstacle head-on at 0.5 U on the line to a destination 15 L ahead."
tags: [paper, dynamic, head-on]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[15 L, 0 L]]
  - name: obstacle1
    type: kcs
    control: constant
    position: [16 L, 0 L]
    heading: 180 deg
    speed: 0.5 U
    radius: 0.5 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
