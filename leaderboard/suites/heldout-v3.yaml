# The held-out evaluation suite, version 3: the composition of public-v3, episode for episode, so that its column
# is comparable with the public one, on what a policy cannot have seen.  Every fixed scenario is played as one
# salted variant (marinetraffic/scenario/variants.py: the whole scene rotated about the centroid of the starts;
# initial speeds scaled by at most +-5 %, the starts of ships in an encounter moved along their headings so that
# they still meet where they met, other starts moved by at most 0.5 L; every pair's COLREG situation at t = 0
# kept; no mirroring), the random scenarios on salted seeds.
# Seeds and variants come from the maintainers' salt (MARINETRAFFIC_SALT=... marinetraffic evaluate --suite
# heldout-v3); results publish the salt's sha256 and aggregates only.  Changing anything here changes the suite's
# hash: make a heldout-v4 instead.
name: heldout-v3
split: heldout
description: >-
  Salted variants of every fixed public-v3 scenario, and its random scenarios on salted seeds.
entries:
  # paper (Fig. 5-7 and the dynamic encounters)
  - {scenario: dynamic-1-v1, variants: 1}
  - {scenario: dynamic-2-v1, variants: 1}
  - {scenario: dynamic-3-v1, variants: 1}
  - {scenario: dynamic-4-v1, variants: 1}
  - {scenario: square-v1, variants: 1}
  - {scenario: static-line-1-v1, variants: 1}
  - {scenario: static-line-2-v1, variants: 1}
  - {scenario: static-line-3-v1, variants: 1}
  - {scenario: static-path-1-v1, variants: 1}
  - {scenario: static-path-2-v1, variants: 1}
  # colregs
  - {scenario: being-overtaken-v3, variants: 1}
  - {scenario: crossing-give-way-v1, variants: 1}
  - {scenario: crossing-stand-on-v2, variants: 1}
  - {scenario: head-on-v2, variants: 1}
  - {scenario: overtaking-v2, variants: 1}
  - {scenario: replay-crossing-v1, variants: 1}
  # Imazu
  - {scenario: imazu-01-v1, variants: 1}
  - {scenario: imazu-02-v1, variants: 1}
  - {scenario: imazu-03-v1, variants: 1}
  - {scenario: imazu-04-v1, variants: 1}
  - {scenario: imazu-05-v1, variants: 1}
  - {scenario: imazu-06-v1, variants: 1}
  - {scenario: imazu-07-v1, variants: 1}
  - {scenario: imazu-08-v1, variants: 1}
  - {scenario: imazu-09-v1, variants: 1}
  - {scenario: imazu-10-v1, variants: 1}
  - {scenario: imazu-11-v1, variants: 1}
  - {scenario: imazu-12-v1, variants: 1}
  - {scenario: imazu-13-v1, variants: 1}
  - {scenario: imazu-14-v1, variants: 1}
  - {scenario: imazu-15-v1, variants: 1}
  - {scenario: imazu-16-v1, variants: 1}
  - {scenario: imazu-17-v1, variants: 1}
  - {scenario: imazu-18-v1, variants: 1}
  - {scenario: imazu-19-v1, variants: 1}
  - {scenario: imazu-20-v1, variants: 1}
  - {scenario: imazu-21-v1, variants: 1}
  - {scenario: imazu-22-v1, variants: 1}
  # land (issue 11)
  - {scenario: island-crossing-v1, variants: 1}
  - {scenario: channel-bend-v1, count: 5}
  - {scenario: harbour-entrance-v1, count: 5}
  # multi-agent
  - {scenario: four-way-crossing-v1, variants: 1}
  - {scenario: narrow-channel-v3, variants: 1}
  # weather (issue 12)
  - {scenario: crossing-beam-wind-v1, count: 5}
  - {scenario: head-on-head-seas-v2, variants: 1}
  - {scenario: square-wind-current-v2, count: 5}
  # training distributions, on salted seeds
  - {scenario: paper-static-v1, count: 20}
  - {scenario: paper-dynamic-v1, count: 20}
  - {scenario: crossing-random-v2, count: 20}
  - {scenario: multi-crossing-v2, count: 10}
  # encounter-rich distributions (issue 13)
  - {scenario: encounter-dynamic-v1, count: 20}
  - {scenario: encounters-random-v1, count: 20}
