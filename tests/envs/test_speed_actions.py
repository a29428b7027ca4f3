"""Speed as a control (issue 11): the action modes ``continuous-normalised``, ``rudder+speed`` and
``rudder+speed-discrete``, the telegraph that turns a speed fraction into an rpm, and ``World.step``'s rpm."""

import math

import gymnasium
import numpy as np
import pytest

import marinetraffic
from marinetraffic.envs.parallel import (ACTION_MODES, DISCRETE_SPEEDS, PAPER_RUDDER_DEG, MarineTrafficEnv)
from marinetraffic.scenario import loads
from marinetraffic.sim import dynamics, telegraph, vessels
from marinetraffic.sim.world import World

STRAIGHT = """format_version: 2
id: speed-test-v1
description: one ship on a long straight route
vessels:
  - {{name: own, type: {hull}, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U,
     route: [[400 L, 0 L]]}}
termination:
  time_limit: 500 L/U
"""


def _straight(hull="kcs-mmg-standard", action="rudder+speed"):
    return MarineTrafficEnv(loads(STRAIGHT.format(hull=hull), "speed-test-v1.yaml"), action=action)


def _run(env, action, steps):
    env.reset(seed=0)
    w = env.world
    row = w.mmg_index(int(w.agent_ids[0]))
    u = []
    for _ in range(steps):
        env.step({"own": action})
        u.append(w.state[row, dynamics.S_U] / w.design_speed_mps[0])
    return np.array(u), w, row


@pytest.mark.parametrize("mode, space", [
    ("paper", gymnasium.spaces.Discrete(5)),
    ("continuous", gymnasium.spaces.Box(-35.0, 35.0, (1,), np.float32)),
    ("continuous-normalised", gymnasium.spaces.Box(-1.0, 1.0, (1,), np.float32)),
    ("rudder+speed", gymnasium.spaces.Box(-1.0, 1.0, (2,), np.float32)),
    ("rudder+speed-discrete", gymnasium.spaces.Discrete(15)),
])
def test_action_spaces(mode, space):
    env = marinetraffic.parallel_env("head-on-v1", action=mode)
    assert env.action_space("own") == space
    assert mode in ACTION_MODES


