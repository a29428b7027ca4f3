"""The batched env (marinetraffic.envs.vector): Gymnasium's vector API, equivalence with the standard env on the seeds
it reports, auto-reset seeds, the SB3 adapter, make_vec for every registered id."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

import marinetraffic  # noqa: F401  (registers the Gymnasium ids)
from marinetraffic.envs import rewards as rw
from marinetraffic.envs import vector, vector_layout
from marinetraffic.envs.single import SingleShipEnv
from marinetraffic.envs.vector import MarineTrafficVectorEnv, SteppedVectorEnv, make_vector_env
from marinetraffic.envs.parallel import ACTION_MODES
from marinetraffic.gnc import route
from marinetraffic.gym_ids import NAMESPACE, register_all
from marinetraffic.sim import telegraph, vessels
from marinetraffic.sim.dynamics import C_N

# One agent with land on both sides, a static polygon and a static circle, a boundary, a 1 kn current, a circular
# constant-velocity obstacle, a hull on constant course and an LOS-PID autopilot ship: every kind of body the kernel
# moves or meets, in one scenario.
CHANNEL = """\
format_version: 1
id: channel-test-v1
description: "test: channel with land, polygon, circle, boundary, current and traffic"
units: {length: L, speed: U, angle: deg}
environment:
  current: {speed: 1 kn, towards: 30 deg}
  boundary: [[-8, -7], [40, -7], [40, 7], [-8, 7]]
  land:
    - {name: west, polygon: [[-8, -7], [40, -7], [40, -3], [-8, -3]]}
    - {name: east, polygon: [[-8, 3], [40, 3], [40, 7], [-8, 7]]}
obstacles:
  - polygon: [[12, -1.5], [13, -1.5], [13, -0.5]]
  - circle: {centre: [20, 1.2], radius: 0.4}
vessels:
  - {name: own, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 1, route: [[18, 0], [34, 0.5]]}
  - {name: buoy, type: kcs, control: constant, position: [30, -1.0], heading: 180, speed: 0.4, radius: 0.3}
  - {name: coaster, type: kcs, control: constant, position: [36, 1.6], heading: 180, speed: 0.5}
  - {name: ferry, type: kcs, control: autopilot, position: [34, -1.5], heading: 180, speed: 0.8,
     route: [[10, -1.5], [0, -2.0]]}
termination:
  max_steps: 120
