"""The ``apparent_wind`` option: off by default (observations unchanged), two more columns when on, checked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

import marinetraffic
from marinetraffic.envs import observations as obs
from marinetraffic.sim.vessels import KCS_MMG_STANDARD

U = KCS_MMG_STANDARD.design_speed_mps

WINDY = """\
format_version: 1
id: windy-test-v1
description: One ship heading north in a steady wind.
vessels:
  - {{name: own, type: kcs-mmg-standard, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U,
     route: [[30 L, 0 L]]}}
  - {{name: other, type: kcs-mmg-standard, control: constant, position: [20 L, 10 L], heading: 180 deg, speed: 0.5 U}}
{environment}
"""


def _env(environment="", **options):
    from marinetraffic import scenario

    return marinetraffic.parallel_env(scenario.loads(WINDY.format(environment=environment)), **options)


def _play(env, steps=15, seed=0):
    observations, _ = env.reset(seed=seed)
    rows = [observations["own"]]
    for k in range(steps):
        observations, *_ = env.step({"own": (k % 5)})
        rows.append(observations["own"])
    return np.array(rows)


@pytest.mark.parametrize("mode", ["paper", "neighbours"])
def test_off_by_default_and_the_other_columns_are_unchanged(mode):
    wind = "environment: {wind: {speed: 20 mps, from: 270 deg}}"
    plain = _env(wind, observation=mode)
    off = _env(wind, observation=mode, apparent_wind=False)
    on = _env(wind, observation=mode, apparent_wind=True)
    assert plain.apparent_wind is False
    a, b, c = _play(plain), _play(off), _play(on)
    assert np.array_equal(a, b)
    assert c.shape == (a.shape[0], a.shape[1] + 2)
    assert np.array_equal(c[:, :-2], a)  # the env's behaviour does not depend on the option
    width = plain.observation_space("own").shape[0]
    assert on.observation_space("own").shape == (width + 2,)
    assert on.observation_names == plain.observation_names + ("wind_speed", "wind_angle")
    assert all(on.observation_space("own").contains(row) for row in c)


@pytest.mark.parametrize("from_deg, sign", [(270.0, -1.0), (90.0, 1.0)])
def test_a_beam_wind_reads_by_hand_at_the_start(from_deg, sign):
    # Heading north at U over ground, a 20 m/s wind from the west (port beam) or the east (starboard beam): the air
    # moves at (0, +-20) relative to the ground, so relative to the ship at (-U, +-20).
    env = _env(f"environment: {{wind: {{speed: 20 mps, from: {from_deg} deg}}}}", apparent_wind=True)
    observations, _ = env.reset(seed=0)
    speed, angle = observations["own"][-2:]
    assert speed == pytest.approx(math.hypot(U, 20.0) / U, rel=1e-6)
    assert angle == pytest.approx(sign * math.atan2(20.0, U), abs=1e-6)


def test_calm_air_reads_the_ships_own_headwind():
    env = _env("", apparent_wind=True)
    rows = _play(env, steps=0)
    assert rows[0, -2] == pytest.approx(1.0, rel=1e-6)  # speed over ground = U, no wind
    assert rows[0, -1] == pytest.approx(0.0, abs=1e-9)


def test_gusts_are_read_at_the_time_of_the_observation():
    env = _env("environment: {wind: {speed: 20 mps, from: 0 deg, gusts: true}}", apparent_wind=True)
    observations, _ = env.reset(seed=3)
    w = env.world
    readings = []
    for _ in range(10):
        observations, *_ = env.step({"own": 2})  # rudder amidships
        vx, vy = w.velocity_mps[w.agent_ids[0]]
        gust = w.wind.speed(w.t_s)
        # a head wind: the air comes at the ship from ahead
        assert observations["own"][-2] == pytest.approx(math.hypot(gust + vx, vy) / U, rel=1e-5)
        readings.append(gust)
    assert np.ptp(readings) > 0.01  # the gust did change over the steps


def test_the_function_folds_angles_and_scales_speeds():
    out = obs.apparent_wind((0.0, 0.0), np.array([[0.0, -5.0], [3.0, 4.0]]), np.array([math.pi / 2, 0.0]),
                            np.array([5.0, 2.5]))
    # ship 0 heads east at 5 m/s... over ground it moves west: the wind comes from the east = dead astern
    assert out[0, 0] == pytest.approx(1.0)
    assert abs(out[0, 1]) == pytest.approx(math.pi)
    assert -math.pi <= out[0, 1] < math.pi
    assert out[1, 0] == pytest.approx(2.0)
    assert out[1, 1] == pytest.approx(math.atan2(4.0, 3.0))


def test_a_bad_value_is_refused():
    with pytest.raises(ValueError, match="apparent_wind"):
        _env("", apparent_wind="yes")
