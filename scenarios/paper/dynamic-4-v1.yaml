# Dynamic obstacle encounter like the seed paper's "Link 4": three obstacles on the way to a destination 18 L
# ahead -- a slow one ahead to overtake (0.3 U), one crossing from starboard (1 U) and one head-on (0.8 U).
format_version: 2
id: dynamic-4-v1
description: "Paper dynamic encounter 4: three obstacles (slow ahead, crossing from starboard, head-on)."
tags: [paper, dynamic, multi-obstacle]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[18 L, 0 L]]
  - name: slow-ahead
    type: kcs
    control: constant
    position: [4 L, 0 L]
    heading: 0 deg
    speed: 0.3 U
    radius: 0.5 L
  - name: crossing
    type: kcs
    control: constant
    position: [11 L, 9 L]
    heading: 270 deg
    speed: 1 U
    radius: 0.75 L
  - name: head-on
    type: kcs
    control: constant
    position: [28 L, -0.5 L]
    heading: 180 deg
    speed: 0.8 U
    radius: 1 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
