# PPO training distribution (baselines/ppo): Imazu-like three-target encounters, generated per episode (never the
# suite's imazu-NN files or seeds, which are fixed cases; these draw bearings, ranges and so timing).  The
# Imazu set (scenarios/imazu/) puts every ship on a straight course to one meeting point, all arriving at the same
# time, targets at 1 U or 0.7 U from any bearing, at the suite's scale: own ship from (-48 L, 0) heading north at
# 1 U to (+48 L, 0), at the origin at t = 48 L/U.  Here each target holds course and speed (constant velocity, as
# the Imazu targets), aimed at the origin from a uniformly drawn bearing, starting at a range that brings it there
# within about +-13 % of the own ship's time: the two 1 U targets as in imazu-like-2-v1 (41.6-47.5 L and
# 48.5-54.4 L), the 0.7 U target 29.2-38 L away from any bearing: from astern (bearing 180 deg) it starts 10-19 L
# ahead of the own ship on its track and is overtaken near the meeting point, as in the Imazu overtaking cases.
format_version: 2
id: imazu-like-3-v1
description: "Imazu-like encounters: three constant-velocity targets on collision courses to a common meeting point."
tags: [training, imazu-like, targets-3, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

vessels:
  - {name: own, type: kcs, control: agent, position: [-48, 0], heading: 0, speed: 1, route: [[48, 0]]}
  - name: target1
    type: kcs
    control: constant
    position: {range: {uniform: [41.6, 47.5]}, bearing: {uniform: [-155, 155]}}
    heading: {towards: [0, 0]}
    speed: 1
  - name: target2
    type: kcs
    control: constant
    position: {range: {uniform: [48.5, 54.4]}, bearing: {uniform: [-155, 155]}}
    heading: {towards: [0, 0]}
    speed: 1
  - name: target3
    type: kcs
    control: constant
    position: {range: {uniform: [29.2, 38.0]}, bearing: {uniform: [0, 360]}}
    heading: {towards: [0, 0]}
    speed: 0.7

termination:
  time_limit: 120 L/U   # 96 L/U to the goal at 1 U, plus the avoidance manoeuvres (as the Imazu files)
