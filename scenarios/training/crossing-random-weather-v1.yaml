# crossing-random-v2's random starboard crossings (Rule 15, own ship gives way) in random weather, for training
# policies that hold their track and give way in wind and waves: per episode a gusting mean wind of 0-30 kn from any
# direction and a sea of Hs 0.5-4 m from any direction, its peak period set by a steepness of 1/50-1/20 (so that
# every draw is a sea that can exist: Hs 4 m comes with Tp 7.2-11.3 s).  Wind and sea directions are drawn
# independently (a swell need not follow the local wind).  Both ships are kcs-mmg-standard, valid at the speeds a
# ship makes in a head wind or a hard turn.
format_version: 2
id: crossing-random-weather-v1
description: "Random starboard crossings (Rule 15) in random wind (0-30 kn, gusting) and waves (Hs 0.5-4 m)."
tags: [training, colregs, crossing, give-way, random, weather, wind, waves]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

environment:
  wind: {speed: {uniform: [0 kn, 30 kn]}, from: {uniform: [0, 360]}, gusts: true}
  waves: {significant_height: {uniform: [0.5 m, 4 m]}, steepness: {uniform: [0.02, 0.05]}, from: {uniform: [0, 360]}}

vessels:
  - name: own
    type: kcs-mmg-standard
    control: agent
    position: [0, 0]
    heading: 0
    speed: 1
    route: [[30, 0]]
  - name: target
    type: kcs-mmg-standard
    control: autopilot
    avoid: false            # stand-on: keeps course and speed
    position: {range: {uniform: [14, 22]}, bearing: {uniform: [25, 80]}}
    heading: {towards: [15, 0]}
    speed: {choice: [0.7, 0.85, 1.0], weights: [1, 2, 1]}
    route: [[15, 0], [15, -25]]

termination:
  time_limit: 50 L/U
