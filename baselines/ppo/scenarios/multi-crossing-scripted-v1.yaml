# PPO training distribution (baselines/ppo): multi-crossing-v2's geometry (four ships converging on a crossing point
# from evenly spaced, jittered bearings at 0.7-1 U, all arriving within +-15 % of a common time of 12-20 L/U) with
# one agent (ship1) among three scripted autopilot ships that hold course and speed: the single-agent batched env
# serves it in its compiled kernel.
format_version: 2
id: multi-crossing-scripted-v1
description: "Random four-ship crossings: one agent among three scripted ships that hold course and speed."
tags: [training, crossing, random, ppo]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  multi-crossing:
    type: kcs-mmg-standard
    count: 4
    agents: 1
    target_avoid: [none]
    speed: [0.7 U, 1.0 U]
    arrival_time: [12 L/U, 20 L/U]
    timing_spread: 0.15
    course_jitter: 0.25
    aim_spread: 2 L
    min_separation: 3 L

termination:
  time_limit: 70 L/U       # as multi-crossing-v2
