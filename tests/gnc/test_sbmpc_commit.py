"""SB-MPC v2's commitment (Rule 8(b), no succession of small alterations): once a give-way manoeuvre has been
readily apparent (or an apparent alteration has been commanded), a behaviour that reduces the alteration costs
``k_commit`` while the role lasts; before that, with a stand-on role in the cost, and once the role has ended,
nothing is charged."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan


def _crossing(t_meet_nd=25.0):
    """A ship from starboard (course 250 deg at 1 U) reaching own ship's meeting point at ``t_meet_nd``."""
    meet = np.array([t_meet_nd * L, 0.0])
    c = math.radians(250.0)
    vel = U * np.array([math.cos(c), math.sin(c)])
    return Targets((meet - vel * t_meet_nd * L / U)[None, :], vel[None, :], np.array([0.5 * L]))


def _offsets_deg(planner):
    offsets, factors, nominals = planner.params.grid
    return np.degrees(offsets), factors, nominals


def _commit_charge(targets, *, course_deg, last_offset_deg, latch_with=None, **options):
    """Cost per behaviour with ``k_commit`` = 2 minus with 0, own ship on ``course_deg`` after a decision that
    chose ``last_offset_deg`` (the role latched at a first decision against ``latch_with``, default ``targets``)."""
    diffs = []
    for k in (0.0, 2.0):
        planner = SbMpcV2(SbMpcV2Params(k_commit=k, **options))
        _, _, state, _ = _plan(planner, targets if latch_with is None else latch_with)
        state = dataclasses.replace(state, course_offset_rad=np.array([math.radians(last_offset_deg)]),
                                    chosen_offset_rad=np.array([math.radians(last_offset_deg)]),
                                    nominal=np.array([False]))
        _, _, _, info = _plan(planner, targets, course=math.radians(course_deg), state=state)
        diffs.append(info.cost[0])
    return diffs[1] - diffs[0], planner


def test_an_apparent_give_way_alteration_is_not_reduced_while_the_role_lasts():
    target = _crossing()
    charge, planner = _commit_charge(target, course_deg=40.0, last_offset_deg=45.0)
    offsets, _, nominals = _offsets_deg(planner)
    fixed = ~nominals
    # the fixed behaviours between the path angle and 45 deg (which bring the crossing ship within commit_range_L)
    # are charged, 45 deg and more is not, and the charge is k_commit or nothing
    assert np.allclose(charge[fixed & (offsets >= 0.0) & (offsets < 44.0)], 2.0)
    assert np.all(np.isclose(charge, 0.0) | np.isclose(charge, 2.0))
    assert np.allclose(charge[fixed & (offsets >= 45.0)], 0.0)
    # the nominal behaviour (the return to the leg, a port correction here) is a reduction too
    assert np.allclose(charge[nominals], 2.0)


def test_a_reduction_that_keeps_the_ship_beyond_the_commit_range_is_free():
    """A reduction is charged only when it brings the committed role's ship within commit_range_L at the predicted
    closest approach: a shorter range charges a strict subset of the default's (20 L) charges."""
    target = _crossing()
    wide, _ = _commit_charge(target, course_deg=40.0, last_offset_deg=45.0)
    short, _ = _commit_charge(target, course_deg=40.0, last_offset_deg=45.0, commit_range_L=3.0)
    charged_wide, charged_short = wide > 1.0, short > 1.0
    assert np.all(charged_wide[charged_short])
    assert charged_short.sum() < charged_wide.sum()


def test_no_commitment_while_a_stand_on_role_is_in_the_cost():
    """A second ship crossing from port (own ship stands on for it): the choice stays free (Rule 17)."""
    give_way = _crossing()
    c = math.radians(110.0)
    vel = U * np.array([math.cos(c), math.sin(c)])
    meet = np.array([25.0 * L, 0.0])
    both = Targets(np.vstack([give_way.pos_m, meet - vel * 25.0 * L / U]), np.vstack([give_way.vel_mps, vel]),
                   np.array([0.5 * L, 0.5 * L]))
    planner = SbMpcV2()
    _, _, state, _ = _plan(planner, both)
    assert state.roles[0, 1] == colregs.CROSSING_STAND_ON
    charge, _ = _commit_charge(both, course_deg=40.0, last_offset_deg=45.0)
    assert np.allclose(charge, 0.0)


def test_no_commitment_before_the_manoeuvre_is_apparent():
    target = _crossing()
    planner = SbMpcV2()
    _, _, state, _ = _plan(planner, target)
    assert state.roles[0, 0] == colregs.CROSSING_GIVE_WAY and not state.apparent[0, 0]
    # own course still on the path angle: the 15 deg alteration commanded so far is not yet apparent
    charge, _ = _commit_charge(target, course_deg=0.0, last_offset_deg=15.0)
    assert np.allclose(charge, 0.0)


def test_an_apparent_alteration_commanded_is_held_before_it_is_achieved():
    """Own course 10 deg off the path angle after choosing 30 deg (the apparent alteration, not yet achieved: a
    first-order turn reaches 30 deg only asymptotically, and the return in between was the chattering of
    head-on-v1/v2): reductions are charged already."""
    target = _crossing()
    charge, planner = _commit_charge(target, course_deg=10.0, last_offset_deg=30.0)
    offsets, _, nominals = _offsets_deg(planner)
    assert np.allclose(charge[~nominals & (offsets >= 0.0) & (offsets < 29.0)], 2.0)
    assert np.allclose(charge[~nominals & (offsets >= 30.0)], 0.0)


def test_no_commitment_once_the_role_has_ended():
    """The target past its closest approach (astern and opening): the role is released, the return is free."""
    passed_pos = np.array([[-15.0 * L, 6.0 * L]])
    c = math.radians(250.0)
    passed = Targets(passed_pos, U * np.array([[math.cos(c), math.sin(c)]]), np.array([0.5 * L]))
    charge, planner = _commit_charge(passed, course_deg=40.0, last_offset_deg=45.0, latch_with=_crossing())
    assert np.allclose(charge, 0.0)


def test_commitment_params_are_checked():
    with pytest.raises(ValueError, match="k_commit"):
        SbMpcV2Params(k_commit=-1.0)
    with pytest.raises(ValueError, match="commit_tolerance_deg"):
        SbMpcV2Params(commit_tolerance_deg=0.0)
    with pytest.raises(ValueError, match="commit_range_L"):
        SbMpcV2Params(commit_range_L=-1.0)
