# The public evaluation suite, version 3: anyone evaluates it (marinetraffic evaluate --suite public-v3).
# public-v2's composition with the scenarios that changed since (issue 11): head-on, crossing-stand-on,
# being-overtaken and head-on-head-seas in their format-2 versions (avoiding traffic is SB-MPC v2 with the chart),
# narrow-channel-v3 and square-wind-current-v2 (along-track waypoint acceptance); the land family (an island across
# the route, a channel bend with two-way traffic, a harbour entrance between breakwaters); and the encounter-rich
# training distributions of issue 13 (moving obstacles drawn to meet the own ship; random COLREG encounters with
# scripted ships of every behaviour), 20 seeds each.  Random entries on seeds 1 000 000 + i, disjoint from the
# training seeds (>= 2**62).  Changing anything here changes the suite's hash: make a public-v4 instead.
name: public-v3
split: public
description: >-
  The newest version of every non-training library scenario once (weather and land included), and the training
  distributions (the paper's, the crossings, the encounter-rich ones) on disjoint seeds.
thumbnails: [static-path-2-v1, crossing-give-way-v1, imazu-13-v1, four-way-crossing-v1]
entries:
  # paper (Fig. 5-7 and the dynamic encounters)
  - {scenario: dynamic-1-v1, seeds: [0]}
  - {scenario: dynamic-2-v1, seeds: [0]}
  - {scenario: dynamic-3-v1, seeds: [0]}
  - {scenario: dynamic-4-v1, seeds: [0]}
  - {scenario: square-v1, seeds: [0]}
  - {scenario: static-line-1-v1, seeds: [0]}
  - {scenario: static-line-2-v1, seeds: [0]}
  - {scenario: static-line-3-v1, seeds: [0]}
  - {scenario: static-path-1-v1, seeds: [0]}
  - {scenario: static-path-2-v1, seeds: [0]}
  # colregs
  - {scenario: being-overtaken-v3, seeds: [0]}
  - {scenario: crossing-give-way-v1, seeds: [0]}
  - {scenario: crossing-stand-on-v2, seeds: [0]}
  - {scenario: head-on-v2, seeds: [0]}
  - {scenario: overtaking-v2, seeds: [0]}
  - {scenario: replay-crossing-v1, seeds: [0]}
  # Imazu
  - {scenario: imazu-01-v1, seeds: [0]}
  - {scenario: imazu-02-v1, seeds: [0]}
  - {scenario: imazu-03-v1, seeds: [0]}
  - {scenario: imazu-04-v1, seeds: [0]}
  - {scenario: imazu-05-v1, seeds: [0]}
  - {scenario: imazu-06-v1, seeds: [0]}
  - {scenario: imazu-07-v1, seeds: [0]}
  - {scenario: imazu-08-v1, seeds: [0]}
  - {scenario: imazu-09-v1, seeds: [0]}
  - {scenario: imazu-10-v1, seeds: [0]}
  - {scenario: imazu-11-v1, seeds: [0]}
  - {scenario: imazu-12-v1, seeds: [0]}
  - {scenario: imazu-13-v1, seeds: [0]}
  - {scenario: imazu-14-v1, seeds: [0]}
  - {scenario: imazu-15-v1, seeds: [0]}
  - {scenario: imazu-16-v1, seeds: [0]}
  - {scenario: imazu-17-v1, seeds: [0]}
  - {scenario: imazu-18-v1, seeds: [0]}
  - {scenario: imazu-19-v1, seeds: [0]}
  - {scenario: imazu-20-v1, seeds: [0]}
  - {scenario: imazu-21-v1, seeds: [0]}
  - {scenario: imazu-22-v1, seeds: [0]}
  # land (issue 11)
  - {scenario: island-crossing-v1, seeds: [0]}
  - {scenario: channel-bend-v1, count: 5}
  - {scenario: harbour-entrance-v1, count: 5}
  # multi-agent
  - {scenario: four-way-crossing-v1, seeds: [0]}
  - {scenario: narrow-channel-v3, seeds: [0]}
  # weather (issue 12)
  - {scenario: crossing-beam-wind-v1, count: 5}
  - {scenario: head-on-head-seas-v2, seeds: [0]}
  - {scenario: square-wind-current-v2, count: 5}
  # training distributions, on seeds 1 000 000 + i
  - {scenario: paper-static-v1, count: 20}
  - {scenario: paper-dynamic-v1, count: 20}
  - {scenario: crossing-random-v2, count: 20}
  - {scenario: multi-crossing-v2, count: 10}
  # encounter-rich distributions (issue 13)
  - {scenario: encounter-dynamic-v1, count: 20}
  - {scenario: encounters-random-v1, count: 20}