def test_mapping_of_every_mode():
    norm = marinetraffic.parallel_env("head-on-v1", action="continuous-normalised")
    assert norm.rudder_command_rad(np.array([0.5], dtype=np.float32)) == pytest.approx(math.radians(17.5))
    assert norm.rudder_command_rad(-1.0) == pytest.approx(math.radians(-35.0))
    assert norm.speed_fraction(0.3) is None
    both = marinetraffic.parallel_env("head-on-v1", action="rudder+speed")
    assert both.rudder_command_rad([0.2, -0.7]) == pytest.approx(math.radians(7.0))
    assert both.speed_fraction(np.array([0.2, -0.7])) == pytest.approx(-0.7)
    discrete = marinetraffic.parallel_env("head-on-v1", action="rudder+speed-discrete")
    for index in range(15):
        assert discrete.rudder_command_rad(index) == pytest.approx(math.radians(PAPER_RUDDER_DEG[index // 3]))
        assert discrete.speed_fraction(np.int64(index)) == DISCRETE_SPEEDS[index % 3]
    assert DISCRETE_SPEEDS == (0.0, -0.5, -1.0)  # design, slow, stop


def test_box_values_are_clipped_to_their_bounds():
    both = marinetraffic.parallel_env("head-on-v1", action="rudder+speed")
    assert both.rudder_command_rad([3.0, 0.0]) == pytest.approx(math.radians(35.0))
    assert both.speed_fraction([0.0, -7.0]) == -1.0
    assert both.speed_fraction([0.0, 2.5]) == 1.0
    norm = marinetraffic.parallel_env("head-on-v1", action="continuous-normalised")
    assert norm.rudder_command_rad([-4]) == pytest.approx(math.radians(-35.0))


@pytest.mark.parametrize("mode, bad", [
    ("continuous-normalised", float("nan")), ("continuous-normalised", [0.1, 0.2]), ("continuous-normalised", True),
    ("continuous-normalised", "0.5"), ("rudder+speed", 0.5), ("rudder+speed", [0.1]),
    ("rudder+speed", np.array([0.1, np.inf])), ("rudder+speed", [0.1, 0.2, 0.3]), ("rudder+speed", [True, 0.0]),
    ("rudder+speed", np.zeros((2, 1))), ("rudder+speed-discrete", 15), ("rudder+speed-discrete", -1),
    ("rudder+speed-discrete", 2.0), ("rudder+speed-discrete", True), ("rudder+speed-discrete", "3"),
])
def test_actions_outside_the_space_are_refused_and_nothing_moves(mode, bad):
    env = _straight(action=mode)
    env.reset(seed=0)
    before = env.world.state.copy()
    command = env.world.command.copy()
    with pytest.raises(ValueError, match="own"):
        env.step({"own": bad})
    assert np.array_equal(env.world.state, before)
    assert np.array_equal(env.world.command, command)


def test_telegraph_anchors_stay_inside_each_hulls_validated_speeds_and_engine_range():
    for vessel in vessels.CATALOGUE.values():
        t = telegraph.for_vessel(vessel)
        low, high = vessel.envelope.service_speed_nd
        u0 = vessel.design_speed_mps
        assert t.speed_mps(-1.0) == pytest.approx(low * u0)
        assert t.speed_mps(0.0) == u0 and t.rps(0.0) == vessel.design_rps
        assert t.speed_mps(1.0) <= high * u0 + 1e-9
        rps = [t.rps(f) for f in np.linspace(-1.0, 1.0, 41)]
        assert all(b > a for a, b in zip(rps, rps[1:]))
        assert rps[0] >= 0.0 and rps[-1] <= vessel.rps_ahead_max + 1e-12
    assert telegraph.for_vessel(vessels.KCS).speed_mps(-1.0) == pytest.approx(0.9 * vessels.KCS.design_speed_mps)
    assert telegraph.for_vessel(vessels.KCS_MMG_STANDARD).rps(-1.0) == 0.0
    # The engine limit (110 % of the design rpm), not the 1.3 U0 of the envelope, bounds the top speed.
    assert telegraph.for_vessel(vessels.KVLCC2).rps(1.0) == pytest.approx(vessels.KVLCC2.rps_ahead_max)


@pytest.mark.parametrize("hull, fraction", [("kcs", -1.0), ("kcs", 1.0), ("kcs-mmg-standard", -0.5),
                                            ("kvlcc2", -0.5), ("kvlcc2", 0.5)])
def test_a_straight_run_settles_at_the_commanded_speed(hull, fraction):
    env = _straight(hull, "rudder+speed")
    u, w, _ = _run(env, np.array([0.0, fraction]), 800)  # 240 L/U
    target = telegraph.for_vessel(vessels.get_vessel(hull)).speed_mps(fraction) / vessels.get_vessel(hull).design_speed_mps
    assert abs(u[-1] - target) < 2e-3
    assert not w.envelope_events


def test_stop_decelerates_kcs_mmg_standard_inside_its_envelope_and_holds_it():
    env = _straight("kcs-mmg-standard", "rudder+speed")
    u, w, row = _run(env, np.array([0.0, -1.0]), 1600)  # 480 L/U
    assert abs(w.state[row, dynamics.S_N]) < 1e-9  # the engine stopped (its lag takes it there exponentially)
    assert np.all(np.diff(u) <= 1e-12)  # slows down all the way, never picks up speed again
    assert u.min() >= 0.0  # never astern
    assert u[-1] < 0.02 and np.all(u[-300:] < 0.03)  # reached and holds (nearly) rest, its lowest validated speed
    assert not w.envelope_events


def test_stop_holds_kcs_at_its_lowest_validated_speed_not_below():
    env = _straight("kcs", "rudder+speed-discrete")
    u, w, _ = _run(env, 3 * 2 + 2, 800)  # rudder amidships, stop
    assert u.min() >= 0.9 - 1e-3 and abs(u[-1] - 0.9) < 1e-3
    assert not w.envelope_events


def test_speed_zero_is_the_rudder_only_mode_and_normalised_is_continuous_scaled():
    def track(mode, action):
        env = marinetraffic.parallel_env("four-way-crossing-v1", action=mode)
        env.reset(seed=0)
        out = []
        for k in range(60):
            if not env.agents:
                break
            env.step({a: action(k) for a in env.agents})
            out.append(env.world.state.copy())
        return np.array(out)

    reference = track("continuous", lambda k: np.array([35.0 * math.sin(0.1 * k)]))
    normalised = track("continuous-normalised", lambda k: np.array([math.sin(0.1 * k)]))
    speed = track("rudder+speed", lambda k: np.array([math.sin(0.1 * k), 0.0]))
    assert np.array_equal(reference, normalised)
    assert np.array_equal(reference, speed)


def test_world_step_rpm_none_keeps_the_command_and_a_value_sets_it():
    instance = loads(STRAIGHT.format(hull="kvlcc2"), "speed-test-v1.yaml").sample(0)
    w = World(instance)
    start = w.command.copy()
    w.step(np.zeros(1))
    assert np.array_equal(w.command, start)
    w.step(np.zeros(1), agent_rpm=np.array([60.0]))
    assert w.command[0, dynamics.C_N] == 1.0
    assert w.state[0, dynamics.S_N] < start[0, dynamics.C_N]  # the engine follows, at its rate limit
    with pytest.raises(ValueError, match="rpm"):
        w.step(np.zeros(1), agent_rpm=[np.nan])
    with pytest.raises(ValueError, match="rpm"):
        w.step(np.zeros(1), agent_rpm=[10.0, 20.0])
    with pytest.raises(ValueError, match="rudder"):
        w.step(np.array([np.nan]), agent_rpm=[10.0])
    assert w.command[0, dynamics.C_N] == 1.0  # refused commands changed nothing


@pytest.mark.parametrize("mode, shape", [("rudder+speed", (2,)), ("continuous-normalised", (1,)),
                                         ("rudder+speed-discrete", ())])
def test_gymnasium_ids_take_the_action_modes(mode, shape):
    env = gymnasium.make("marinetraffic/head-on-v1", action=mode)
    assert env.action_space.shape == shape
    env.reset(seed=0)
    env.step(env.action_space.sample())
    env.close()


@pytest.mark.parametrize("mode", ["continuous-normalised", "rudder+speed", "rudder+speed-discrete"])
def test_the_random_policy_acts_in_every_mode(mode):
    from marinetraffic.policies import random_policy

    env = marinetraffic.parallel_env("head-on-v1", action=mode)
    policy = random_policy(action=mode)
    policy.reset(seed=1)
    observations, infos = env.reset(seed=0)
    for _ in range(3):
        actions = policy.act(observations, infos)
        assert env.action_space("own").contains(np.asarray(actions["own"]).astype(
            env.action_space("own").dtype) if mode != "rudder+speed-discrete" else actions["own"])
        observations, _, _, _, infos = env.step(actions)


@pytest.mark.parametrize("mode", ["rudder+speed", "rudder+speed-discrete"])
def test_marinetraffic_run_takes_the_speed_modes(mode, tmp_path, capsys):
    from marinetraffic.cli import main

    out = tmp_path / "run.csv"
    assert main(["run", "head-on-v1", "--policy", "random", "--action", mode, "--max-steps", "3", "--out", str(out),
                 "--no-progress"]) == 0
    assert f"action {mode}" in capsys.readouterr().out
    assert out.stat().st_size > 0
