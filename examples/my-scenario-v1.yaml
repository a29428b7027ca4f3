# A scenario of your own, to copy and edit: a starboard crossing whose target comes from a random bearing at a
# random speed, past a small island.  Evaluate any policy on it, off the leaderboard:
#   marinetraffic scenario validate examples/my-scenario-v1.yaml
#   marinetraffic evaluate --policy sbmpc --scenario examples/my-scenario-v1.yaml --seeds 0-9
# The file name must be the id (name-vN); docs/scenarios.md is the authoring guide.
format_version: 2
id: my-scenario-v1
description: A starboard crossing from a random bearing and speed, with an island to port of the track.
tags: [example, colregs, crossing, give-way, random]
eval_seeds: [0, 1, 2]            # the seeds `evaluate --scenario` plays when --seeds is not given
units: {length: L, speed: U, angle: deg}

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0, 0]
    heading: 0
    speed: 1
    route: [[36, 0]]
  - name: target
    type: kcs
    control: autopilot
    avoid: false
    position: {range: {uniform: [16, 22]}, bearing: {uniform: [35, 70]}}
    heading: {towards: [18, 0]}
    speed: {uniform: [0.95, 1.15]}
    route: [[18, 0], [18, -24]]

obstacles:
  - circle: {centre: [14, -9], radius: 2}

termination:
  time_limit: 60 L/U
