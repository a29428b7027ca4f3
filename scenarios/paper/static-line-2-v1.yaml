# The seed paper's Fig. 5 case II: destination at a bearing other than the initial heading, obstacle on the line
# between start and destination.  Our reading (no coordinates in the paper): 15 L at 45 deg, a 1 L obstacle half
# way.  Positions are written as range and bearing about the origin.
format_version: 2
id: static-line-2-v1
description: "Paper Fig. 5 case II: destination 15 L at 045 deg, a 1 L obstacle on the line half way."
tags: [paper, static, fig-5]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [{range: 15 L, bearing: 45 deg}]

obstacles:
  - circle: {centre: {range: 7.5 L, bearing: 45 deg}, radius: 1 L}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
