"""The array paths of the act, end, reward and observe phases (fleets of at least ``_MANY_AGENTS`` live agents,
paper actions, light infos) give exactly what the per-agent path gives: observations, rewards, endings, returns."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.envs import parallel
from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.scenario.compiled import ScenarioInstance, Termination, VesselSpec
from marinetraffic.sim.vessels import KCS


class _Fixed:
    def __init__(self, instance):
        self.instance, self.id, self.eval_seeds = instance, instance.id, (0,)

    def sample(self, seed=None):
        return self.instance


def _crowd(n_agents: int, n_autopilot: int, max_steps: int) -> _Fixed:
    """Agents and autopilot ships in head-on pairs on lanes 3 L apart, starting staggered, so that random
    rudders bring collisions, goals (short routes) and time limits within one episode."""
    L, U = KCS.length_m, KCS.design_speed_mps
    vessels = []
    for i in range(n_agents + n_autopilot):
        north = i % 2 == 0
        y = (i // 2) * 3.0 * L  # a north- and a southbound ship on each lane, head-on
        x0 = (i % 3) * 4.0 * L + (0.0 if north else 30.0 * L)
        x1 = x0 + (8.0 + 6.0 * (i % 4) if north else -(8.0 + 6.0 * (i % 4))) * L
        control = "agent" if i < n_agents else "autopilot"
        vessels.append(VesselSpec(f"{control}{i}", "kcs", control, x0, y, 0.0 if north else math.pi, U,
                                  np.array([[x1, y]])))
    instance = ScenarioInstance(
        id="test-crowd-v1", family="test", description="", content_hash="0" * 64, seed=None, dt_s=0.3 * L / U,
        max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U, current_mps=(0.0, 0.0),
        vessels=tuple(vessels), termination=Termination(0.5 * L, 0.5 * L, max_steps=max_steps))
    return _Fixed(instance)


def _play(scenario, many: int, seed: int, monkeypatch, action_type=int):
    monkeypatch.setattr(parallel, "_MANY_AGENTS", many)
    env = MarineTrafficEnv(scenario, infos="light")
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=0)
    trace = [(obs,)]
    while env.agents:
        trace.append(env.step({a: action_type(rng.integers(0, 5)) for a in env.agents}))
    return env, trace


@pytest.mark.parametrize("action_type", [int, np.int64])
def test_fleet_array_phases_equal_the_per_agent_path(monkeypatch, action_type):
    scenario = _crowd(14, 4, max_steps=90)
    fast_env, fast = _play(scenario, 8, 5, monkeypatch, action_type)
    slow_env, slow = _play(scenario, 10**9, 5, monkeypatch, action_type)
    assert len(fast) == len(slow) > 10
    for f, s in zip(fast, slow):
        for part_f, part_s in zip(f, s):
            assert list(part_f) == list(part_s)  # the same agents, in the same order
            for a in part_f:
                x, y = part_f[a], part_s[a]
                if isinstance(x, np.ndarray):
                    assert x.dtype == y.dtype and np.array_equal(x, y)
                else:
                    assert type(x) is type(y) and x == y
    # The episode mixed endings, so both paths were taken in it (the array one while nobody ended).
    assert set(fast_env._ended.values()) >= {"collision", "goal"}
    assert fast_env._ended == slow_env._ended
    assert fast_env._returns == slow_env._returns and fast_env._terminals == slow_env._terminals
    np.testing.assert_array_equal(fast_env.info_arrays()["return"], slow_env.info_arrays()["return"])


def test_fleet_array_act_path_refuses_what_the_per_agent_path_refuses(monkeypatch):
    monkeypatch.setattr(parallel, "_MANY_AGENTS", 8)
    env = MarineTrafficEnv(_crowd(10, 0, max_steps=20), infos="light")
    env.reset(seed=0)
    actions = {a: 2 for a in env.agents}
    for bad, message in ((5, "not in the action space"), (-1, "not in the action space"),
                         (True, "not in the action space"), (2.0, "not in the action space")):
        with pytest.raises(ValueError, match=message):
            env.step({**actions, env.agents[3]: bad})
    missing = dict(actions)
    del missing[env.agents[4]]
    with pytest.raises(KeyError, match="no action for live agent"):
        env.step(missing)
    env.step(actions)  # and a good step still works
    assert env.world.step_count == 1
