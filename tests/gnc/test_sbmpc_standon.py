"""SB-MPC v2 with a stand-on and a give-way duty at once, timed as the judge (marinetraffic.evaluation.compliance)
times them: the give-way action waits while the stand-on role's give-way ship is still in its early stage (Rule
17(a)(i) charges a stand-on ship's manoeuvre for anyone), and goes ahead once that ship is failing (Rule 17(a)(ii)) or
its own early stage is about to end (Rule 16); and the cost of a behaviour that leaves a ship abreast at its own
speed (the encounter never resolved), and only abreast at its own speed."""

from __future__ import annotations

import math

import numpy as np

from marinetraffic.evaluation.compliance import DEFAULT_COMPLIANCE
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan


def _meeting(course_deg, t_meet_nd):
    """(position, velocity) of a ship at 1 U on ``course_deg`` that reaches own ship's position at ``t_meet_nd``
    (own ship at the origin, heading north at 1 U)."""
    meet = np.array([t_meet_nd * L, 0.0])
    c = math.radians(course_deg)
    vel = U * np.array([math.cos(c), math.sin(c)])
    return meet - vel * t_meet_nd * L / U, vel


def _targets(*ships):
    return Targets(np.array([p for p, _ in ships]), np.array([v for _, v in ships]), np.full(len(ships), 0.5 * L))


GIVE_WAY_48 = _meeting(-90.0, 48.0)  # from starboard, 68 L away: own ship gives way, with 32 L/U of early stage
STAND_ON_48 = _meeting(15.0, 48.0)  # from port at 12 L, converging by 15 deg: own ship stands on (Imazu 10)


def test_the_give_way_action_waits_while_the_stand_on_roles_give_way_ship_has_time():
    planner = SbMpcV2()
    _, factor, state, info = _plan(planner, _targets(GIVE_WAY_48, STAND_ON_48))
    assert list(state.roles[0]) == [2, 3]  # crossing give-way, crossing stand-on
    assert state.nominal[0] and factor[0] == 1.0
    # alone, the give-way target is acted for at once
    _, _, alone, _ = _plan(planner, _targets(GIVE_WAY_48))
    assert not alone.nominal[0] and alone.chosen_offset_rad[0] > 0.0


def test_the_give_way_action_goes_ahead_once_the_stand_on_roles_give_way_ship_is_failing():
    # the converging ship 20 L/U from the meeting point, 5 L off: its early stage has passed, it has not acted
    planner = SbMpcV2()
    _, _, state, _ = _plan(planner, _targets(GIVE_WAY_48, _meeting(15.0, 20.0)))
    assert list(state.roles[0]) == [2, 3]
    assert not state.nominal[0] and state.chosen_offset_rad[0] > 0.0


def test_the_give_way_action_goes_ahead_when_its_own_early_stage_is_ending():
    # the give-way target 17 L/U from the meeting (24 L away): within deadline_margin_nd of Rule 16's early stage
    planner = SbMpcV2()
    _, _, state, _ = _plan(planner, _targets(_meeting(-90.0, 17.0), STAND_ON_48))
    assert list(state.roles[0]) == [2, 3]
    assert not state.nominal[0] and state.chosen_offset_rad[0] > 0.0


def _index(planner, offset_deg):
    offsets, factors, nominals = planner.params.grid
    return int(np.flatnonzero(np.isclose(np.degrees(offsets), offset_deg) & (factors == 1.0) & ~nominals)[0])


def test_a_ship_left_abreast_at_its_own_speed_costs_the_unresolved_term():
    # a ship 12 L on own port beam on own course at own speed: holding the path angle keeps it abreast
    beside = Targets(np.array([[0.0, -12.0 * L]]), np.array([[U, 0.0]]), np.array([0.5 * L]))
    with_term = SbMpcV2()
    without = SbMpcV2(SbMpcV2Params(k_unresolved=0.0))
    cost = _plan(with_term, beside)[3].cost[0]
    base = _plan(without, beside)[3].cost[0]
    hold, away = _index(with_term, 0.0), _index(with_term, 90.0)
    assert math.isclose(cost[hold] - base[hold], with_term.params.k_unresolved)
    assert cost[away] == base[away]  # turned away: 50 L apart at the horizon's end


def test_the_passing_distances_are_the_judges():
    # the stage thresholds have one owner, gnc.rule_thresholds (test_sbmpc_thresholds.py); the passing bands are
    # the judge's clearance bands
    p, judge = SbMpcV2Params(), DEFAULT_COMPLIANCE
    assert (p.minimum_passing_L, p.preferred_passing_L) == (judge.bands.minimum_L, judge.bands.preferred_L)


def test_the_give_way_action_does_not_wait_for_a_ship_that_fails_only_after_its_own_deadline():
    # the converging ship from port 68 L away: its early stage ends (24 L) about when own ship's does towards the
    # crossing ship from starboard, so waiting cannot keep Rule 17(a)(i) and only makes the give-way action late
    planner = SbMpcV2()
    _, _, state, _ = _plan(planner, _targets(GIVE_WAY_48, _meeting(90.0, 48.0)))
    assert list(state.roles[0]) == [2, 3]
    assert not state.nominal[0] and state.chosen_offset_rad[0] > 0.0


def test_only_a_ship_near_own_speed_is_unresolved():
    # abreast on own course at 0.9 U: holding the path angle, it is 5 L astern and 13 L away at the horizon's end,
    # opening at 0.04 U: unresolved.  A ship on the reciprocal course 15 L to starboard, abeam at the horizon's end
    # at 2 U relative (not opening yet), passes by itself: not charged
    abreast = Targets(np.array([[0.0, -12.0 * L]]), np.array([[0.9 * U, 0.0]]), np.array([0.5 * L]))
    meeting = Targets(np.array([[100.0 * L, 15.0 * L]]), np.array([[-U, 0.0]]), np.array([0.5 * L]))
    # A ship followed 6 L ahead at own speed (channel traffic, dead ahead) is not abreast: not charged either
    ahead = Targets(np.array([[6.0 * L, 0.0]]), np.array([[U, 0.0]]), np.array([0.5 * L]))
    for ship, charged in ((abreast, True), (meeting, False), (ahead, False)):
        planner = SbMpcV2()
        hold = _index(planner, 0.0)
        cost = _plan(planner, ship)[3].cost[0]
        base = _plan(SbMpcV2(SbMpcV2Params(k_unresolved=0.0)), ship)[3].cost[0]
        assert math.isclose(cost[hold] - base[hold], planner.params.k_unresolved if charged else 0.0, abs_tol=1e-12)
    # ... and without the speed gate the meeting ship would be charged (the test can tell the gate is there)
    ungated = SbMpcV2(SbMpcV2Params(unresolved_speed_U=5.0))
    base = _plan(SbMpcV2(SbMpcV2Params(k_unresolved=0.0)), meeting)[3].cost[0]
    cost = _plan(ungated, meeting)[3].cost[0]
    assert math.isclose(cost[hold] - base[hold], ungated.params.k_unresolved)
