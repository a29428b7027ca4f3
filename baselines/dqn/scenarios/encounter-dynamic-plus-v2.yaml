# Training-only variant of the library's encounter-dynamic-v1 for the second dqn-dynamic-plus attempt (evaluation
# stays on encounter-dynamic-v1 and the paper's dynamic cases): the same generator and parameters (15 % free water
# included), plus
# - a safety radius of 0.5 L (half of encounter-dynamic-plus-v1's 1 L): an approach of the ship's centre within
#   0.5 L of an obstacle's edge ends the episode as a collision.  With 1 L the first attempt reached the goal in
#   about a third of its training episodes and learned little; 0.5 L still ends a bow-on graze (the bow is 0.5 L
#   ahead of the centre) before contact;
# - collision rewards of -400 (paper: -100 static, -200 moving), clearly worse than any finished episode;
# - a narrower cross-track term: r1 = 2 exp(-d_c^2 / 2) - 1 (paper: / 12.5), so that holding the track within a
#   fraction of a ship length pays (with 12.5 L^2, r1 is 0.96 at 0.5 L off the track and 0.85 at 1.4 L: nearly
#   flat where the first attempt weaved, 1.78 L RMS on the free 30 L route).
format_version: 2
id: encounter-dynamic-plus-v2
description: "encounter-dynamic-v1 with a 0.5 L safety radius, -400 collision rewards and a narrower cross-track reward (DQN training variant)."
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
  safety_radius: 0.5 L

rewards:
  cross_track_scale_L2: 2.0
  collision_static: -400
  collision_moving: -400
