# PPO training distribution (baselines/ppo): static-legs-v1's turning routes in random wind and current.  Per
# episode a gusting mean wind of 0-30 kn from any direction and a current of 0-1.5 kn setting towards any direction,
# so that every leg of a route meets the weather from another quarter and a policy has to crab by another angle on
# each.  The ship is kcs-mmg-standard (valid at the speeds a ship makes in a head wind or a hard turn), and the
# waypoints are accepted along track (a ship past a waypoint's perpendicular sails on), as in the suite's weather
# files.  No earlier family has wind or current: the ppo-v12 network circled from the start of square-wind-current-v2
# and ended every episode at the time limit.  Never the suite's files or seeds: square-wind-current-v2 is one fixed
# route of this kind in one fixed weather.
format_version: 2
id: static-legs-weather-v1
description: "static-legs-v1's 2-4 leg routes in a random gusting wind (0-30 kn) and current (0-1.5 kn)."
tags: [training, static, multi-waypoint, random, weather, wind, current, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

environment:
  wind: {speed: {uniform: [0 kn, 30 kn]}, from: {uniform: [0 deg, 360 deg]}, gusts: true}
  current: {speed: {uniform: [0 kn, 1.5 kn]}, towards: {uniform: [0 deg, 360 deg]}}

generator:
  static-legs:
    name: own
    type: kcs-mmg-standard
    speed: 1 U
    legs: [2, 4]
    leg_length: [8 L, 16 L]
    first_course: [-45 deg, 45 deg]
    turn: [45 deg, 120 deg]
    obstacle_probability: 0.8
    leg_fraction: [0.3, 0.6]
    lateral_offset: [0 L, 1 L]
    obstacle_radius: [0.25 L, 1 L]
    clearance: 1 L

termination:
  waypoint_acceptance: along-track
  success_radius: 0.5 L
  waypoint_radius: 0.5 L
  time_limit: 110 L/U    # static-legs-v1's 100 L/U plus room for the weather, as square-wind-current-v2
