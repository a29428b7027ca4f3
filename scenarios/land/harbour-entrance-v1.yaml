# A harbour entrance between breakwaters.  The harbour basin lies south of two breakwaters 0.8 L thick on the line
# x = 0, whose heads leave a 4 L wide entrance (y = -2 L to 2 L); the basin's shore is 10 L south of them.
# Entering ships keep to the west half of the entrance (their starboard side), leaving ships to the east half.
# The agent comes in from the open sea and turns east inside; an avoiding ship leaves the harbour (it is in the
# entrance at the start) and turns east once clear of the heads, another avoiding ship from the north-west follows the agent in and turns west, and a
# ship that holds its course and speed (`avoid: {model: none}`: it tests the agent's Rule 17 duties) crosses
# ahead of the entrance from the east.  The scripted ships' starts and speeds are drawn per episode; speeds are
# harbour speeds (0.45-0.6 U), where `kcs-mmg-standard` is valid.
format_version: 2
id: harbour-entrance-v1
description: "Harbour entrance between breakwaters, 4 L wide: the agent enters while an avoiding ship leaves, another follows it in and a course-holding ship crosses outside."
tags: [land, harbour, breakwater, two-way, random]
eval_seeds: [5100, 5101, 5102, 5103, 5104]
units: {length: L, speed: U, angle: deg}

environment:
  boundary: [[-12, -16], [26, -16], [26, 16], [-12, 16]]
  land:
    - name: basin-shore
      polygon: [[-12, -16], [-10, -16], [-10, 16], [-12, 16]]
    - name: west-breakwater
      polygon: [[0, -16], [0.8, -16], [0.8, -2.3], [0, -2]]
    - name: east-breakwater
      polygon: [[0, 2], [0.8, 2.3], [0.8, 16], [0, 16]]

vessels:
  - {name: own, type: kcs-mmg-standard, control: agent, position: [22, -6], heading: {towards: [4, -0.8]},
     speed: 0.6, route: [[4, -0.8], [-3, -0.8], [-6, 4]]}
  - {name: leaving, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [-2, -1]}, 0.8], heading: 0, speed: {uniform: [0.45, 0.55]},
     route: [[4, 0.8], [9, 6], [12, 15]]}
  - {name: follower, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [23, 24]}, {uniform: [-15, -14]}], heading: {towards: [6, -3]},
     speed: {uniform: [0.5, 0.6]}, route: [[6, -3], [2, -0.8], [-4, -0.8], [-6, -8]]}
  - {name: crosser, type: kcs-mmg-standard, control: autopilot, avoid: {model: none},
     position: [{uniform: [13.5, 14.5]}, 14], heading: 270, speed: {uniform: [0.45, 0.55]},
     route: [[14, -13]]}

termination:
  time_limit: 75 L/U    # 31 L at 0.6 U = 51 L/U
