# PPO training distribution (baselines/ppo): channel-port-v1 (a two-way channel about 6 L wide, every bank vertex
# jittered by up to 0.5 L, running north for 30 L and bending 40 deg to port; own ship in the starboard lane, 1.2 L
# off the centre line, from x = -25 L; a course-holding ship coming the other way) with a slower ship ahead in the
# own lane: a course-holding leader (autopilot, no avoidance) 6-10 L ahead at 0.7-0.9 U that follows the lane
# through the bend to 3 L past the own ship's destination.  The suite's channel-bend-v1 has such a leader, and the
# rudder-only networks ran into it there: between the banks a slower ship ahead is followed by slowing down (the
# speed action) or overtaken with the other lane clear.  The time limit leaves room to follow it at 0.7 U.  Both
# are kcs-mmg-standard (as in channel-bend-v1), whose validated speeds reach down to a stop: on kcs the speed
# action's lowest speed is 0.9 U0, above the leader's.
# Never the suite's land files or seeds.
format_version: 2
id: channel-leader-port-v1
description: "A two-way channel about 6 L wide bending 40 deg to port, a slower course-holding ship ahead in the own lane, one coming the other way."
tags: [training, land, narrow-channel, rule-9, overtaking, random, ppo]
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
  - {name: own, type: kcs-mmg-standard, control: agent, position: [-25, {uniform: [0.80, 1.60]}], heading: 0, speed: 1,
     route: [[0.44, 1.20], [12.26, -8.72]]}
  - {name: leader, type: kcs-mmg-standard, control: autopilot, avoid: false,
     position: [{uniform: [-19, -15]}, 1.20], heading: 0, speed: {uniform: [0.70, 0.90]},
     route: [[0.44, 1.20], [14.56, -10.65]]}
  - {name: oncoming, type: kcs, control: autopilot, avoid: false,
     position: [{uniform: [8.69, 9.69]}, {uniform: [-9.78, -8.78]}], heading: 140.0, speed: {uniform: [0.90, 1.00]},
     route: [[-0.44, -1.20], [-30, -1.20]]}

termination:
  time_limit: 90 L/U   # 45 L at 1 U plus the bend, or behind the leader at 0.7 U: 64 L/U
