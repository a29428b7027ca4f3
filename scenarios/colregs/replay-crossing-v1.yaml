# Crossing with a replayed AIS-like track: a ship crossing from starboard (own ship gives way, Rule 15) follows
# the timed positions of scenarios/tracks/ferry-crossing.csv (synthetic; see the file's header).  The track is in
# latitude/longitude and is mapped to the local frame about the stated origin; its first row is t = 0.
format_version: 2
id: replay-crossing-v1
description: Crossing from starboard (Rule 15) against a ship replaying an AIS-like lat/lon track.
tags: [colregs, crossing, give-way, replay, ais]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[40 L, 0 L]]
  - name: ferry
    type: kcs
    control: replay
    track:
      file: ../tracks/ferry-crossing.csv
      origin: {lat: 60.0 deg, lon: 4.0 deg}
      start: 0 s

termination:
  time_limit: 60 L/U
