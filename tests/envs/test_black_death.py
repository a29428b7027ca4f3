"""Black death (issue 14): finished agents stay until the episode ends, with zero observations, zero reward and
ignored actions, so that SuperSuit's vector envs (one slot per agent) run this env; live agents see exactly what
they see without the wrapper; PettingZoo's parallel API and seed tests pass on the wrapped env."""

from __future__ import annotations

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

import marinetraffic
from marinetraffic.envs.black_death import INFO_KEY, BlackDeath

SCENARIO = "multi-crossing-v1"  # four agent ships that finish at different steps


def _actions(env, rng):
    return {a: int(rng.integers(env.action_space(a).n)) for a in env.possible_agents}


def test_finished_agents_stay_with_zeros_and_live_agents_see_the_plain_env():
    plain = marinetraffic.parallel_env(SCENARIO)
    wrapped = marinetraffic.black_death(marinetraffic.parallel_env(SCENARIO))
    obs_p, _ = plain.reset(seed=3)
    obs_w, _ = wrapped.reset(seed=3)
    assert wrapped.agents == plain.agents == list(plain.possible_agents)
    rng = np.random.default_rng(0)
    ended: dict[str, tuple[bool, bool]] = {}
    steps = 0
    while wrapped.agents:
        actions = _actions(wrapped, rng)  # actions for every agent, the finished ones too: ignored
        live = list(plain.agents)
        obs_p, rew_p, term_p, trunc_p, info_p = plain.step({a: actions[a] for a in live})
        obs_w, rew_w, term_w, trunc_w, info_w = wrapped.step(actions)
        steps += 1
        assert sorted(obs_w) == sorted(rew_w) == sorted(term_w) == sorted(info_w) == sorted(plain.possible_agents)
        for a in live:
            np.testing.assert_array_equal(obs_w[a], obs_p[a])
            assert rew_w[a] == rew_p[a] and info_w[a] == info_p[a]
            if term_p[a] or trunc_p[a]:
                ended[a] = (term_p[a], trunc_p[a])
        for a in set(plain.possible_agents) - set(live):
            assert not obs_w[a].any() and rew_w[a] == 0.0 and info_w[a] == {INFO_KEY: True}
            assert wrapped.observation_space(a).contains(obs_w[a])
        if plain.agents:
            assert not any(term_w.values()) and not any(trunc_w.values())
            assert wrapped.agents == list(plain.possible_agents)
        else:  # the last live agent ended: everyone reports how it really ended, and the episode is over
            assert {a: (term_w[a], trunc_w[a]) for a in ended} == ended and len(ended) == 4
    assert len(ended) == 4 and steps > 1 and wrapped.agents == []
    with pytest.raises(RuntimeError, match="call reset"):
        wrapped.step(_actions(wrapped, rng))


def test_some_agent_finishes_before_the_others_on_this_seed():
    # the test above would not test black death if all four ships finished on the same step
    env = marinetraffic.parallel_env(SCENARIO)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    counts = []
    while env.agents:
        env.step({a: int(rng.integers(5)) for a in env.agents})
        counts.append(len(env.agents))
    assert any(0 < c < 4 for c in counts), counts


def test_pettingzoo_parallel_api_and_seed_tests_pass_on_the_wrapped_env():
    parallel_api_test(marinetraffic.black_death(marinetraffic.parallel_env(SCENARIO)), num_cycles=400)
    parallel_seed_test(lambda: marinetraffic.black_death(marinetraffic.parallel_env("head-on-v1")), num_cycles=50)


def test_supersuit_vector_env_runs_across_episodes():
    ss = pytest.importorskip("supersuit")
    base = marinetraffic.black_death(marinetraffic.parallel_env(SCENARIO))
    vec = ss.pettingzoo_env_to_vec_env_v1(base)
    assert vec.num_envs == 4
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, 9)
    rng = np.random.default_rng(1)
    episodes, finished_slots = 0, 0
    for _ in range(1500):
        obs, rewards, terms, truncs, infos = vec.step(rng.integers(5, size=4))
        assert obs.shape == (4, 9) and rewards.shape == (4,)
        finished_slots += sum(1 for info in infos if info.get(INFO_KEY))
        if (terms | truncs).all():
            episodes += 1  # the vector env reset itself: the next step is a new episode
            if episodes == 2:
                break
    assert episodes == 2 and finished_slots > 0
    # and stacked: several copies in one vector env, as shared-parameter PPO recipes do
    stacked = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(
        marinetraffic.black_death(marinetraffic.parallel_env(SCENARIO))), 2, num_cpus=1, base_class="gymnasium")
    obs, _ = stacked.reset(seed=0)
    assert obs.shape == (8, 9)
    obs, *_ = stacked.step(rng.integers(5, size=8))
    assert obs.shape == (8, 9)


def test_observations_must_be_boxes():
    import gymnasium

    class Fake:
        possible_agents = ["a"]

        def observation_space(self, agent):
            return gymnasium.spaces.Discrete(3)

    with pytest.raises(TypeError, match="black death needs Box observations; agent 'a' has Discrete"):
        BlackDeath(Fake())
