"""SB-MPC v2's turns to port as the judge (marinetraffic.evaluation.compliance) measures them: from own course at the
encounter's start.  Rule 17(c): a stand-on ship does not alter to port for a vessel on its port side, including the
crossing the judge opens when own ship returns to its leg across the bow of a ship it has overtaken (the overtaking
role held past the closest approach by Rule 13(d)); Rules 14 and 15: a head-on or crossing give-way ship does not
alter to port of its course at the encounter's start while the other ship is closing."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params, SbMpcV2State

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan

KAPPA = SbMpcV2Params().kappa_colreg


def _one(pos, course_deg, speed_U):
    c = math.radians(course_deg)
    return Targets(np.array([pos], dtype=float), speed_U * U * np.array([[math.cos(c), math.sin(c)]]),
                   np.array([0.5 * L]))


def _nominal_cost(info, planner):
    return float(info.cost[0, int(np.flatnonzero(planner._nominal & (planner._factors == 1.0))[0])])


def _offset_cost(info, planner, deg):
    g = np.flatnonzero(np.isclose(planner._offsets, math.radians(deg)) & ~planner._nominal
                       & (planner._factors == 1.0))[0]
    return float(info.cost[0, g])


# Imazu 7 at t = 1336 s (measured): own ship 10 L to starboard of its leg, just past the ship it overtook (0.7 U,
# 2.6 L astern of own beam, on the leg); the leg runs north from 48 L south to 48 L north of the origin
OWN_7 = (4440.0, 2347.0)
SLOW_7 = _one((3840.0, 0.0), 0.0, 0.7)
LEG_7 = dict(pos=OWN_7, leg_start=(-48.0 * L, 0.0), leg_end=(48.0 * L, 0.0), arrive=np.array([True]))


def _overtaking_held():
    """A state in which the slow ship's overtaking role has latched (own course 0, its motion unchanged)."""
    s = SbMpcV2State.initial(1, 1)
    return dataclasses.replace(s, roles=np.array([[colregs.OVERTAKING]]), target_speed_mps=np.array([[0.7 * U]]))


def test_the_return_across_the_bow_of_a_ship_overtaken_is_a_port_turn_of_a_stand_on_ship():
    planner = SbMpcV2()
    off = SbMpcV2(SbMpcV2Params(standon_port_passing_L=0.0))  # the risk never persists: the term cannot fire
    _, _, state, info = _plan(planner, SLOW_7, state=_overtaking_held(), **LEG_7)
    _, _, _, info_off = _plan(off, SLOW_7, state=_overtaking_held(), **LEG_7)
    assert state.roles[0, 0] == colregs.OVERTAKING  # held past the closest approach (Rule 13(d))
    # the nominal return (35 deg to port) opens a crossing in which own ship stands on, and goes on turning to port
    assert _nominal_cost(info, planner) - _nominal_cost(info_off, off) == pytest.approx(KAPPA)
    assert not state.nominal[0]
    # a 15 deg return passes the slow ship far enough to open no such encounter, and is not charged
    assert _offset_cost(info, planner, -15.0) == _offset_cost(info_off, off, -15.0)
    # holding the course or turning to starboard is never a port turn
    for deg in (0.0, 30.0):
        assert _offset_cost(info, planner, deg) == _offset_cost(info_off, off, deg)


def test_without_a_held_role_no_crossing_is_predicted():
    # the same geometry with no latched role: a gate predicted for a ship without a role was measured unreliable
    # (Imazu 19 and 21), so the term is not applied
    planner = SbMpcV2()
    off = SbMpcV2(SbMpcV2Params(standon_port_passing_L=0.0))
    _, _, state, info = _plan(planner, SLOW_7, **LEG_7)
    _, _, _, info_off = _plan(off, SLOW_7, **LEG_7)
    assert state.roles[0, 0] == colregs.NONE
    assert np.array_equal(info.cost, info_off.cost)


def _standon_port_vessel():
    # a ship converging from port at 1 U on 30 deg, 30 L/U from meeting own ship: own ship stands on, not yet acting
    # (the give-way ship is still in its early stage); own ship is 6 L to starboard of its leg, so the nominal
    # return turns it to port, towards that ship
    meet = np.array([30.0 * L, 6.0 * L])
    c = math.radians(30.0)
    vel = U * np.array([math.cos(c), math.sin(c)])
    return Targets((meet - vel * 30.0 * L / U)[None, :], vel[None, :], np.array([0.5 * L]))


def _with_start_course(state, deg):
    return dataclasses.replace(state, own_course_rad=np.array([[math.radians(deg)]]))


