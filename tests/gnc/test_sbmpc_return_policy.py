"""The ``sbmpc`` policy's nominal steering near the destination: within the LOS lookahead of it, the planner's
course for the destination replaces LOS-PID's own law (which aims at a point past the destination); elsewhere the
nominal behaviour is LOS-PID's law itself (offset 0)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.policies import load_policy

_NAV_FIELDS = ("length_m", "design_speed_mps", "size_m", "chart", "telegraph", "route_m", "leg_start_m", "leg_end_m",
               "leg_index")


def _course_at(remaining_L, cross_L):
    """(course the policy steers, path angle) for own ship of crossing-stand-on-v2 placed ``remaining_L`` before its
    destination and ``cross_L`` to starboard of its leg, on the path angle at its design speed, alone."""
    policy = load_policy("sbmpc")
    env = MarineTrafficEnv("crossing-stand-on-v2", action=policy.action)
    _, infos = env.reset(seed=0)
    policy.reset(0)
    real = infos["own"]["nav"]
    start, end = np.asarray(real.leg_start_m, float), np.asarray(real.leg_end_m, float)
    pi_p = math.atan2(*(end - start)[::-1])
    along, starboard = np.array([math.cos(pi_p), math.sin(pi_p)]), np.array([-math.sin(pi_p), math.cos(pi_p)])
    L = real.length_m
    nav = SimpleNamespace(**{f: getattr(real, f) for f in _NAV_FIELDS})
    nav.position_m = end - remaining_L * L * along + cross_L * L * starboard
    nav.velocity_mps = real.design_speed_mps * along
    nav.obstacles = {"position_m": np.zeros((0, 2)), "velocity_mps": np.zeros((0, 2)), "size_m": np.zeros(0),
                     "moving": np.zeros(0, dtype=bool)}
    memory = policy._memory_on_leg("own", nav)
    psi_los = pi_p - math.atan(cross_L / 3.0)  # any course: the policy's offset is relative to it
    assert len(nav.route_m) == 1  # the last leg: the destination is to be reached
    return psi_los + policy.course_offset("own", nav, memory, psi_los), pi_p, psi_los


def test_within_the_lookahead_the_policy_steers_for_the_destination():
    course, pi_p, _ = _course_at(2.0, 1.0)
    assert course == pytest.approx(pi_p - math.atan(1.0 / 2.0), abs=1e-9)


def test_away_from_the_destination_the_policy_keeps_los_pid_s_law():
    course, _, psi_los = _course_at(10.0, 0.5)
    assert course == psi_los  # offset exactly 0: LOS-PID's own guidance law steers
