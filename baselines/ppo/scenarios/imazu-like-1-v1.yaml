# PPO training distribution (baselines/ppo): Imazu-like one-target encounters, generated per episode (never the
# suite's imazu-NN files or seeds, which are fixed cases; these draw bearings, ranges and so timing).  The
# Imazu set (scenarios/imazu/) puts every ship on a straight course to one meeting point, all arriving at the same
# time, targets at 1 U or 0.7 U from any bearing, at the suite's scale: own ship from (-48 L, 0) heading north at
# 1 U to (+48 L, 0), at the origin at t = 48 L/U.  Here each target holds course and speed (constant velocity, as
# the Imazu targets), aimed at the origin from a uniformly drawn bearing, starting at a range that brings it there
# within about +-13 % of the own ship's time (41.6-54.4 L at 1 U).  Bearings 155-205 deg (astern of the origin,
# where the own ship starts) are left out: such a target would start on or near the own ship.
format_version: 2
id: imazu-like-1-v1
description: "Imazu-like encounters: one constant-velocity target on collision courses to a common meeting point."
tags: [training, imazu-like, targets-1, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]
units: {length: L, speed: U, angle: deg}

vessels:
  - {name: own, type: kcs, control: agent, position: [-48, 0], heading: 0, speed: 1, route: [[48, 0]]}
  - name: target1
    type: kcs
    control: constant
    position: {range: {uniform: [41.6, 54.4]}, bearing: {uniform: [-155, 155]}}
    heading: {towards: [0, 0]}
    speed: 1

termination:
  time_limit: 120 L/U   # 96 L/U to the goal at 1 U, plus the avoidance manoeuvres (as the Imazu files)
