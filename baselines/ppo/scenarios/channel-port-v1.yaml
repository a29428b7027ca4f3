# PPO training distribution (baselines/ppo): a two-way channel about 6 L wide (every bank vertex jittered by up
# to 0.5 L in each axis) that runs north for 30 L and bends 40 deg to port.  Own ship keeps 1.2 L to starboard of
# the centre line (COLREG Rule 9) from x = -25 L and follows its lane through the bend; a ship that holds its
# lane and speed (autopilot, no avoidance) comes the other way in the opposite lane, drawn about 13 L past the bend.
# For the range rays (`--rays`): the `neighbours` rows show no land, so the banks are the rays' alone.  Never the
# suite's land files or seeds; channel-bend-v1 (45 deg to starboard, four avoiding ships) is the suite's.
format_version: 2
id: channel-port-v1
description: "A two-way channel about 6 L wide bending 40 deg to port, one course-holding ship coming the other way."
tags: [training, land, narrow-channel, rule-9, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

environment:
  boundary: [[-32.00, -26.38], [22.00, -26.38], [22.00, 14.00], [-32.00, 14.00]]
  land:
    - name: port-bank
      polygon: [[-32.00, -26.38], [-32.00, -3.00], [{uniform: [-1.59, -0.59]}, {uniform: [-3.50, -2.50]}], [22.00, -22.38], [22.00, -26.38]]
    - name: starboard-bank
      polygon: [[-32.00, 3.00], [{uniform: [0.59, 1.59]}, {uniform: [2.50, 3.50]}], [22.00, -14.54], [22.00, 14.00], [-32.00, 14.00]]

vessels:
  - {name: own, type: kcs, control: agent, position: [-25, {uniform: [0.80, 1.60]}], heading: 0, speed: 1,
     route: [[0.44, 1.20], [12.26, -8.72]]}
  - {name: oncoming, type: kcs, control: autopilot, avoid: false,
     position: [{uniform: [8.69, 9.69]}, {uniform: [-9.78, -8.78]}], heading: 140.0, speed: {uniform: [0.90, 1.00]},
     route: [[-0.44, -1.20], [-30, -1.20]]}

termination:
  time_limit: 70 L/U   # 45 L at 1 U, plus the bend
