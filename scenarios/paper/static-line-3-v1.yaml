# The seed paper's Fig. 5 case III: destination abeam to port (our reading: 15 L at 270 deg), a 1 L obstacle on
# the line half way.  The ship starts heading north, so it must turn 90 deg before the obstacle.
format_version: 2
id: static-line-3-v1
description: "Paper Fig. 5 case III: destination 15 L at 270 deg, a 1 L obstacle on the line half way."
tags: [paper, static, fig-5]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [{range: 15 L, bearing: 270 deg}]

obstacles:
  - circle: {centre: {range: 7.5 L, bearing: 270 deg}, radius: 1 L}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
