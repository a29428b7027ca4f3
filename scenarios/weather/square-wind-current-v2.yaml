# The seed paper's square trajectory test (Fig. 7, square-v1) in wind and current: a 25 kn mean wind (Beaufort 6)
# with gusts from the north-east and a 1 kn current setting towards the south-east.  Each side of the square meets
# the weather from another quarter (head, beam, following), so a policy has to crab by a different angle on every
# leg to hold its track between the obstacles.  The ship is kcs-mmg-standard: wind and current take it off 24 kn
# through the water.
# v2 (0.2, issue 11): scenario format 2, where agent ships accept a waypoint also when they pass its
# perpendicular (`waypoint_acceptance: along-track`) and wander only from the destination: a ship that
# passes an intermediate waypoint outside its waypoint radius sails on instead of ending its episode.
# v1 stays unchanged.
format_version: 2
id: square-wind-current-v2
description: "Paper Fig. 7's square route (side 15 L, four 1 L obstacles) in a 25 kn gusting wind and a 1 kn current."
tags: [weather, wind, current, paper, static, fig-7, multi-waypoint]
units: {length: L}       # bare numbers below are ship lengths
eval_seeds: [1000, 1001, 1002, 1003, 1004]   # the gusts differ per seed

environment:
  wind: {speed: 25 kn, from: 45 deg, gusts: true}   # from the north-east
  current: {speed: 1 kn, towards: 135 deg}           # setting towards the south-east

vessels:
  - name: own
    type: kcs-mmg-standard
    control: agent
    position: [0, 0]
    heading: 0 deg
    speed: 1 U
    route: [[15, 0], [15, 15], [0, 15], [0, 0]]

obstacles:
  - {name: side-1, circle: {centre: [7.5, 0], radius: 1}}
  - {name: side-2, circle: {centre: [15, 7.5], radius: 1}}
  - {name: side-3, circle: {centre: [7.5, 15], radius: 1}}
  - {name: side-4, circle: {centre: [0, 7.5], radius: 1}}

termination:
  success_radius: 0.5 L
  waypoint_radius: 0.5 L
  time_limit: 110 L/U    # square-v1's 100 L/U plus room for the weather
