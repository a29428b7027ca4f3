# The public evaluation suite, version 2: anyone evaluates it (marinetraffic evaluate --suite public-v2).
# public-v1's composition with the scenarios that changed since (issue 12): being-overtaken, overtaking,
# narrow-channel, crossing-random and multi-crossing in their v2 (every agent and autopilot ship on a hull valid at
# its speed), and the three weather scenarios (a gusting beam wind and the gusting square are random: 5 seeds each;
# the head seas are fixed).  Random entries on seeds 1 000 000 + i, disjoint from the training seeds (>= 2**62).
# Changing anything here changes the suite's hash: make a public-v3 instead.
name: public-v2
split: public
description: >-
  The newest version of every non-training library scenario once (weather included), and the four training
  distributions on disjoint seeds.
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
  - {scenario: being-overtaken-v2, seeds: [0]}
  - {scenario: crossing-give-way-v1, seeds: [0]}
  - {scenario: crossing-stand-on-v1, seeds: [0]}
  - {scenario: head-on-v1, seeds: [0]}
  - {scenario: overtaking-v2, seeds: [0]}
  - {scenario: replay-crossing-v1, seeds: [0]}
  # imazu (the 22 cases)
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
  # multi-agent
  - {scenario: four-way-crossing-v1, seeds: [0]}
  - {scenario: narrow-channel-v2, seeds: [0]}
  # weather (issue 12)
  - {scenario: crossing-beam-wind-v1, count: 5}
  - {scenario: head-on-head-seas-v1, seeds: [0]}
  - {scenario: square-wind-current-v1, count: 5}
  # training distributions, on seeds 1 000 000 + i
  - {scenario: paper-static-v1, count: 20}
  - {scenario: paper-dynamic-v1, count: 20}
  - {scenario: crossing-random-v2, count: 20}
  - {scenario: multi-crossing-v2, count: 10}
