"""Item 14 of issue 15: env actions and seeds are validated, never coerced; a finished episode does not move."""

from __future__ import annotations

import numpy as np
import pytest

import marinetraffic
from marinetraffic.envs.single import SingleShipEnv

SCENARIO = "head-on-v1"

BAD_DISCRETE = [2.7, -0.5, 0.0, "3", b"3", True, False, np.bool_(True), -1, 5, 10**30, np.float64(2.0),
                np.array([2]), np.array(2.5), None, [1], (1,), {"a": 1}, float("nan"), 1 + 0j]
BAD_BOX = [np.array([1.0, 2.0, 3.0], dtype=np.float32), [1.0, 2.0], np.zeros((1, 1, 2)), "10", True,
           float("nan"), float("inf"), np.array([np.nan]), [True], [], None, np.array(["1"]), 1 + 2j]
BAD_SEEDS = [1.5, -1, True, False, "3", 2.0, np.float64(3.0), [1], -(2**70)]


@pytest.fixture(scope="module")
def discrete():
    return marinetraffic.parallel_env(SCENARIO)


@pytest.fixture(scope="module")
def box():
    return marinetraffic.parallel_env(SCENARIO, action="continuous")


@pytest.mark.parametrize("action", BAD_DISCRETE, ids=repr)
def test_bad_discrete_actions_are_refused_and_the_world_does_not_move(discrete, action):
    discrete.reset(seed=0)
    t0 = discrete.world.t_s if hasattr(discrete.world, "t_s") else None
    before = discrete.state().copy()
    with pytest.raises((ValueError, TypeError)) as info:
        discrete.step({"own": action} if "own" in discrete.agents else {discrete.agents[0]: action})
    assert "action space Discrete(5)" in str(info.value) and "agent" in str(info.value)
    assert np.array_equal(discrete.state(), before)
    if t0 is not None:
        assert discrete.world.t_s == t0


@pytest.mark.parametrize("action", [0, 4, np.int64(3), np.int32(1), np.array(2), np.uint8(4)], ids=repr)
def test_good_discrete_actions_still_step(discrete, action):
    discrete.reset(seed=0)
    a = discrete.agents[0]
    discrete.step({a: action})


@pytest.mark.parametrize("action", BAD_BOX, ids=repr)
def test_bad_box_actions_are_refused(box, action):
    box.reset(seed=0)
    before = box.state().copy()
    with pytest.raises((ValueError, TypeError)) as info:
        box.step({box.agents[0]: action})
    assert "agent" in str(info.value)
    assert np.array_equal(box.state(), before)


@pytest.mark.parametrize("action", [np.array([10.0], dtype=np.float32), [5.0], 3.0, 7, np.float32(-20.0),
                                    np.array(4.0)], ids=repr)
def test_good_box_actions_still_step(box, action):
    box.reset(seed=0)
    box.step({box.agents[0]: action})


def test_a_box_action_is_one_value_not_its_first(box):
    box.reset(seed=0)
    assert box.rudder_command_rad(np.array([10.0])) == pytest.approx(np.radians(10.0))
    with pytest.raises(ValueError, match="Box"):
        box.rudder_command_rad(np.array([10.0, -30.0, 0.0]))


@pytest.mark.parametrize("seed", BAD_SEEDS, ids=repr)
def test_bad_seeds_are_refused(discrete, seed):
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        discrete.reset(seed=seed)


@pytest.mark.parametrize("seed", BAD_SEEDS, ids=repr)
def test_bad_seeds_are_refused_by_the_gymnasium_wrapper(seed):
    env = SingleShipEnv(SCENARIO)
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        env.reset(seed=seed)


def test_good_seeds_are_kept(discrete):
    for seed in (0, 7, np.int64(11), 2**63 - 1):
        discrete.reset(seed=seed)
        assert discrete.episode_seed == int(seed)


def test_actions_must_be_a_mapping_of_known_agents(discrete):
    discrete.reset(seed=0)
    a = discrete.agents[0]
    with pytest.raises(TypeError, match="dict of actions"):
        discrete.step([0])
    with pytest.raises(ValueError, match="unknown agents"):
        discrete.step({a: 0, "ghost": 1})
    with pytest.raises(KeyError, match="no action for live agent"):
        discrete.step({})


def test_stepping_a_finished_episode_raises_and_does_not_advance(discrete):
    discrete.reset(seed=0)
    while discrete.agents:
        discrete.step({a: 2 for a in discrete.agents})
    before = discrete.state().copy()
    with pytest.raises(RuntimeError, match="episode is over"):
        discrete.step({})
    with pytest.raises(RuntimeError, match="episode is over"):
        discrete.step({"own": 2})
    assert np.array_equal(discrete.state(), before)
    discrete.reset(seed=0)  # and reset starts a new one
    assert discrete.agents


def test_the_gymnasium_wrapper_refuses_to_step_after_the_end():
    env = SingleShipEnv(SCENARIO)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(2)
        done = terminated or truncated
    with pytest.raises(RuntimeError, match="episode is over"):
        env.step(2)


def test_the_api_checkers_still_pass():
    from gymnasium.utils.env_checker import check_env
    from pettingzoo.test import parallel_api_test

    parallel_api_test(marinetraffic.parallel_env(SCENARIO), num_cycles=50)
    check_env(SingleShipEnv(SCENARIO), skip_render_check=True)
