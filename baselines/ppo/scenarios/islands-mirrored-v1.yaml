# PPO training distribution (baselines/ppo): islands-v1 mirrored across the x axis (every island vertex's y
# range negated; the own ship's ends are drawn in [-5 L, 5 L] as there, a symmetric range).  islands-v1 puts the
# southern island a little west of the axis (centre y -1 L) and the northern one east of it (y +2.5 L), so a
# drift to port from the start clears both; trained alone it taught the ppo-v4 network to turn to port at the
# start of every long, on-course route (model card).  With both files, either side wins equally often.
format_version: 2
id: islands-mirrored-v1
description: "islands-v1 mirrored across the route's axis (y -> -y): the same islands, the other side."
tags: [training, land, island, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

environment:
  land:
    - name: island-west
      polygon: [[{uniform: [-3.00, -2.00]}, {uniform: [0.50, 1.50]}],
               [{uniform: [-3.73, -2.73]}, {uniform: [-1.27, -0.27]}],
               [{uniform: [-5.50, -4.50]}, {uniform: [-2.00, -1.00]}],
               [{uniform: [-7.27, -6.27]}, {uniform: [-1.27, -0.27]}],
               [{uniform: [-8.00, -7.00]}, {uniform: [0.50, 1.50]}],
               [{uniform: [-7.27, -6.27]}, {uniform: [2.27, 3.27]}],
               [{uniform: [-5.50, -4.50]}, {uniform: [3.00, 4.00]}],
               [{uniform: [-3.73, -2.73]}, {uniform: [2.27, 3.27]}]]
    - name: island-east
      polygon: [[{uniform: [10.50, 11.50]}, {uniform: [-3.00, -2.00]}],
               [{uniform: [9.91, 10.91]}, {uniform: [-4.41, -3.41]}],
               [{uniform: [8.50, 9.50]}, {uniform: [-5.00, -4.00]}],
               [{uniform: [7.09, 8.09]}, {uniform: [-4.41, -3.41]}],
               [{uniform: [6.50, 7.50]}, {uniform: [-3.00, -2.00]}],
               [{uniform: [7.09, 8.09]}, {uniform: [-1.59, -0.59]}],
               [{uniform: [8.50, 9.50]}, {uniform: [-1.00, 0.00]}],
               [{uniform: [9.91, 10.91]}, {uniform: [-1.59, -0.59]}]]

vessels:
  - {name: own, type: kcs, control: agent, position: [-25, {uniform: [-5, 5]}], heading: 0, speed: 1,
     route: [[25, {uniform: [-5, 5]}]]}

termination:
  time_limit: 75 L/U   # 50 L at 1 U, plus the detours
