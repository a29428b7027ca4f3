"""SB-MPC v2's return to the route for a ship that must arrive at its destination (``plan``'s ``arrive``): the
nominal behaviour steers for the destination within the LOS lookahead of it (not for a point beyond it, and never
for one closer than a ship length ahead), and a behaviour that leaves the destination out of reach at the return
angle, ``return_lead_L`` ahead along its prediction, costs ``k_return`` per ship length it is late (at most
``k_return``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L
from sbmpc_calls import plan as _plan

NO_TARGETS = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
DESTINATION = (30.0 * L, 0.0)  # the leg runs north from the origin


def _nominal(pos, arrive, **options):
    """(offset deg, nominal chosen) of a decision at ``pos`` on course north, no traffic."""
    planner = SbMpcV2(SbMpcV2Params(**options))
    offset, _, state, _ = _plan(planner, NO_TARGETS, pos=pos, leg_start=(0.0, 0.0), leg_end=DESTINATION,
                                arrive=np.array([arrive]))
    return math.degrees(float(offset[0])), bool(state.nominal[0])


@pytest.mark.parametrize("along_L, cross_L, look_L", [(28.0, 1.0, 2.0), (27.5, 2.0, 2.5), (29.5, 0.2, 1.0),
                                                      (29.8, 0.1, 1.0)])
def test_near_the_destination_the_nominal_behaviour_steers_for_it(along_L, cross_L, look_L):
    # within the 3 L lookahead of the destination the lookahead point is the destination itself (at most a ship
    # length ahead, closer: one length); LOS would aim 3 L ahead, past it
    arriving, chosen = _nominal((along_L * L, cross_L * L), True)
    passing, chosen_too = _nominal((along_L * L, cross_L * L), False)
    assert chosen and chosen_too
    assert arriving == pytest.approx(-math.degrees(math.atan(cross_L / look_L)), abs=1e-9)
    assert passing == pytest.approx(-math.degrees(math.atan(cross_L / 3.0)), abs=1e-9)
    assert arriving < passing < 0.0


def test_away_from_the_destination_the_nominal_behaviour_is_los():
    arriving, chosen = _nominal((10.0 * L, 1.0 * L), True)
    assert chosen and arriving == pytest.approx(-math.degrees(math.atan(1.0 / 3.0)), abs=1e-9)
    assert arriving == pytest.approx(_nominal((10.0 * L, 1.0 * L), False)[0], abs=1e-12)


@pytest.mark.parametrize("along_L, arrive, toward", [(28.0, True, True), (28.0, False, False), (10.0, True, False),
                                                    (31.0, True, False)])
def test_the_planner_reports_when_its_nominal_steers_for_the_destination(along_L, arrive, toward):
    # the SB-MPC policy hands the nominal behaviour to LOS-PID's own law except then (LOS-PID would aim past it):
    # the planner, which owns the test, says so in its state (28 L: within the 3 L lookahead; 31 L: past the end)
    planner = SbMpcV2(SbMpcV2Params())
    _, _, state, _ = _plan(planner, NO_TARGETS, pos=(along_L * L, 0.5 * L), leg_start=(0.0, 0.0),
                           leg_end=DESTINATION, arrive=np.array([arrive]))
    assert bool(state.toward_destination[0]) is toward
    assert bool(state.take(np.array([0])).toward_destination[0]) is toward


def _return_charge(pos, arrive=True, **options):
    """Cost per behaviour with ``k_return`` = 2 minus with 0 (grid order), own ship at ``pos`` on course north."""
    costs = []
    for k in (0.0, 2.0):
        planner = SbMpcV2(SbMpcV2Params(k_return=k, **options))
        _, _, _, info = _plan(planner, NO_TARGETS, pos=pos, leg_start=(0.0, 0.0), leg_end=DESTINATION,
                              arrive=np.array([arrive]))
        costs.append(info.cost[0])
    offsets, factors, nominals = planner.params.grid
    return costs[1] - costs[0], np.degrees(offsets), factors, nominals


def test_holding_off_the_leg_past_the_last_point_of_return_is_charged():
    # 6 L off the leg with 10 L to go: still in time at 35 deg now (6 < 10 tan 35 = 7.0), but not 2 L on (8 tan 35
    # = 5.6): holding the course north is late by 6 - 8 tan 35 L there
    charge, offsets, factors, nominals = _return_charge((20.0 * L, 6.0 * L), return_lead_L=1.75)
    keep = factors == 1.0
    hold = keep & ~nominals & np.isclose(offsets, 0.0)
    late_L = 6.0 - 8.0 * math.tan(math.radians(35.0))
    assert charge[hold][0] == pytest.approx(2.0 * late_L, rel=1e-9)
    # turning away is later still, turning back is less late (a steep return is in time), the nominal return too
    assert charge[keep & ~nominals & np.isclose(offsets, 30.0)][0] > charge[hold][0]
    assert charge[keep & ~nominals & np.isclose(offsets, -60.0)][0] == 0.0
    assert charge[keep & nominals][0] < charge[hold][0]
    assert np.all(charge >= 0.0) and np.all(charge <= 2.0 + 1e-12)


def test_the_return_charge_saturates_at_k_return():
    charge, offsets, factors, nominals = _return_charge((25.0 * L, 9.0 * L))
    hold = (factors == 1.0) & ~nominals & np.isclose(offsets, 0.0)
    assert charge[hold][0] == pytest.approx(2.0, rel=1e-12)


@pytest.mark.parametrize("pos_L, arrive", [((10.0, 2.0), True), ((20.0, 6.0), False), ((25.0, 9.0), False)])
def test_no_return_charge_in_time_or_without_a_destination_to_reach(pos_L, arrive):
    charge, _, _, _ = _return_charge((pos_L[0] * L, pos_L[1] * L), arrive=arrive, return_lead_L=1.75)
    assert np.all(charge == 0.0)


@pytest.mark.parametrize("field, value", [("k_return", -1.0), ("return_lead_L", 0.0), ("arrival_radius_L", -0.1)])
def test_return_settings_are_checked(field, value):
    with pytest.raises(ValueError, match=field):
        SbMpcV2Params(**{field: value})


def _follower_costs(cross_L, arrive):
    """Costs (grid order) of own ship 3 L before its destination and ``cross_L`` off its leg, course north at 1 U,
    with a ship 6 L astern on the leg at 2 U: it would touch own ship 5 L/U on, after own ship's arrival at 3 L/U."""
    from sbmpc_calls import U
    follower = Targets(np.array([[21.0 * L, 0.0]]), np.array([[2.0 * U, 0.0]]), np.array([0.5 * L]))
    planner = SbMpcV2(SbMpcV2Params(k_return=0.0))
    _, _, _, info = _plan(planner, follower, pos=(27.0 * L, cross_L * L), leg_start=(0.0, 0.0), leg_end=DESTINATION,
                          arrive=np.array([arrive]))
    offsets, factors, nominals = planner.params.grid
    keep = factors == 1.0
    return info.cost[0], keep & nominals, keep & ~nominals & np.isclose(np.degrees(offsets), 0.0)


def test_a_ship_that_arrives_is_not_charged_for_a_follower_that_catches_up_only_after():
    arriving, nominal, _ = _follower_costs(0.0, True)
    passing, _, _ = _follower_costs(0.0, False)
    # on the leg, the nominal behaviour arrives: the follower's contact after the arrival no longer counts (the
    # risk before it, closing from 6 L to 2.5 L astern, still does)
    assert 0.0 < arriving[nominal][0] < passing[nominal][0] - 1.0


def test_a_prediction_that_misses_the_destination_keeps_every_risk():
    # 2 L off the leg, holding the path angle passes the destination's perpendicular 2 L off it: the ship stays in
    # the water and the follower's risk counts as for a ship that does not arrive
    arriving, _, hold = _follower_costs(2.0, True)
    passing, _, _ = _follower_costs(2.0, False)
    assert arriving[hold][0] == pytest.approx(passing[hold][0], abs=1e-12)
