# The seed paper's Fig. 6 case II: a large obstacle off the line but on the natural path; the paper reports that
# the agent crosses the line to the destination and passes it on the far side.  Our reading: destination 15 L at
# 030 deg; obstacle of radius 2.5 L centred 6 L along the line and 3 L to port of it, at (6.70 L, 0.40 L).
format_version: 2
id: static-path-2-v1
description: "Paper Fig. 6 case II: destination 15 L at 030 deg, a large 2.5 L obstacle off the line on the path."
tags: [paper, static, fig-6, large-obstacle]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [{range: 15 L, bearing: 30 deg}]

obstacles:
  - circle: {centre: [6.70 L, 0.40 L], radius: 2.5 L}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
