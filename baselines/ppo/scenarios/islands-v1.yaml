# PPO training distribution (baselines/ppo): islands on and beside the route, generated per episode (never the
# suite's land files or seeds).  Own ship from (-25 L, y0) heading north at 1 U to (+25 L, y1), y0 and y1 drawn in
# [-5 L, 5 L], past two islands drawn as land: roughly round octagons (circumradius 2.5 L and 2 L, every vertex
# jittered by up to 0.5 L in each axis) centred at (-5 L, -1 L) and (9 L, 2.5 L).  So a route may run through
# either island, graze it or clear it on either side.  The islands were drawn near round in the belief that the
# `neighbours` observation sees a land polygon through its bounding circle (the circle's radius exceeds the
# island's nearest edge from its vertex mean by 0.82 L median, at most 1.37 L over 2 000 draws).  It does not: its
# rows show no land at all (session 14), so without the range rays a network learns these islands from the
# collisions alone.  Along-track waypoint
# acceptance (format 2), as the suite's land files.
format_version: 2
id: islands-v1
description: "Two near-round islands on or beside a 50 L route, the route's ends drawn per episode."
tags: [training, land, island, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

environment:
  land:
    - name: island-west
      polygon: [[{uniform: [-3.00, -2.00]}, {uniform: [-1.50, -0.50]}],
               [{uniform: [-3.73, -2.73]}, {uniform: [0.27, 1.27]}],
               [{uniform: [-5.50, -4.50]}, {uniform: [1.00, 2.00]}],
               [{uniform: [-7.27, -6.27]}, {uniform: [0.27, 1.27]}],
               [{uniform: [-8.00, -7.00]}, {uniform: [-1.50, -0.50]}],
               [{uniform: [-7.27, -6.27]}, {uniform: [-3.27, -2.27]}],
               [{uniform: [-5.50, -4.50]}, {uniform: [-4.00, -3.00]}],
               [{uniform: [-3.73, -2.73]}, {uniform: [-3.27, -2.27]}]]
    - name: island-east
      polygon: [[{uniform: [10.50, 11.50]}, {uniform: [2.00, 3.00]}],
               [{uniform: [9.91, 10.91]}, {uniform: [3.41, 4.41]}],
               [{uniform: [8.50, 9.50]}, {uniform: [4.00, 5.00]}],
               [{uniform: [7.09, 8.09]}, {uniform: [3.41, 4.41]}],
               [{uniform: [6.50, 7.50]}, {uniform: [2.00, 3.00]}],
               [{uniform: [7.09, 8.09]}, {uniform: [0.59, 1.59]}],
               [{uniform: [8.50, 9.50]}, {uniform: [0.00, 1.00]}],
               [{uniform: [9.91, 10.91]}, {uniform: [0.59, 1.59]}]]

vessels:
  - {name: own, type: kcs, control: agent, position: [-25, {uniform: [-5, 5]}], heading: 0, speed: 1,
     route: [[25, {uniform: [-5, 5]}]]}

termination:
  time_limit: 75 L/U   # 50 L at 1 U, plus the detours
