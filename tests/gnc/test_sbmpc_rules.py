"""SB-MPC v2 against the COLREG rules the judge applies (marinetraffic.evaluation.compliance): the first action
in generated give-way and head-on geometries, Rule 15's crossing ahead read as the judge reads it (own ship crosses
the stand-on ship's track ahead of its bow), Rule 16's keep-well-clear for a collision late in the horizon, Rule
13(d)'s overtaking role held until past and clear, Rule 8(b)'s memory of an apparent manoeuvre, and the return to
the leg after an overtaking in the closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan


def _meeting(bearing_deg, course_deg, t_meet_nd, speed_U=1.0, miss_L=0.0):
    """A target on a straight course ``course_deg`` at ``speed_U`` that reaches the point own ship (at the origin,
    heading north at 1 U) reaches at ``t_meet_nd``, shifted by ``miss_L`` along own track; ``bearing_deg`` only
    names the geometry (it follows from the course)."""
    meet = np.array([t_meet_nd * L + miss_L * L, 0.0])
    c = math.radians(course_deg)
    vel = speed_U * U * np.array([math.cos(c), math.sin(c)])
    return Targets((meet - vel * t_meet_nd * L / U)[None, :], vel[None, :], np.array([0.5 * L]))


def _grid_index(planner, offset_deg, factor=1.0, nominal=False):
    offsets, factors, nominals = planner.params.grid
    hit = np.flatnonzero(np.isclose(np.degrees(offsets), offset_deg) & (factors == factor) & (nominals == nominal))
    return int(hit[0])


def test_first_action_is_not_to_port_in_generated_give_way_and_head_on_geometries():
    """Seeded random collision geometries: head-on (target course 180 +- 5 deg) and crossings from starboard
    (target courses 190-290 deg, i.e. the target on own starboard side heading across), meeting in 20-45 L/U.
    Wherever the pair classifier gives own ship a give-way role or head-on, the first decision acts and turns to
    starboard (never to port)."""
    rng = np.random.default_rng(2026)
    planner = SbMpcV2()
    checked = 0
    for _ in range(40):
        kind = rng.integers(2)
        course = 180.0 + rng.uniform(-5.0, 5.0) if kind == 0 else rng.uniform(190.0, 290.0)
        targets = _meeting(0.0, course, rng.uniform(20.0, 45.0), speed_U=rng.uniform(0.7, 1.2),
                           miss_L=rng.uniform(-1.0, 1.0))
        offset, _, state, _ = _plan(planner, targets)
        if state.roles[0, 0] not in (colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY):
            continue
        checked += 1
        assert not state.nominal[0], (course, state.roles[0, 0])
        assert offset[0] > 0.0, (course, math.degrees(offset[0]))
    assert checked >= 30


def test_crossing_ahead_of_the_stand_on_ship_is_the_judges_crossing_ahead():
    """A stand-on ship from starboard, slow, that own ship would pass 3-4 L ahead of by holding its course: that
    candidate carries the COLREG cost; a hard starboard turn, which passes astern of it, does not."""
    target = Targets(np.array([[10.0 * L, 8.0 * L]]), np.array([[0.0, -0.5 * U]]), np.array([0.5 * L]))
    costs = {}
    for kappa in (0.0, 8.0):
        planner = SbMpcV2(SbMpcV2Params(kappa_colreg=kappa))
        _, _, state, info = _plan(planner, target)
        assert state.roles[0, 0] == colregs.CROSSING_GIVE_WAY
        costs[kappa] = info.cost[0]
    planner = SbMpcV2()
    ahead, astern = _grid_index(planner, 0.0), _grid_index(planner, 90.0)
    assert costs[8.0][ahead] - costs[0.0][ahead] == pytest.approx(8.0)
    assert costs[8.0][astern] - costs[0.0][astern] == pytest.approx(0.0)


def test_a_collision_late_in_the_horizon_breaks_the_give_way_duty():
    """Rule 16 (keep well clear): a crossing from starboard that meets own ship at 45 L/U -- late enough that the
    time-discounted risk is small -- still makes holding on at full speed a COLREG violation, and the planner acts
    to starboard at once (the Imazu ships meet at 48 L/U)."""
    target = _meeting(0.0, 250.0, 45.0)
    costs = {}
    for kappa in (0.0, 8.0):
        planner = SbMpcV2(SbMpcV2Params(kappa_colreg=kappa))
        offset, factor, state, info = _plan(planner, target)
        costs[kappa] = info.cost[0]
    hold = _grid_index(planner, 0.0, nominal=True)
    assert costs[8.0][hold] - costs[0.0][hold] == pytest.approx(8.0)
    assert not state.nominal[0] and offset[0] > 0.0


def test_the_overtaking_role_holds_until_past_and_clear():
    """Rule 13(d): a ship own ship has been overtaking keeps that role past the closest approach, while it is
    abeam (not yet abaft own beam by 22.5 deg) or within close range, and only then is released."""
    planner = SbMpcV2()
    slow = U * np.array([[0.6, 0.0]])
    radius = np.array([0.5 * L])
    state = planner.initial_state(1, 1)
    # latched while astern of it (own ship overtaking)
    _, _, state, _ = _plan(planner, Targets(np.array([[12.0 * L, 0.5 * L]]), slow, radius), state=state)
    assert state.roles[0, 0] == colregs.OVERTAKING
    # abeam to port, 5 L off, TCPA < 0: still overtaking
    abeam = Targets(np.array([[-0.5 * L, -5.0 * L]]), slow, radius)
    _, _, held, _ = _plan(planner, abeam, pos=(0.0, 0.0), state=state)
    assert held.roles[0, 0] == colregs.OVERTAKING
    # 20 L astern and to port: past and clear, released (the pair opens: no new role)
    astern = Targets(np.array([[-20.0 * L, -5.0 * L]]), slow, radius)
    _, _, released, _ = _plan(planner, astern, state=held)
    assert released.roles[0, 0] == colregs.NONE


def test_a_manoeuvre_already_apparent_is_not_charged_again():
    """Rule 8(b) is asked of the manoeuvre once: while own ship's course is still the path angle, a small
    alteration costs k_apparent; once its course over ground is 35 deg off the path angle (the alteration made),
    it does not."""
    target = _meeting(0.0, 250.0, 25.0)
    small = _grid_index(SbMpcV2(), 15.0)
    diffs = {}
    for name, course in (("on the leg", 0.0), ("altered", math.radians(35.0))):
        costs = []
        for k in (0.0, 1.5):
            planner = SbMpcV2(SbMpcV2Params(k_apparent=k))
            _, _, state, _ = _plan(planner, target)  # the role is latched at the first decision
            costs.append(_plan(planner, target, course=course, state=state)[3].cost[0, small])
        diffs[name] = costs[1] - costs[0]
    assert diffs["on the leg"] == pytest.approx(1.5)
    assert diffs["altered"] == pytest.approx(0.0)


def test_returns_to_the_leg_after_overtaking_in_the_closed_loop():
    """Imazu case 3 (a ship at 0.7 U 4.2 NM ahead on the same course) on the MMG model: SB-MPC v2 overtakes, keeps
    clear and reaches the destination (the last session's planner ended such episodes wandering beside it)."""
    from marinetraffic.evaluation.clearance import min_clearance
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy

    record = run_episode("imazu-03-v1", load_policy("sbmpc"), 0)
    agent = record.agents[0]
    assert record.ending(agent)["end"] == "goal"
    length = record.meta["vessels"]["length_m"][record.vessel_index(agent)]
    assert min_clearance(record, agent).distance_m >= 2.0 * length
