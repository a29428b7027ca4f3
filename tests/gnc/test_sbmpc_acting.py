"""SB-MPC v2's stand-on ship acting for a give-way ship that does not give way (Rule 17(b)): taking nearly that
ship's velocity leaves the encounter hanging, and costs the unresolved-encounter term at any range."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import Targets
from marinetraffic.gnc.sbmpc import SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan


def _one(pos, course_deg, speed_U):
    c = math.radians(course_deg)
    return Targets(np.array([pos], dtype=float), speed_U * U * np.array([[math.cos(c), math.sin(c)]]),
                   np.array([0.5 * L]))


def _offset_cost(info, planner, deg):
    g = np.flatnonzero(np.isclose(planner._offsets, math.radians(deg)) & ~planner._nominal
                       & (planner._factors == 1.0))[0]
    return float(info.cost[0, g])


# Imazu 4 at t = 620 s (measured): the crossing ship from port (45 deg, 1 U) has not given way and own ship, standing
# on, now acts (Rule 17(b))
OWN_4 = (-3313.0, 0.0)
CROSSING_4 = _one((-2394.0, -2394.0), 45.0, 1.0)
LEG_4 = dict(pos=OWN_4, leg_start=(-48.0 * L, 0.0), leg_end=(48.0 * L, 0.0), arrive=np.array([True]))


def test_an_acting_stand_on_ship_does_not_take_the_give_way_ships_velocity():
    planner = SbMpcV2()
    without = SbMpcV2(SbMpcV2Params(k_unresolved=0.0))
    _, _, state, info = _plan(planner, CROSSING_4, **LEG_4)
    _, _, _, base = _plan(without, CROSSING_4, **LEG_4)
    assert state.roles[0, 0] == colregs.CROSSING_STAND_ON and state.acting[0, 0]
    # 60 deg: 15 deg off the crossing ship's course at the same speed, 0.26 U relative and opening (at 0.24 U: the
    # abreast test alone does not charge it); 75 and 90 deg part at 0.52 and 0.77 U
    assert _offset_cost(info, planner, 60.0) - _offset_cost(base, without, 60.0) == pytest.approx(
        planner.params.k_unresolved)
    for deg in (75.0, 90.0):
        assert _offset_cost(info, planner, deg) == _offset_cost(base, without, deg)
    assert state.chosen_offset_rad[0] != pytest.approx(math.radians(60.0))