def test_a_stand_on_ship_does_not_turn_to_port_of_its_course_at_the_encounters_start_for_a_vessel_to_port():
    planner = SbMpcV2()
    ship = _standon_port_vessel()
    kw = dict(pos=(0.0, 6.0 * L), leg_start=(-40.0 * L, 0.0))
    _, _, latched, _ = _plan(planner, ship, **kw)
    assert latched.roles[0, 0] == colregs.CROSSING_STAND_ON and not latched.acting[0, 0]
    assert latched.own_course_rad[0, 0] == 0.0  # own course over ground when the role latched
    _, _, _, info = _plan(planner, ship, state=latched, **kw)
    # the same decision had the encounter started with own ship on 45 deg to port: the return (35 deg to port) and a
    # 30 deg port turn are then to starboard of that course, and not charged
    _, _, _, other = _plan(planner, ship, state=_with_start_course(latched, -45.0), **kw)
    assert _nominal_cost(info, planner) - _nominal_cost(other, planner) == pytest.approx(KAPPA)
    assert _offset_cost(info, planner, -30.0) - _offset_cost(other, planner, -30.0) == pytest.approx(KAPPA)
    assert _offset_cost(info, planner, 0.0) == _offset_cost(other, planner, 0.0)
    assert _offset_cost(info, planner, 30.0) == _offset_cost(other, planner, 30.0)


def test_a_vessel_on_the_starboard_side_is_not_rule_17c():
    # the mirror image (the give-way ship converging from starboard, own ship 6 L to port of its leg): the judge's
    # Rule 17(c) is for a vessel on own port side; a return to starboard is not a port turn either
    planner = SbMpcV2()
    meet = np.array([30.0 * L, -6.0 * L])
    c = math.radians(-30.0)
    vel = U * np.array([math.cos(c), math.sin(c)])
    ship = Targets((meet - vel * 30.0 * L / U)[None, :], vel[None, :], np.array([0.5 * L]))
    kw = dict(pos=(0.0, -6.0 * L), leg_start=(-40.0 * L, 0.0))
    _, _, latched, _ = _plan(planner, ship, **kw)
    assert latched.roles[0, 0] == colregs.CROSSING_GIVE_WAY  # from starboard, own ship gives way
    # so take a ship that overtakes own ship from its starboard quarter: own ship stands on (being overtaken)
    vel = 1.6 * U * np.array([1.0, 0.0])
    ship = Targets(np.array([[-8.0 * L, -3.0 * L]]), vel[None, :], np.array([0.5 * L]))
    _, _, latched, _ = _plan(planner, ship, pos=(0.0, -2.0 * L), leg_start=(-40.0 * L, 0.0))
    assert latched.roles[0, 0] == colregs.BEING_OVERTAKEN
    _, _, _, info = _plan(planner, ship, state=latched, pos=(0.0, -2.0 * L), leg_start=(-40.0 * L, 0.0))
    _, _, _, other = _plan(planner, ship, state=_with_start_course(latched, -45.0), pos=(0.0, -2.0 * L),
                           leg_start=(-40.0 * L, 0.0))
    for deg in (-30.0, -15.0, 0.0, 30.0):
        assert _offset_cost(info, planner, deg) == _offset_cost(other, planner, deg)


def _crossing_give_way():
    # a ship 10 L ahead and 3 L to starboard on 300 deg at 1 U, closing, its passing predicted at 6.2 L clearance (the
    # risk does not persist at the present motions): own ship gives way; a port turn passes astern of it (no
    # crossing ahead, no close passing), so only its being to port of the course at the encounter's start counts
    c = math.radians(-60.0)
    return Targets(np.array([[10.0 * L, 3.0 * L]]), U * np.array([[math.cos(c), math.sin(c)]]), np.array([0.5 * L]))


def test_a_give_way_ship_does_not_turn_to_port_of_its_course_at_the_start_while_the_other_closes():
    planner = SbMpcV2()
    ship = _crossing_give_way()
    _, _, latched, _ = _plan(planner, ship)
    assert latched.roles[0, 0] == colregs.CROSSING_GIVE_WAY
    assert latched.own_course_rad[0, 0] == 0.0
    _, _, _, info = _plan(planner, ship, state=latched)
    # the same call with the encounter started on a course 45 deg to port of the present one: a 30 deg port turn
    # is then to starboard of it
    _, _, _, other = _plan(planner, ship, state=_with_start_course(latched, -45.0))
    assert _offset_cost(info, planner, -30.0) - _offset_cost(other, planner, -30.0) == pytest.approx(KAPPA)
    assert _offset_cost(info, planner, 30.0) == _offset_cost(other, planner, 30.0)