"""


@pytest.fixture(scope="module")
def channel(tmp_path_factory):
    path = tmp_path_factory.mktemp("vector") / "channel-test-v1.yaml"
    path.write_text(CHANNEL, encoding="utf-8")
    return str(path)


def _actions(space_kind: str, steps: int, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if space_kind == "paper":
        # Mostly straight with random turns, so that goals, collisions and time limits all occur.
        return rng.choice(5, size=(steps, n), p=[0.1, 0.15, 0.5, 0.15, 0.1])
    if space_kind == "rudder+speed-discrete":
        # The same rudders, each with design speed, slow and stop (index 3 * rudder + speed).
        rudder = rng.choice(5, size=(steps, n), p=[0.1, 0.15, 0.5, 0.15, 0.1])
        return 3 * rudder + rng.choice(3, size=(steps, n), p=[0.5, 0.25, 0.25])
    if space_kind == "continuous-normalised":
        return rng.uniform(-1.2, 1.2, size=(steps, n, 1)).astype(np.float32)  # past the bounds too (clipped)
    if space_kind == "rudder+speed":
        return rng.uniform(-1.2, 1.2, size=(steps, n, 2)).astype(np.float32)
    return rng.uniform(-40.0, 40.0, size=(steps, n, 1)).astype(np.float32)


def _steer(obs, rng):
    """A paper-action policy on the paper-static observation that sails a route past obstacles on it (turn away from
    an obstacle ahead, else steer the course error chi_e to zero), with one random action in five."""
    d_obs, psi_obs, s_obs, chi_e = obs[:, 4], obs[:, 5], obs[:, 6], obs[:, 1]
    a = np.where(chi_e > 0.05, 1, np.where(chi_e < -0.05, 3, 2))
    ahead = (d_obs - s_obs < 4.0) & (np.abs(psi_obs) < 0.6)
    a = np.where(ahead, np.where(psi_obs > 0, 0, 4), a)
    return np.where(rng.random(a.shape) < 0.2, rng.integers(0, 5, a.shape), a).astype(np.int64)


def _run(venv, actions, seed, steps=None):
    """Step ``venv`` through ``actions`` (an array, or a policy ``(obs, rng) -> actions`` run ``steps`` times, its
    actions kept in the log); every transition per copy: (obs after reset or step, reward, terminated, truncated,
    seed of the next episode or None)."""
    first, info = venv.reset(seed=seed)
    log = {"first": first.copy(), "reset_seeds": info["episode_seed"].copy(), "steps": [], "actions": []}
    obs, rng = first, np.random.default_rng(seed)
    for k in range(steps if callable(actions) else len(actions)):
        a = actions(obs, rng) if callable(actions) else actions[k]
        obs, reward, term, trunc, info = venv.step(a)
        log["steps"].append((obs.copy(), reward.copy(), term.copy(), trunc.copy(), info))
        log["actions"].append(a)
    return log


def _replay(scenario, log, actions, copy: int, env_kwargs: dict) -> dict:
    """Replay copy ``copy`` of a logged run with the standard env on the seeds the batched env reported; counts of
    steps and endings checked."""
    env = SingleShipEnv(scenario, **env_kwargs)
    seed = int(log["reset_seeds"][copy])
    obs, _ = env.reset(seed=seed)
    np.testing.assert_array_max_ulp(obs, log["first"][copy], maxulp=1)
    endings = []
    legs = 0  # the most waypoints passed in an episode
    rpm = set()  # the agent's propeller commands seen (rev/s)
    for k, (vobs, vrew, vterm, vtrunc, info) in enumerate(log["steps"]):
        a = actions[k][copy]
        obs, reward, term, trunc, sinfo = env.step(a if np.ndim(a) else int(a))
        done = term or trunc
        w = env.parallel.world
        legs = max(legs, int(w.route_leg[0]))
        rpm.add(float(w.command[w.mmg_index(int(w.agent_ids[0])), C_N]))
        seen = info["final_obs"][copy] if done else vobs[copy]
        np.testing.assert_array_max_ulp(obs, seen, maxulp=1)
        assert reward == vrew[copy], (copy, k, reward, vrew[copy])
        assert (term, trunc) == (bool(vterm[copy]), bool(vtrunc[copy])), (copy, k)
        if done:
            final = info["final_info"]
            assert rw.ENDINGS[int(final["end"][copy])] == sinfo["end"]
            assert int(final["episode_seed"][copy]) == seed
            assert int(final["length"][copy]) == env.parallel.world.step_count
            assert final["return"][copy] == pytest.approx(sinfo["return"], rel=0, abs=1e-9)
            endings.append(sinfo["end"])
            assert info["_episode_seed"][copy]
            seed = int(info["episode_seed"][copy])
            obs, _ = env.reset(seed=seed)
            np.testing.assert_array_max_ulp(obs, vobs[copy], maxulp=1)
    return {"endings": endings, "legs": legs, "rpm": rpm}


CASES = [
    # (scenario, kwargs of both envs, batched-env kwargs, steps)
    ("paper-static-v1", {}, {"pool_size": 3}, 260),
    ("paper-dynamic-v1", {}, {}, 260),
    ("paper-dynamic-v1", {"observation": "neighbours", "neighbours": 3}, {}, 170),
    ("crossing-random-v1", {"action": "continuous"}, {}, 180),
    ("square-wind-current-v1", {}, {}, 200),
    ("crossing-random-weather-v1", {}, {}, 180),
    # Format 2: along-track waypoint acceptance on a four-leg route, in gusting wind and a current (steered: every
    # waypoint is passed).
    ("square-wind-current-v2", {}, {"policy": _steer}, 400),
    # The action modes with a speed command (the rpm path) and the normalised rudder.
    ("crossing-random-v2", {"action": "rudder+speed"}, {}, 180),
    ("paper-dynamic-v1", {"action": "rudder+speed-discrete"}, {"pool_size": 4}, 200),
    ("paper-static-v1", {"action": "continuous-normalised"}, {}, 200),
    # The range rays (issue 13) against land, on both observation layouts.
    ("island-crossing-v1", {"observation": "neighbours", "neighbours": 3, "rays": 12}, {}, 200),
    ("paper-static-v1", {"rays": 8, "ray_range_L": 6.0}, {}, 200),
]


@pytest.mark.parametrize("scenario, env_kwargs, vec_kwargs, steps", CASES,
                         ids=[f"{c[0]}-{'-'.join(map(str, c[1].values())) or 'default'}" for c in CASES])
def test_same_episodes_as_the_standard_env(scenario, env_kwargs, vec_kwargs, steps):
    n = 3
    vec_kwargs = dict(vec_kwargs)
    policy = vec_kwargs.pop("policy", None)
    venv = MarineTrafficVectorEnv(scenario, n, **env_kwargs, **vec_kwargs)
    if policy is None:
        actions = _actions(env_kwargs.get("action", "paper"), steps, n, seed=7)
        log = _run(venv, actions, seed=40)
    else:
        log = _run(venv, policy, seed=40, steps=steps)
        actions = log["actions"]
    assert list(log["reset_seeds"]) == [40, 41, 42]
    endings, legs, rpm = [], 0, set()
    for c in range(n):
        replayed = _replay(scenario, log, actions, c, env_kwargs)
        endings += replayed["endings"]
        legs = max(legs, replayed["legs"])
        rpm |= replayed["rpm"]
    assert endings, "no episode ended: the test would not see an auto-reset"
    if policy is not None:
        assert venv._sampler.world.waypoint_rule == route.RULE_PERPENDICULAR  # format 2's along-track default
        assert legs >= 2, "no copy passed two waypoints: the test would not see the waypoint rule"
    if env_kwargs.get("action", "").startswith("rudder+speed"):
        assert len(rpm) >= 3, "the propeller commands never changed: the test would not see the rpm path"


def test_every_action_mode_has_a_decoder_and_the_telegraph_arrays_match_the_scalar_mapping():
    from marinetraffic.envs.vector import ACTION_DECODERS

    assert set(ACTION_DECODERS) == set(ACTION_MODES)
    fractions = np.concatenate([[-1.0, -0.5, -0.0, 0.0, 0.5, 1.0], np.random.default_rng(0).uniform(-1, 1, 200)])
    for name in ("kcs", "kcs-mmg-standard", "kvlcc2"):
        tel = telegraph.for_vessel(vessels.get_vessel(name))
        n = len(fractions)
        arrays = telegraph.rps_of_fractions(fractions, np.full(n, tel.rps_low), np.full(n, tel.rps_design),
                                            np.full(n, tel.rps_high))
        assert arrays.tolist() == [tel.rps(f) for f in fractions.tolist()], name


@pytest.mark.parametrize("env_kwargs", [{}, {"rays": 16, "ray_range_L": 8.0}], ids=["plain", "rays"])
def test_channel_with_land_polygon_current_and_traffic(channel, env_kwargs):
    n = 4
    venv = MarineTrafficVectorEnv(channel, n, **env_kwargs)
    actions = _actions("paper", 200, n, seed=3)
    log = _run(venv, actions, seed=0)
    endings = []
    for c in range(n):
        endings += _replay(channel, log, actions, c, env_kwargs)["endings"]
    assert "collision" in endings  # land, the polygon or traffic: the kernel's contacts were exercised


def test_two_hulls_share_the_parameter_table_and_sail_as_in_the_standard_env(channel, tmp_path):
    # The channel with a KVLCC2 ferry: two distinct hulls, so an index that picked the wrong row would move a ship
    # with the other hull's parameters.
    path = tmp_path / "channel-kvlcc2-test-v1.yaml"
    text = CHANNEL.replace("id: channel-test-v1", "id: channel-kvlcc2-test-v1")
    text = text.replace("{name: ferry, type: kcs,", "{name: ferry, type: kvlcc2,")
    path.write_text(text, encoding="utf-8")
    n = 3
    venv = MarineTrafficVectorEnv(str(path), n, pool_size=2)
    actions = _actions("paper", 150, n, seed=4)
    log = _run(venv, actions, seed=0)
    endings = []
    for c in range(n):
        endings += _replay(str(path), log, actions, c, {})["endings"]
    assert endings, "no episode ended: the test would not see the index copied by an auto-reset"
    # One row per distinct hull for all copies and queued episodes (not one per ship and copy), and each copy's
    # index picks, for every MMG ship, the row its standard env's world sails with.
    table = venv._param_array
    assert table.shape[0] == 2
    index = venv._slots[vector_layout.F["param_index"]]  # after auto-resets: copied from the queue
    for c, seed in enumerate(venv.episode_seeds):
        ref = SingleShipEnv(str(path))
        ref.reset(seed=int(seed))
        w = ref.parallel.world
        assert len(w.mmg_ids) == 2
        np.testing.assert_array_equal(table[index[c, :len(w.mmg_ids)]], w.params)


def test_the_parameter_table_keeps_distinct_rows_and_maps_each_worlds_index():
    table = vector_layout.ParamTable()
    a = np.arange(6.0).reshape(2, 3)
    b = np.array([[9.0, 9.0, 9.0], [3.0, 4.0, 5.0]])  # its second row is a's second
    first = table.index(a, np.array([1, 0, 1, 1]))
    second = table.index(b, np.array([0, 1, 1]))
    rows = table.array()
    assert rows.shape == (3, 3)  # a's two rows and b's new one
    np.testing.assert_array_equal(rows[first], a[[1, 0, 1, 1]])
    np.testing.assert_array_equal(rows[second], b[[0, 1, 1]])
    assert list(first) == [1, 0, 1, 1]  # appending b's row left a's indices as they were


def test_auto_reset_seeds_follow_the_documented_rule():
    n = 4
    venv = MarineTrafficVectorEnv("paper-static-v1", n)
    actions = _actions("paper", 200, n, seed=1)
    log = _run(venv, actions, seed=100)
    started = []
    for *_, info in log["steps"]:
        if "_episode_seed" in info:
            started += [int(s) for s in info["episode_seed"][info["_episode_seed"]]]
    assert started == list(range(100 + n, 100 + n + len(started)))
    assert len(started) >= 3
    # Without a seed: a drawn base, then reset() carries on after the last seed used.
    first = venv.reset()[1]["episode_seed"]
    again = venv.reset()[1]["episode_seed"]
    assert list(np.diff(first)) == [1] * (n - 1) and again[0] >= first[-1] + 1


def test_pool_replays_its_episodes_in_turn():
    venv = MarineTrafficVectorEnv("paper-static-v1", 2, pool_size=2)
    log = _run(venv, _actions("paper", 300, 2, seed=2), seed=10)
    started = []
    for *_, info in log["steps"]:
        if "_episode_seed" in info:
            started += [int(s) for s in info["episode_seed"][info["_episode_seed"]]]
    assert len(started) >= 4
    assert started == [12 + (k % 2) for k in range(len(started))]


def test_two_threads_give_the_same_results():
    actions = _actions("paper", 150, 6, seed=5)
    one = _run(MarineTrafficVectorEnv("paper-dynamic-v1", 6), actions, seed=3)
    two = _run(MarineTrafficVectorEnv("paper-dynamic-v1", 6, threads=2), actions, seed=3)
    for a, b in zip(one["steps"], two["steps"]):
        for x, y in zip(a[:4], b[:4]):
            np.testing.assert_array_equal(x, y)


def test_gymnasium_vector_api():
    venv = gymnasium.make_vec(f"{NAMESPACE}/PaperStatic-v0", num_envs=5)
    assert isinstance(venv, MarineTrafficVectorEnv)
    assert venv.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    assert venv.num_envs == 5 and venv.action_space.shape == (5,)
    assert venv.observation_space.shape == (5, 7) and venv.single_observation_space.shape == (7,)
    obs, info = venv.reset(seed=1)
    assert obs in venv.observation_space and obs.dtype == np.float32
    for _ in range(20):
        obs, reward, term, trunc, info = venv.step(venv.action_space.sample())
        assert obs.shape == (5, 7) and reward.shape == (5,) and reward.dtype == np.float64
        assert term.dtype == np.bool_ and trunc.dtype == np.bool_
    with pytest.raises(ValueError, match="Discrete"):
        venv.step(np.array([0, 1, 2, 3, 5]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros(4, dtype=np.int64))
    with pytest.raises(ValueError, match="integers"):
        venv.step(np.zeros(5))
    cont = MarineTrafficVectorEnv("paper-static-v1", 2, action="continuous")
    cont.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        cont.step(np.array([[0.0], [np.nan]], dtype=np.float32))
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=-1)
    venv.close()


def test_terms_infos_are_built_only_when_asked():
    quiet = MarineTrafficVectorEnv("paper-static-v1", 2)
    quiet.reset(seed=0)
    assert quiet.step(np.array([2, 2]))[4] == {}
    loud = MarineTrafficVectorEnv("paper-static-v1", 2, infos="terms")
    loud.reset(seed=0)
    terms = loud.step(np.array([2, 2]))[4]["reward_terms"]
    ref = SingleShipEnv("paper-static-v1")
    ref.reset(seed=0)
    info = ref.step(2)[4]["reward_terms"]
    assert list(terms[0]) == [info["r1"], info["r2"], info["r3"]]


def test_make_vec_builds_and_steps_every_registered_id():
    ids = register_all()
    batched, stepped = [], []
    for env_id in ids:
        kwargs = {"scenario": "head-on-v1"} if env_id.endswith("/Scenario-v0") else {}
        venv = gymnasium.make_vec(env_id, num_envs=2, **kwargs)
        obs, _ = venv.reset(seed=0)
        obs, reward, *_ = venv.step(np.array([2, 2]))
        assert obs.shape == (2, venv.single_observation_space.shape[0]) and np.isfinite(reward).all()
        (batched if isinstance(venv, MarineTrafficVectorEnv) else stepped).append(env_id)
        assert isinstance(venv, (MarineTrafficVectorEnv, SteppedVectorEnv))
    # What falls back to per-copy stepping: avoiding (SB-MPC v1 or v2, port-turn) and replayed traffic only; where
    # the behaviour is drawn per episode (colregs-encounter), any episode that can hold an avoiding ship counts.
    assert f"{NAMESPACE}/PaperStatic-v0" in batched and f"{NAMESPACE}/imazu-01-v1" in batched
    for env_id in stepped:
        venv = gymnasium.make_vec(env_id, num_envs=1, **({"scenario": "head-on-v1"} if "Scenario" in env_id else {}))
        env = venv.unwrapped._sampler
        env.reset(seed=0)
        w = env.world
        assert w._steers or len(w._replay_ids) or vector._traffic_may_avoid(env.scenario), env_id
    assert f"{NAMESPACE}/being-overtaken-random-v1" in stepped  # seed 0 holds course; other seeds avoid


def test_stepped_fallback_matches_the_standard_env():
    venv = make_vector_env(2, "head-on-v1")  # SB-MPC traffic: stepped per copy
    assert isinstance(venv, SteppedVectorEnv)
    actions = _actions("paper", 40, 2, seed=0)
    log = _run(venv, actions, seed=5)
    for c in range(2):
        _replay("head-on-v1", log, actions, c, {})


def test_sb3_adapter_passes_sb3_checks_and_learns():
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torch")
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.vec_env import VecEnv

    from marinetraffic.envs.sb3 import sb3_vec_env

    venv = sb3_vec_env("paper-static-v1", num_envs=4, pool_size=8)
    assert isinstance(venv, VecEnv)
    venv.seed(20)
    obs = venv.reset()
    assert obs.shape == (4, 7) and [i["episode_seed"] for i in venv.reset_infos] == [20, 21, 22, 23]
    ended = 0
    for _ in range(200):
        obs, rewards, dones, infos = venv.step(np.full(4, 2))
        for i in np.flatnonzero(dones):
            ended += 1
            assert infos[i]["terminal_observation"].shape == (7,)
            assert infos[i]["end"] in rw.ENDINGS and "episode" in infos[i]
            assert infos[i]["TimeLimit.truncated"] == (infos[i]["end"] == "time_limit")
    assert ended >= 4
    PPO("MlpPolicy", venv, n_steps=50, batch_size=50, n_epochs=1, seed=0, device="cpu").learn(200)
    DQN("MlpPolicy", sb3_vec_env("paper-static-v1", num_envs=2, pool_size=4), learning_starts=50, seed=0,
        device="cpu").learn(200)


def test_a_refused_action_steps_no_copy_and_returned_arrays_stay_as_returned():
    # The kernel checks every copy's action before any copy moves: a refused step changes nothing.
    venv = MarineTrafficVectorEnv("paper-static-v1", 3)
    ref = MarineTrafficVectorEnv("paper-static-v1", 3)
    venv.reset(seed=7)
    ref.reset(seed=7)
    with pytest.raises(ValueError, match="copy 2"):
        venv.step(np.array([1, 3, 9]))
    first = venv.step(np.array([1, 3, 4]))
    expected = ref.step(np.array([1, 3, 4]))
    for x, y in zip(first[:4], expected[:4]):
        np.testing.assert_array_equal(x, y)
    # step returns copies of its buffers: a later step does not overwrite what an earlier one returned.
    kept = [a.copy() for a in first[:4]]
    for _ in range(5):
        venv.step(np.array([0, 4, 2]))
    for x, y in zip(first[:4], kept):
        np.testing.assert_array_equal(x, y)
