"""Weather drawn per seed for training distributions: the waves' ``steepness`` and crossing-random-weather-v1."""

import math

import pytest

from marinetraffic import scenario, units
from marinetraffic.scenario import ScenarioError, loads

TEXT = """format_version: 1
id: weather-training-v1
description: training weather test
vessels:
  - {{name: own, type: kcs-mmg-standard, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U,
     route: [[40 L, 0 L]]}}
environment:
{environment}
"""
G = 9.81


def _load(environment: str):
    return loads(TEXT.format(environment=environment), "weather-training-v1.yaml")


def _steepness(waves) -> float:
    return 2.0 * math.pi * waves.hs_m / (G * waves.tp_s ** 2)


def test_a_steepness_sets_the_peak_period():
    waves = _load("  waves: {significant_height: 3 m, steepness: 0.04, from: 0 deg}").sample(0).waves
    # by hand: Tp = sqrt(2 pi 3 / (9.81 x 0.04)) = sqrt(48.04) = 6.93 s
    assert waves.tp_s == pytest.approx(6.931, abs=1e-3)
    assert _steepness(waves) == pytest.approx(0.04, rel=1e-12)


def test_the_steepest_sea_allowed_is_accepted_and_a_steeper_one_is_not():
    waves = _load("  waves: {significant_height: 6 m, steepness: 0.0666666666666666667, from: 0 deg}").sample(0).waves
    assert _steepness(waves) == pytest.approx(1.0 / 15.0, rel=1e-12)
    with pytest.raises(ScenarioError) as info:
        _load("  waves: {significant_height: 3 m, steepness: 0.08, from: 0 deg}")
    text = str(info.value)
    assert "weather-training-v1.yaml:8:" in text and "environment.waves.steepness" in text and "1/15" in text


def test_a_low_sea_keeps_the_shortest_period():
    # Hs 0.1 m at 1/20 would need Tp 1.13 s: the period is raised to the 2 s floor (a gentler sea, never steeper).
    waves = _load("  waves: {significant_height: 0.1 m, steepness: 0.05, from: 0 deg}").sample(0).waves
    assert waves.tp_s == 2.0
    assert _steepness(waves) < 0.05


@pytest.mark.parametrize("body", ["{significant_height: 3 m, from: 0 deg}",
                                  "{significant_height: 3 m, peak_period: 9 s, steepness: 0.04, from: 0 deg}"])
def test_waves_need_exactly_one_of_period_and_steepness(body):
    with pytest.raises(ScenarioError) as info:
        _load(f"  waves: {body}")
    text = str(info.value)
    assert "weather-training-v1.yaml:8:" in text and "environment.waves" in text
    assert "exactly one of 'peak_period'" in text


def test_a_drawn_height_with_a_drawn_steepness_is_always_a_valid_sea():
    # A uniform Hs with a uniform Tp can draw a breaking sea (the loader refuses the file at its first such seed);
    # with a steepness every draw is valid.
    with pytest.raises(ScenarioError, match="too steep"):
        _load("  waves: {significant_height: {uniform: [0.5 m, 8 m]}, peak_period: {uniform: [4 s, 11 s]}, "
              "from: 0 deg}").sample(1)
    s = _load("  waves: {significant_height: {uniform: [0.5 m, 8 m]}, steepness: {uniform: [0.02, 0.066]}, "
              "from: {uniform: [0 deg, 360 deg]}}")
    assert s.is_random
    for seed in range(200):
        waves = s.sample(seed).waves
        assert 0.5 <= waves.hs_m <= 8.0 and 2.0 <= waves.tp_s <= 30.0
        assert _steepness(waves) <= 0.066 * (1 + 1e-12)


def test_the_library_training_family_draws_weather_per_seed():
    s = scenario.load("crossing-random-weather-v1")
    assert s.family == "training" and s.is_random
    draws = []
    for seed in list(s.eval_seeds) + list(range(40)):
        inst = s.sample(seed)
        wind, waves = inst.wind, inst.waves
        assert 0.0 <= wind.speed_mps <= units.kn_to_mps(30.0) and wind.gusts
        assert 0.5 <= waves.hs_m <= 4.0
        assert 0.02 * (1 - 1e-12) <= _steepness(waves) <= 0.05 * (1 + 1e-12)
        assert [v.type for v in inst.vessels] == ["kcs-mmg-standard", "kcs-mmg-standard"]
        draws.append((wind.speed_mps, wind.from_rad, waves.hs_m, waves.tp_s, waves.from_rad))
    assert len(set(draws)) == len(draws)  # a new sea and wind every seed
    again = s.sample(s.eval_seeds[0])
    assert (again.wind.speed_mps, again.waves.hs_m, again.waves.tp_s) == draws[0][0:1] + draws[0][2:4]
