# Random multi-ship encounters for multi-agent training (generator multi-crossing): four agent ships converge on
# a crossing point near the origin from evenly spaced, jittered bearings at 0.7-1 U, all arriving within +-15 %
# of a common time of 12-20 L/U, and sail on as far beyond it.
format_version: 2
id: multi-crossing-v1
description: "Random four-ship crossing encounters, all ships agents (multi-agent training)."
tags: [training, multi-agent, crossing, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  multi-crossing:
    count: 4
    speed: [0.7 U, 1.0 U]
    arrival_time: [12 L/U, 20 L/U]
    timing_spread: 0.15
    course_jitter: 0.25
    aim_spread: 2 L
    min_separation: 3 L

termination:
  time_limit: 70 L/U       # the longest route is 2 x 20 L/U x 1.15 at 1 U, plus room to manoeuvre
