# The seed paper's Fig. 5 case I (Alam, Ramkumar Sudha & Somayajula, "AI on the Water", Section 5): destination
# ahead, a static circular obstacle on the line between start and destination.  The paper prints no coordinates;
# this is our reading: destination 15 L ahead, obstacle (S_obs read as its radius, 1 L) half way.  The ship
# starts at the origin heading +x (north) at 1 U, as in all of the paper's tests.
format_version: 2
id: static-line-1-v1
description: "Paper Fig. 5 case I: destination 15 L ahead, a 1 L obstacle on the line half way."
tags: [paper, static, fig-5]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[15 L, 0 L]]

obstacles:
  - circle: {centre: [7.5 L, 0 L], radius: 1 L}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  max_steps: 160     # the paper's limit: 48 L/U
