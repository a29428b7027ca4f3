# An encounter-rich version of the paper's dynamic-obstacle setting (generator encounter-dynamic): the ship at the
# origin heading north at 1 U, a destination 8-18 L away at a random bearing, and 1-3 moving circles (radius
# 0-1 L, speed 0.2-1.67 U, any course) each drawn to *meet* the ship on its route: a meeting point at 0.3-0.8 of
# the route (3 L apart), the ship's time to it (the distance at 1 U plus 3.5 L/U per radian of its first turn,
# +-5 %), and a miss distance of at most 0.5 L if neither gives way.  15 % of the episodes have no obstacle, so
# that a policy learns to hold its track when nothing is in view.  The paper's waypoint rule and observation apply
# (circles, as in paper-dynamic-v1), so the paper's DQN can train and be tested on it.
format_version: 2
id: encounter-dynamic-v1
description: "Encounter-rich dynamic obstacles: 1-3 moving circles drawn to meet the ship on its route, 15 % free water."
tags: [training, dynamic, random, encounters]
eval_seeds: [1000, 1001, 1002, 1003, 1004]

generator:
  encounter-dynamic:
    distance: [8 L, 18 L]
    count: [1, 3]
    free_water_probability: 0.15
    meeting_fraction: [0.3, 0.8]
    meeting_gap: 3 L
    turn_time: 3.5 L/U
    timing_spread: 0.05
    obstacle_speed: [0.2 U, 1.67 U]
    obstacle_radius: [0 L, 1 L]
    aim_offset: 0.5 L
    start_range: 3 L
    separation: 0.5 L

termination:
  waypoint_acceptance: paper
  max_steps: 160
