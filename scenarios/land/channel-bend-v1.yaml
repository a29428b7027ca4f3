# A channel bend with two-way traffic (COLREG Rule 9: keep to the starboard side of the fairway).  The channel is
# 6 L wide; it runs north for 30 L and bends 45 deg to starboard (north-east) for 25 L more.  Northbound ships keep
# 1.2 L east of the centre line, southbound ships 1.2 L west of it.  The agent sails north in the middle of the
# northbound stream: a slower leader ahead, a follower astern (the follower of issue 11 that used to put its hull
# on land in the bend), and two southbound ships meet them in and after the bend.  All four scripted ships avoid
# (format 2: `avoid: true` is SB-MPC v2 with the chart, so none of them may turn onto the banks).  Starts along
# the lanes and speeds are drawn per episode.
format_version: 2
id: channel-bend-v1
description: "Channel bend (Rule 9), 6 L wide, 45 deg: the agent between an avoiding leader and follower, two avoiding ships coming the other way."
tags: [land, narrow-channel, rule-9, two-way, random]
eval_seeds: [5000, 5001, 5002, 5003, 5004]
units: {length: L, speed: U, angle: deg}

environment:
  boundary: [[-32, -12], [22, -12], [22, 24], [-32, 24]]
  land:
    - name: west-bank        # the outer bank of the bend
      polygon: [[-32, -12], [-32, -3], [1.243, -3], [22, 17.757], [22, -12]]
    - name: east-bank        # the inner bank
      polygon: [[-32, 3], [-1.243, 3], [19.757, 24], [-32, 24]]

vessels:
  - {name: own, type: kcs-mmg-standard, control: agent, position: [-20, 1.2], heading: 0, speed: 1,
     route: [[-0.497, 1.2], [13.29, 14.99]]}
  - {name: leader, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [-12, -9]}, 1.2], heading: 0, speed: {uniform: [0.85, 0.95]},
     route: [[-0.497, 1.2], [14.7, 16.4]]}
  - {name: follower, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [-29, -27]}, 1.2], heading: 0, speed: {uniform: [0.95, 1.05]},
     route: [[-0.497, 1.2], [14.7, 16.4]]}
  - {name: down1, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [14.2, 15.6]}, {uniform: [12.5, 13.9]}], heading: 225, speed: {uniform: [0.85, 1.0]},
     route: [[0.497, -1.2], [-30, -1.2]]}
  - {name: down2, type: kcs-mmg-standard, control: autopilot, avoid: true,
     position: [{uniform: [18.4, 19.4]}, {uniform: [16.6, 17.6]}], heading: 225, speed: {uniform: [0.85, 1.0]},
     route: [[0.497, -1.2], [-30, -1.2]]}

termination:
  time_limit: 60 L/U    # 39 L at 1 U
