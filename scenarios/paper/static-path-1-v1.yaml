# The seed paper's Fig. 6 case I: the obstacle is not on the line to the destination but on the ship's natural
# path while it turns towards it.  Our reading: destination 15 L at 030 deg; obstacle of radius 1 L centred 4 L
# along the line and 1.6 L to port of it, at (4.26 L, 0.61 L), i.e. almost dead ahead of the ship's start heading.
format_version: 2
id: static-path-1-v1
description: "Paper Fig. 6 case I: destination 15 L at 030 deg, a 1 L obstacle off the line on the natural path."
tags: [paper, static, fig-6]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [{range: 15 L, bearing: 30 deg}]

obstacles:
  - circle: {centre: [4.26 L, 0.61 L], radius: 1 L}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160
