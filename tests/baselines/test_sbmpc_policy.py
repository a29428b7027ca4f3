"""The SB-MPC policies end to end: ``sbmpc`` (v2, rudder+speed) and ``sbmpc-v1`` (the 0.1 planner) on Imazu cases,
the chart on nav, and the speed command."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.baselines.sbmpc import SbMpcAvoider, SbMpcV2Avoider, speed_fraction
from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.evaluation.clearance import min_clearance
from marinetraffic.evaluation.record import run_episode
from marinetraffic.policies import load_policy
from marinetraffic.sim import telegraph, vessels


def test_both_versions_are_registered():
    v2, v1 = load_policy("sbmpc"), load_policy("sbmpc-v1")
    assert isinstance(v2, SbMpcV2Avoider) and (v2.name, v2.version, v2.action) == ("sbmpc", "2.4", "rudder+speed")
    assert isinstance(v1, SbMpcAvoider) and (v1.name, v1.version, v1.action) == ("sbmpc-v1", "1", "continuous")


@pytest.mark.parametrize("case", ["imazu-01-v1", "imazu-02-v1"])
def test_v2_gives_way_to_starboard_and_reaches_the_goal(case):
    policy = load_policy("sbmpc")
    record = run_episode(case, policy, 0)
    assert record.ending("own")["end"] == "goal"
    assert min_clearance(record, "own").distance_m / 230.0 >= 1.0
    # The first alteration is to starboard: own ship's track bends east (+y) of its northbound route first.
    y = record.position_m[:, record.vessel_index("own"), 1]
    first = np.flatnonzero(np.abs(y) > 0.5 * 230.0)[0]
    assert y[first] > 0.0


def test_nav_carries_the_chart_and_the_telegraph():
    env = MarineTrafficEnv("narrow-channel-v2", action="rudder+speed")
    _, infos = env.reset(seed=0)
    nav = infos["north1"]["nav"]
    chart = nav.chart
    assert not chart.is_empty and chart is infos["south1"]["nav"].chart  # built once per episode
    assert chart.boundary.shape == (4, 2) and chart.segments.shape[0] == 12 + 4
    assert chart.clearance(nav.position_m[None])[0] > 0.0
    assert nav.telegraph == telegraph.for_vessel(vessels.get_vessel("kcs-mmg-standard"))


def test_speed_fraction_inverts_the_telegraph():
    t = telegraph.for_vessel(vessels.get_vessel("kcs-mmg-standard"))
    for fraction in (-1.0, -0.5, 0.0, 0.4, 1.0):
        assert math.isclose(speed_fraction(t, t.speed_mps(fraction)), fraction, abs_tol=1e-12)
    assert speed_fraction(t, 10 * t.speed_high_mps) == 1.0


def test_v2_commands_the_planned_fraction_of_the_ordered_speed():
    # narrow-channel-v2's ships sail at 0.6-0.8 U: "keep" must not push them to the design speed; "slow" and "stop"
    # are fractions of that ordered speed, floored at the hull's lowest validated speed.
    policy = load_policy("sbmpc")
    env = MarineTrafficEnv("narrow-channel-v2", action=policy.action)
    observations, infos = env.reset(seed=0)
    policy.reset(0)
    speeds = {a: float(np.hypot(*infos[a]["nav"].velocity_mps)) for a in observations}
    actions = policy.act(observations, infos)
    factors = policy.last_speed_factor
    assert 1.0 in factors.values()
    for agent, action in actions.items():
        t = infos[agent]["nav"].telegraph
        assert action.shape == (2,) and -1.0 <= action[0] <= 1.0
        wanted = max(factors[agent] * speeds[agent], t.speed_low_mps)
        assert math.isclose(t.speed_mps(float(action[1])), wanted, rel_tol=1e-5)


@pytest.mark.parametrize("case", ["island-crossing-v1", "harbour-entrance-v1"])
def test_v2_reaches_the_destination_of_a_land_scenario_in_time(case):
    # Land beyond the destination (island-crossing-v1: the area boundary 10 L behind it) or straight on beyond a
    # turn of the route (harbour-entrance-v1) used to be charged to every full-speed behaviour: the ship crept
    # along at half speed and ran out of time (0.2.0 changelog).
    policy = load_policy("sbmpc")
    record = run_episode(case, policy, 0)
    assert record.ending("own")["end"] == "goal"
    assert min_clearance(record, "own").distance_m / 230.0 >= 1.0
