"""One open-loop call of :meth:`marinetraffic.gnc.sbmpc.SbMpcV2.plan` for a single KCS own ship on a straight
north-bound leg, shared by the SB-MPC v2 test files."""

from __future__ import annotations

import math

import numpy as np

from marinetraffic.gnc.avoidance import PathRef
from marinetraffic.sim.vessels import KCS

L = KCS.length_m
U = KCS.design_speed_mps


def plan(planner, targets, *, pos=(0.0, 0.0), course=0.0, state=None, chart=None, leg_start=None, leg_end=None,
         arrive=None):
    """Own ship at ``pos`` (m) on ``course`` (rad) at 1 U, its leg starting at ``leg_start`` (default: ``pos``) and,
    if given, ending at ``leg_end`` (m); returns ``planner.plan(..., return_info=True)``."""
    pos = np.array([pos], dtype=float)
    vel = U * np.array([[math.cos(course), math.sin(course)]])
    start = pos if leg_start is None else np.array([leg_start], dtype=float)
    path = PathRef(start, np.array([0.0]), np.array([3.0 * L]))
    state = planner.initial_state(1, targets.m) if state is None else state
    return planner.plan(state, pos, vel, np.array([0.0]), np.array([L]), np.array([U]), targets, path=path,
                        own_radius_m=np.array([0.5 * L]), target_mask=None, chart=chart,
                        leg_end_m=None if leg_end is None else np.array([leg_end], dtype=float), arrive=arrive,
                        return_info=True)
