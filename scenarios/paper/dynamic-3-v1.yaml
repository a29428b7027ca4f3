# Dynamic obstacle encounter like the seed paper's "Link 3": the destination lies 15 L at 045 deg and a 0.75 L
# obstacle crosses the line to it from port at 1 U, aimed at the point 8 L along the line (reached at t = 8 L/U).
format_version: 2
id: dynamic-3-v1
description: "Paper dynamic encounter 3: destination at 045 deg, a 0.75 L obstacle crossing from port at 1 U."
tags: [paper, dynamic, crossing]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [{range: 15 L, bearing: 45 deg}]
  - name: obstacle1
    type: kcs
    control: constant
    position: [11.31 L, 0 L]
    heading: {towards: {range: 8 L, bearing: 45 deg}}
    speed: 1 U
    radius: 0.75 L

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
