# The seed paper's square trajectory test (Fig. 7, Section 6): a square of side 15 L with a static obstacle
# between each pair of waypoints; the ship starts at the origin heading +x (north) at 1 U and goes round
# clockwise on the chart (north, east, south, west) back to the origin.  Obstacle radius 1 L (our choice; the
# paper gives none).  Route 60 L long: the time limit of 100 L/U leaves room for four turns and four avoidances.
format_version: 2
id: square-v1
description: "Paper Fig. 7: square route of side 15 L with a 1 L obstacle half way along each side."
tags: [paper, static, fig-7, multi-waypoint]
units: {length: L}       # bare numbers below are ship lengths

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0, 0]
    heading: 0 deg
    speed: 1 U
    route: [[15, 0], [15, 15], [0, 15], [0, 0]]

obstacles:
  - {name: side-1, circle: {centre: [7.5, 0], radius: 1}}
  - {name: side-2, circle: {centre: [15, 7.5], radius: 1}}
  - {name: side-3, circle: {centre: [7.5, 15], radius: 1}}
  - {name: side-4, circle: {centre: [0, 7.5], radius: 1}}

termination:
  waypoint_acceptance: paper   # the seed paper's rule: 0.5 L circle, eq. 11 per leg
  success_radius: 0.5 L
  waypoint_radius: 0.5 L
  time_limit: 100 L/U
