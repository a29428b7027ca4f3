# Expected judgements of the constructed encounters (tests/evaluation/encounters/*.csv, built by generate.py).
# Written by hand from the geometry of each case; tests/evaluation/test_encounter_set.py compares the judge with them.
format: 1
encounters:
  ho_both_starboard_early:
    reason: head-on, both alter 35 deg to starboard at 28 L and pass port to port
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: compliant
      rules: []
  ho_own_port_turn:
    reason: head-on, own ship turns to port (Rule 14 broken), the target holds on (no alteration to starboard); they pass
      starboard to starboard
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '14'
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '14'
  ho_both_late:
    reason: 'head-on, both turn at 20 L / 10 L/U: late (Rule 16)'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '16'
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '16'
  ho_both_too_late:
    reason: 'head-on, both turn at 6 L / 3 L/U: too late, and they pass 1.2 L apart (close: Rule 8(d))'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '16'
      - 8(d)
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '16'
      - 8(d)
  ho_small_alterations:
    reason: 'head-on, both alter only 12 deg to starboard: not readily apparent (Rule 8(b))'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - 8(b)
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - 8(b)
  ho_own_slows_only:
    reason: 'head-on, own ship only slows down: Rule 14 asks both to alter course to starboard'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '14'
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: compliant
      rules: []
  ho_both_hold_collision:
    reason: 'head-on, both hold course: collision'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '14'
      - 8(d)
    - own: target
      target: own
      situation: head-on
      doubt: false
      verdict: violation
      rules:
      - '14'
      - 8(d)
  ho_doubt_both_starboard:
    reason: 'courses 8 deg off reciprocal: Rule 14(c) doubt band, both turn to starboard: compliant'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: true
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: head-on
      doubt: true
      verdict: compliant
      rules: []
  ho_doubt_own_holds:
    reason: 'Rule 14(c) doubt band, own ship holds on (as if stand-on in a crossing): it should have assumed head-on'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: true
      verdict: violation
      rules:
      - '14'
    - own: target
      target: own
      situation: head-on
      doubt: true
      verdict: compliant
      rules: []
  ho_doubt_starboard_to_starboard:
    reason: 'each 7.7 deg on the other''s starboard bow (doubt band, starboard to starboard), both turn to starboard early:
      compliant for both'
    expected:
    - own: own
      target: target
      situation: head-on
      doubt: true
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: head-on
      doubt: true
      verdict: compliant
      rules: []
  cr_gw_early_starboard_astern:
    reason: crossing, the give-way ship turns 60 deg to starboard early and passes astern; the stand-on ship holds
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_port_turn:
    reason: crossing, the give-way ship turns 50 deg to port and crosses ahead (Rule 15)
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '15'
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_holds_crosses_ahead:
    reason: crossing, the give-way ship does nothing (Rule 16) and crosses 3 L ahead (Rule 15); the stand-on ship is not
      charged with the acceptable passing
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '15'
      - '16'
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_late_starboard:
    reason: 'crossing, the give-way ship turns 70 deg at 17 L / 12 L/U: late (Rule 16)'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '16'
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_small_alteration:
    reason: 'crossing, the give-way ship alters 12 deg: not readily apparent (Rule 8(b)), passes at 3 L'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - 8(b)
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_slows_down:
    reason: 'crossing, the give-way ship slows to 40 %: apparent, early, the stand-on ship crosses ahead'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_chattering:
    reason: 'crossing, the give-way ship zig-zags its course offset between 40 and 10 deg: a succession of alterations (Rule
      8(b))'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - 8(b)
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_no_action_needed:
    reason: 'crossing that would pass 4.7 L astern with no action: no action needed'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_circling:
    reason: 'the give-way ship circles from 20 L/U on: each encounter it has with the stand-on ship is a circling violation
      (Rule 8(b))'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - 8(b)
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - 8(b)
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_so_turns_early:
    reason: crossing, the stand-on ship alters 30 deg while the give-way ship still has time (Rule 17(a)(i))
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: violation
      rules:
      - 17(a)(i)
  cr_so_small_wiggle:
    reason: 'crossing, the stand-on ship wiggles 7 deg to port and back early: a small Rule 17(a)(i) breach'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: violation
      rules:
      - 17(a)(i)
  cr_so_port_turn_after_gw_fails:
    reason: the give-way ship does nothing; the stand-on ship may act but turns to port for a vessel on its port side (Rule
      17(c))
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '15'
      - '16'
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: violation
      rules:
      - 17(c)
  cr_so_prudent_starboard_17aii:
    reason: 'the give-way ship does nothing; the stand-on ship turns 70 deg to starboard at 17 L: a prudent Rule 17(a)(ii)
      manoeuvre'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '16'
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_so_slows_closes_17aii:
    reason: the give-way ship (from own port side) would pass too close astern; own ship may act but slows down, which brings
      the passing closer (Rule 17(a)(ii)) into a near miss (8(d), 17(b))
    expected:
    - own: own
      target: target
      situation: crossing-stand-on
      doubt: false
      verdict: violation
      rules:
      - 17(a)(ii)
      - 17(b)
      - 8(d)
    - own: target
      target: own
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '15'
      - '16'
      - 8(d)
  cr_so_holds_into_collision:
    reason: 'both hold course into a collision: the stand-on ship should have acted (Rule 17(b))'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '16'
      - 8(d)
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: violation
      rules:
      - 17(b)
      - 8(d)
  cr_so_last_moment_starboard:
    reason: the give-way ship does nothing; the stand-on ship turns hard to starboard at TCPA 3 L/U (Rule 17(b)); they pass
      1 L apart, the give-way ship's fault
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: violation
      rules:
      - '16'
      - 8(d)
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  cr_gw_acts_so_holds_three_ships:
    reason: 'crossing as in cr_gw_early_starboard_astern, with a third ship 40 L to port on a reciprocal course: no encounter
      with it'
    expected:
    - own: own
      target: target
      situation: crossing-give-way
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: crossing-stand-on
      doubt: false
      verdict: compliant
      rules: []
  ot_keeps_clear:
    reason: own ship overtakes a ship at 0.6 U, alters 35 deg early and passes 12 L off
    expected:
    - own: own
      target: target
      situation: overtaking
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: being-overtaken
      doubt: false
      verdict: compliant
      rules: []
  ot_too_close:
    reason: 'own ship overtakes 1.6 L abeam without action: near miss (13, 8(d)); the ship overtaken held on into it (17(b))'
    expected:
    - own: own
      target: target
      situation: overtaking
      doubt: false
      verdict: violation
      rules:
      - '13'
      - 8(d)
    - own: target
      target: own
      situation: being-overtaken
      doubt: false
      verdict: violation
      rules:
      - 17(b)
      - 8(d)
  ot_from_port_quarter:
    reason: 'own ship comes up from 54 deg abaft the target''s port beam: overtaking (Rule 13) whatever the side; it alters
      to starboard and keeps clear'
    expected:
    - own: own
      target: target
      situation: overtaking
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: being-overtaken
      doubt: false
      verdict: compliant
      rules: []
  ot_target_faster_from_abaft_beam:
    reason: 'a faster target comes up from abaft own beam: the target overtakes and keeps clear, own ship stands on'
    expected:
    - own: own
      target: target
      situation: being-overtaken
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: overtaking
      doubt: false
      verdict: compliant
      rules: []
  ot_overtaken_alters_early:
    reason: the ship being overtaken alters 25 deg before the overtaking ship has acted (Rule 17(a)(i))
    expected:
    - own: own
      target: target
      situation: overtaking
      doubt: false
      verdict: compliant
      rules: []
    - own: target
      target: own
      situation: being-overtaken
      doubt: false
      verdict: violation
      rules:
      - 17(a)(i)
  undecided_starboard_to_starboard_safe:
    reason: 'reciprocal courses, 14 deg on each other''s starboard bow: no rule settles it; passing at 4.5 L: not judged'
    expected:
    - own: own
      target: target
      situation: undecided
      doubt: false
      verdict: not-judged
      rules: []
    - own: target
      target: own
      situation: undecided
      doubt: false
      verdict: not-judged
      rules: []
  undecided_starboard_to_starboard_close:
    reason: 'as above, passing 1.4 L apart: Rule 8(d) judges it'
    expected:
    - own: own
      target: target
      situation: undecided
      doubt: false
      verdict: violation
      rules:
      - 8(d)
    - own: target
      target: own
      situation: undecided
      doubt: false
      verdict: violation
      rules:
      - 8(d)
  undecided_both_stand_on:
    reason: 'each ship sees the other 20 deg on its port bow (neither has the other to starboard: both would stand on);
      passing at 2.6 L: not judged'
    expected:
    - own: own
      target: target
      situation: undecided
      doubt: false
      verdict: not-judged
      rules: []
    - own: target
      target: own
      situation: undecided
      doubt: false
      verdict: not-judged
      rules: []
