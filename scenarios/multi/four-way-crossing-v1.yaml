# Four agent ships meet at one point: they start 20 L north, east, south and west of the origin, head through it
# at 1 U and would all arrive at t = 20 L/U.  Every ship is an agent (a multi-agent policy or four copies of one).
format_version: 2
id: four-way-crossing-v1
description: "Four agent ships from N, E, S and W all meeting at the origin at t = 20 L/U."
tags: [multi-agent, crossing]
units: {length: L, speed: U, angle: deg}

vessels:
  - {name: north, type: kcs, control: agent, position: [20, 0], heading: 180, speed: 1, route: [[-20, 0]]}
  - {name: east, type: kcs, control: agent, position: [0, 20], heading: 270, speed: 1, route: [[0, -20]]}
  - {name: south, type: kcs, control: agent, position: [-20, 0], heading: 0, speed: 1, route: [[20, 0]]}
  - {name: west, type: kcs, control: agent, position: [0, -20], heading: 90, speed: 1, route: [[0, 20]]}

termination:
  time_limit: 70 L/U    # 40 L at 1 U plus avoidance
