# A narrow channel with two-way traffic (COLREG Rule 9: keep to the starboard side of the fairway).  The channel
# runs north-south, 5 L (1150 m) wide between two shores, 60 L long, with a 1 kn flood current setting north.
# Two northbound ships keep to the east half, two southbound ships to the west half; all four are agents.
# v2 (0.2, issue 12): the four agents (0.6-0.8 U) sail off 24 kn, where the paper group's `kcs`
# model (hull forces scaled by the design speed, validated at 0.9-1.3 U0) turns wrongly; they are now
# `kcs-mmg-standard` (the same ship in the MMG standard's form, valid up to 1.3 U0).  v1 stays unchanged.
# v3 (0.2, issue 11): scenario format 2, where agent ships accept a waypoint also when they pass its
# perpendicular (`waypoint_acceptance: along-track`) and wander only from the destination: a ship that
# passes an intermediate waypoint outside its waypoint radius sails on instead of ending its episode.
# v2 stays unchanged.
format_version: 2
id: narrow-channel-v3
description: "Narrow channel (Rule 9), 5 L wide with 1 kn current: two northbound and two southbound agent ships."
tags: [multi-agent, narrow-channel, rule-9, land, current]
units: {length: L, speed: U, angle: deg}

environment:
  current: {speed: 1 kn, towards: 0 deg}
  boundary: [[-32, -12], [32, -12], [32, 12], [-32, 12]]
  land:
    - name: west-shore
      polygon: [[-32, -12], [32, -12], [32, -4], [12, -2.5], [-12, -2.5], [-32, -4]]
    - name: east-shore
      polygon: [[-32, 4], [-12, 2.5], [12, 2.5], [32, 4], [32, 12], [-32, 12]]

vessels:
  - {name: north1, type: kcs-mmg-standard, control: agent, position: [-28, 1.2], heading: 0, speed: 0.8,
     route: [[0, 1.2], [28, 1.2]]}
  - {name: north2, type: kcs-mmg-standard, control: agent, position: [-18, 1.2], heading: 0, speed: 0.6,
     route: [[0, 1.2], [28, 1.2]]}
  - {name: south1, type: kcs-mmg-standard, control: agent, position: [28, -1.2], heading: 180, speed: 0.8,
     route: [[0, -1.2], [-28, -1.2]]}
  - {name: south2, type: kcs-mmg-standard, control: agent, position: [18, -1.2], heading: 180, speed: 0.7,
     route: [[0, -1.2], [-28, -1.2]]}

termination:
  waypoint_radius: 2 L
  time_limit: 110 L/U    # 56 L at 0.6 U = 93 L/U
