# Test route for track keeping with nothing in view (issue 13's DQN-plus target: cross-track RMS <= 0.3 L): the
# ship at the origin heading north (+x) at 1 U, a destination 30 L straight ahead, no obstacle, no traffic.  The
# paper's setting otherwise (its waypoint rule; 160 steps = 48 L/U).  Not a training file: no network trains on it.
format_version: 2
id: free-route-30l-v1
description: "Free water: a 30 L straight route, nothing in view (track-keeping test)."
tags: [test, free-water]

vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[30 L, 0 L]]

termination:
  waypoint_acceptance: paper   # the paper's 0.5 L circle and eq. 11, stated (format 2)
  max_steps: 160
