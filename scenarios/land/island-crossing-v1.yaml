# An island across the route (issue 11): own ship's straight route from (-30 L, 0) to (+30 L, 0) runs through an
# island 8 L long and 5 L wide centred on the route at the origin, and a ship crossing from starboard (an
# autopilot ship that holds course and speed: `avoid: false`) meets own ship north of the island.  A planner that
# sees only ships grounds on the island; the same island drawn as a polygon obstacle is avoided by the avoiders
# that see polygons, so this file draws it as land.  Format 2: along-track waypoint acceptance.
format_version: 2
id: island-crossing-v1
description: "An island across own ship's route and a ship crossing from starboard beyond it."
tags: [land, island, crossing]
units: {length: L, speed: U, angle: deg}

environment:
  boundary: [[-40, -25], [40, -25], [40, 25], [-40, 25]]
  land:
    - name: island
      polygon: [[-4, -1.5], [-2, -2.5], [2, -2.5], [4, -1], [3.5, 1.5], [1, 2.5], [-2.5, 2], [-4, 0.5]]

vessels:
  - {name: own, type: kcs-mmg-standard, control: agent, position: [-30, 0], heading: 0, speed: 1,
     route: [[30, 0]]}
  - {name: crosser, type: kcs-mmg-standard, control: autopilot, position: [14, 23], heading: -90, speed: 0.5,
     route: [[14, -24]], avoid: false}

termination:
  time_limit: 110 L/U   # 60 L at 1 U, plus the detour round the island and the crossing
