"""SB-MPC v2's unresolved-encounter term for a ship that must arrive (``plan``'s ``arrive``): a ship with no encounter
open, crossing (a prospective crossing role), that at the prediction's end is closing to pass clear (at least the minimum passing distance, within the
classifier's TCPA window) only after own ship has passed its destination's perpendicular is not charged; the same
ship is charged when own ship has no destination to reach, when the passing comes before the arrival, when it
would pass too close, and when its role is latched."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan

HORIZON_ND = SbMpcV2Params().horizon_nd
CROSSING_DEG = 10.0  # the target's course: converging from port at own speed (0.17 U relative)


def _converging(end_rel_L):
    """A ship on course 10 deg at 1 U placed so that, when own ship holds north at 1 U from the origin, it is at
    ``end_rel_L`` (L, relative to own ship) at the horizon's end."""
    c, s = math.cos(math.radians(CROSSING_DEG)), math.sin(math.radians(CROSSING_DEG))
    end = np.array([HORIZON_ND + end_rel_L[0], end_rel_L[1]])
    start = end - HORIZON_ND * np.array([c, s])
    return Targets(np.array([start * L]), np.array([[c * U, s * U]]), np.array([0.5 * L]))


def _extrapolated(end_rel_L):
    """(TCPA in L/U, DCPA in L) of the pair from the horizon's end, own ship holding north at 1 U."""
    r = np.asarray(end_rel_L, dtype=float)
    dv = np.array([math.cos(math.radians(CROSSING_DEG)) - 1.0, math.sin(math.radians(CROSSING_DEG))])
    tcpa = -float(r @ dv) / float(dv @ dv)
    return tcpa, float(np.hypot(*(r + tcpa * dv)))


def _unresolved_charge(targets, *, destination_L, arrive, state=None):
    """The unresolved term in the cost of holding the path angle (cost with k_unresolved = 1 minus with 0)."""
    costs = []
    for k in (0.0, 1.0):
        planner = SbMpcV2(SbMpcV2Params(k_unresolved=k))
        st = None
        if state is not None:
            st = planner.initial_state(1, targets.m)
            st.roles[:] = state
        _, _, _, info = _plan(planner, targets, leg_start=(0.0, 0.0), leg_end=(destination_L * L, 0.0),
                              arrive=np.array([arrive]), state=st)
        costs.append(info.cost[0])
    offsets, factors, nominals = planner.params.grid
    hold = int(np.flatnonzero(np.isclose(offsets, 0.0) & (factors == 1.0) & ~nominals)[0])
    return costs[1][hold] - costs[0][hold], info


CLEAR = (5.0, -9.0)  # 10.3 L off, 24 deg before the port beam, closing to pass 4.2 L in 54 L/U
CLOSE = (1.0, -9.0)  # the same, closing to pass 0.3 L


def test_the_geometry_is_what_the_tests_say():
    tcpa, dcpa = _extrapolated(CLEAR)
    assert 10.0 < tcpa <= colregs.DEFAULT_PARAMS.tcpa_window_nd and dcpa > 1.0 + SbMpcV2Params().minimum_passing_L
    tcpa, dcpa = _extrapolated(CLOSE)
    assert 10.0 < tcpa <= colregs.DEFAULT_PARAMS.tcpa_window_nd and dcpa < 1.0


def test_a_ship_passing_clear_only_after_the_arrival_is_not_unresolved():
    # destination 60 L ahead: own ship holding north passes its perpendicular 10 L/U after the horizon's end, the
    # pair's closest approach (4.2 L) comes 54 L/U after it
    charge, info = _unresolved_charge(_converging(CLEAR), destination_L=60.0, arrive=True)
    assert info.latched[0, 0] == colregs.NONE  # no encounter open: beyond the gate's TCPA window now
    assert info.roles[0, 0] == colregs.CROSSING_STAND_ON  # its prospective role: crossing from port
    assert charge == 0.0


def test_without_a_destination_to_reach_the_same_ship_is_unresolved():
    charge, _ = _unresolved_charge(_converging(CLEAR), destination_L=60.0, arrive=False)
    assert charge == pytest.approx(1.0)


def test_a_passing_before_the_arrival_is_own_ship_s_to_settle():
    # destination 200 L ahead: own ship is still on its way at the pair's closest approach
    charge, _ = _unresolved_charge(_converging(CLEAR), destination_L=200.0, arrive=True)
    assert charge == pytest.approx(1.0)


def test_a_ship_closing_to_pass_too_close_is_unresolved_even_after_the_arrival():
    charge, _ = _unresolved_charge(_converging(CLOSE), destination_L=60.0, arrive=True)
    assert charge == pytest.approx(1.0)


def test_a_ship_with_a_latched_role_is_unresolved_even_after_the_arrival():
    # the same ship with its crossing role latched (held from the state: in range, closing): the encounter is open
    charge, info = _unresolved_charge(_converging(CLEAR), destination_L=60.0, arrive=True,
                                      state=colregs.CROSSING_STAND_ON)
    assert info.latched[0, 0] == colregs.CROSSING_STAND_ON
    assert charge == pytest.approx(1.0)


def test_a_ship_abreast_at_own_speed_stays_unresolved_for_a_ship_that_arrives():
    # on own course at own speed 12 L to port: never closing, so never settled by a passing
    beside = Targets(np.array([[0.0, -12.0 * L]]), np.array([[U, 0.0]]), np.array([0.5 * L]))
    charge, _ = _unresolved_charge(beside, destination_L=60.0, arrive=True)
    assert charge == pytest.approx(1.0)
