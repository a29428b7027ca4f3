# Training-only variant of the library's encounter-dynamic-v1 for dqn-dynamic-plus (evaluation stays on
# encounter-dynamic-v1 and the paper's dynamic cases): the same generator and parameters (15 % free water
# included), plus
# - a collision is any approach of the ship's centre within 1 L of an obstacle's edge (safety radius 1 L), so that
#   the network learns to keep the hull at least 0.5 L clear;
# - collision rewards of -400 (paper: -100 static, -200 moving), clearly worse than any finished episode.
format_version: 2
id: encounter-dynamic-plus-v1
description: "encounter-dynamic-v1 with a 1 L safety radius and -400 collision rewards (DQN training variant)."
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
  safety_radius: 1 L

rewards:
  collision_static: -400
  collision_moving: -400
