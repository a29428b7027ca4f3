# Random multi-ship encounters for multi-agent training (generator multi-crossing): four agent ships converge on
# a crossing point near the origin from evenly spaced, jittered bearings at 0.7-1 U, all arriving within +-15 %
# of a common time of 12-20 L/U, and sail on as far beyond it.
# v2 (0.2, issue 12): the four agents (0.7-1.0 U) sail off 24 kn, where the paper group's `kcs`
# model (hull forces scaled by the design speed, validated at 0.9-1.3 U0) turns wrongly; they are now
# `kcs-mmg-standard` (the same ship in the MMG standard's form, valid up to 1.3 U0).  v1 stays unchanged.
format_version: 2
id: multi-crossing-v2
description: "Random four-ship crossing encounters, all ships agents (multi-agent training)."
tags: [training, multi-agent, crossing, random]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  multi-crossing:
    type: kcs-mmg-standard
    count: 4
    speed: [0.7 U, 1.0 U]
    arrival_time: [12 L/U, 20 L/U]
    timing_spread: 0.15
    course_jitter: 0.25
    aim_spread: 2 L
    min_separation: 3 L

termination:
  time_limit: 70 L/U       # the longest route is 2 x 20 L/U x 1.15 at 1 U, plus room to manoeuvre
