# Dynamic obstacle encounter like the seed paper's "Link 2": a 0.5 L obstacle crosses from starboard at 1 U on a
# collision course (both reach (8 L, 0) at t = 8 L/U).
format_version: 2
id: dynamic-2-v1
description: "Paper dynamic encounter 2: a 0.5 L obstacle crossing from starboard at 1 U on a collision course."
tags: [paper, dynamic, crossing]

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
    position: [8 L, 8 L]
    heading: 270 deg
    speed: 1 U
    radius: 0.5 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
