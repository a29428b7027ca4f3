"""The PPO baseline's turning routes in wind and current (baselines/ppo/scenarios/static-legs-weather-v1.yaml)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from marinetraffic.baselines.ppo import families as fam
from marinetraffic.envs.vector import MarineTrafficVectorEnv, make_vector_env
from marinetraffic.scenario import load

KN = 1852.0 / 3600.0
WEATHER = fam.Family("static-legs-weather", "static-legs-weather-v1", 1)


def test_the_weather_legs_draw_wind_and_current_from_every_quarter_on_static_legs_routes():
    scenario, legs = load(WEATHER.resolved()), load(fam.Family("s", "static-legs-v1", 1).resolved())
    winds, currents = [], []
    for seed in range(40):
        inst = scenario.sample(seed)
        own = inst.vessels[0]
        assert own.type == "kcs-mmg-standard" and inst.termination.waypoint_acceptance == "along-track"
        assert 2 <= len(own.route_m) <= 4 and inst.wind.gusts
        assert 0.0 <= inst.wind.speed_mps <= 30 * KN and math.hypot(*inst.current_mps) <= 1.5 * KN + 1e-12
        winds.append(inst.wind.from_rad)
        currents.append(math.atan2(inst.current_mps[1], inst.current_mps[0]))
        # the same routes as static-legs-v1 in the hull's own lengths: the generator's draw is the weather's sibling
        dry = legs.sample(seed)
        scale = inst.reference_length_m / dry.reference_length_m
        np.testing.assert_allclose(own.route_m, np.asarray(dry.vessels[0].route_m) * scale)
    for angles in (winds, currents):  # every quarter of the compass
        assert set(np.floor((np.asarray(angles) % (2 * math.pi)) / (math.pi / 2)).astype(int)) == {0, 1, 2, 3}


def test_the_compiled_kernel_serves_the_weather_legs_with_the_speed_action():
    env = make_vector_env(2, WEATHER.resolved(), observation="neighbours", action="rudder+speed")
    assert isinstance(env, MarineTrafficVectorEnv)
    obs, _ = env.reset(seed=3)
    assert np.isfinite(obs).all()


def test_ppo_v14_is_ppo_v12_with_the_weather_legs_after_the_earlier_families():
    pytest.importorskip("torch")
    from marinetraffic.baselines.ppo.train import CONFIGS, PPOConfig

    assert CONFIGS["ppo-v14"] == dataclasses.replace(CONFIGS["ppo-v12"], name="ppo-v14", families=fam.MIXTURE_V9)
    assert fam.MIXTURE_V9[:-1] == fam.MIXTURE_V7  # the earlier families keep their indices and so their seeds
    assert fam.MIXTURE_V9[-1].scenario == "static-legs-weather-v1" and fam.MIXTURE_V9[-1] in fam.EVALUATED
    assert PPOConfig.from_dict(CONFIGS["ppo-v14"].to_dict()) == CONFIGS["ppo-v14"]
