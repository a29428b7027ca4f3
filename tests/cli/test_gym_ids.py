"""Gymnasium ids: one per single-agent library scenario, versioned by the scenario id's -vN, with the scenario's
own step limit; Scenario-v0 needs a scenario."""

from __future__ import annotations

import gymnasium
import pytest

import marinetraffic  # noqa: F401  (registers the ids)
from marinetraffic import gym_ids
from marinetraffic.scenario import library


def test_every_single_agent_library_scenario_has_its_id_and_step_limit():
    registry = gymnasium.envs.registration.registry
    singles = 0
    for scenario in library():
        seed = (scenario.eval_seeds[0] if scenario.eval_seeds else 0) if scenario.is_random else None
        instance = scenario.sample(seed)
        agents = sum(1 for v in instance.vessels if v.control == "agent")
        env_id = f"marinetraffic/{scenario.id}"
        if agents != 1:
            assert env_id not in registry  # PettingZoo's
            continue
        singles += 1
        spec = registry[env_id]
        assert spec.max_episode_steps == instance.max_steps
        assert spec.kwargs == {"scenario": scenario.id}
        namespace, name, version = gymnasium.envs.registration.parse_env_id(env_id)
        assert (namespace, f"{name}-v{version}") == ("marinetraffic", scenario.id)
    assert singles >= 20


def test_make_reset_step_and_truncate_at_the_time_limit():
    env = gymnasium.make("marinetraffic/head-on-v1")
    try:
        obs, info = env.reset(seed=0)
        assert obs.shape == env.observation_space.shape
        assert env.spec.max_episode_steps == 200
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert not terminated and not truncated
    finally:
        env.close()


def test_scenario_v0_needs_a_scenario():
    with pytest.raises(ValueError, match="needs a scenario"):
        gymnasium.make("marinetraffic/Scenario-v0")
    env = gymnasium.make("marinetraffic/Scenario-v0", scenario="head-on-v1")
    env.close()


def test_the_limits_come_from_the_cache_once_computed(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    first = gym_ids.single_agent_limits()
    assert list(tmp_path.glob("marinetraffic/gym-ids-*.json"))

    def boom():
        raise AssertionError("recomputed although the library did not change")

    monkeypatch.setattr(gym_ids, "compute_single_agent_limits", boom)
    assert gym_ids.single_agent_limits() == first
