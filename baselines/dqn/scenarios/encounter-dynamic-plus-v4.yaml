# Training-only variant of the library's encounter-dynamic-v1 for the session-8 dqn-dynamic-plus runs with a
# wandering penalty (evaluation stays on encounter-dynamic-v1 and the paper's dynamic cases): the same generator and
# parameters (15 % free water included), plus
# - no safety radius: a collision is hull contact, as in evaluation (encounter-dynamic-plus-v1's 1 L and -v2's
#   0.5 L ended a third to a half of the training episodes early and left little to learn from);
# - collision rewards of -400 (paper: -100 static, -200 moving), clearly worse than any finished episode;
# - the narrower cross-track term of encounter-dynamic-plus-v2: r1 = 2 exp(-d_c^2 / 2) - 1 (paper: / 12.5), so
#   that holding the track within a fraction of a ship length pays;
# - and, unlike encounter-dynamic-plus-v3, a wandering penalty of -400 (paper: none), the collision rewards' value:
#   evaluation counts a wandering episode (past the destination and moving away from it, eq. 11) as a failure like a
#   collision, and without a penalty a ship that dodged an obstacle near the end lost only the +20 goal reward by
#   wandering past the 0.5 L circle (the neighbours network on -v3 wandered in 11-13.5 % of its validation
#   episodes after 3 000-3 500 training episodes).
format_version: 2
id: encounter-dynamic-plus-v4
description: "encounter-dynamic-v1 with -400 collision and wandering rewards and a narrower cross-track reward (DQN training variant)."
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

rewards:
  cross_track_scale_L2: 2.0
  collision_static: -400
  collision_moving: -400
  wandering: -400
