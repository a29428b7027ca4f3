"""The course-keeping prior of the PPO baseline (``--steering-prior``,
:mod:`marinetraffic.baselines.ppo.steering_prior`): its law, the trainer's env actions (the sampled action plus the
law), the checkpoint that stores it and the policy that adds it, and the refusals of bad priors."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.checkpoint import CheckpointError, load_checkpoint, save_checkpoint  # noqa: E402
from marinetraffic.baselines.ppo.policy import PPOPolicy  # noqa: E402
from marinetraffic.baselines.ppo.steering_prior import FULL_RUDDER_RAD, SteeringPrior  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, POLICY_CHECKPOINT, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402
from marinetraffic.envs.vector import MarineTrafficVectorEnv, make_vector_env  # noqa: E402

CHI_E, R = OWN_NAMES.index("chi_e"), OWN_NAMES.index("r")
GATE = {"gate_near": 1.0, "gate_far": 4.0}
TINY_PRIOR = PPOConfig(name="ppo-prior-test", families=(fam.Family("paper-static", "paper-static-v1", 3),),
                       hidden=(8,), num_steps=16, total_steps=96, num_minibatches=2, update_epochs=1,
                       checkpoint_every=2, mean_bound_coef=0.5, prior_limit=0.5)


def _obs(chi_e: float, r: float, width: int = 63) -> np.ndarray:
    row = np.zeros(width, dtype=np.float32)
    row[CHI_E], row[R] = chi_e, r
    return row


def test_the_law_turns_towards_the_waypoint_damps_the_yaw_and_stops_at_its_limit():
    prior = SteeringPrior(0.5)
    obs = np.stack([_obs(-0.1, 0.0), _obs(0.1, 0.0), _obs(-0.1, 0.05), _obs(-1.0, 0.0), _obs(0.0, 0.0)])
    rudder = prior.rudder(obs)
    # the waypoint to starboard of the course (chi_e < 0): starboard rudder (+), 2 x 0.1 rad in units of 35 deg
    assert rudder[0] == pytest.approx(0.2 / FULL_RUDDER_RAD) and rudder[1] == pytest.approx(-rudder[0])
    assert rudder[2] == pytest.approx((0.2 - 0.1) / FULL_RUDDER_RAD)  # already turning that way: less rudder
    assert rudder[3] == 0.5 and rudder[4] == 0.0
    both = prior.apply(np.array([[0.9, 0.3], [-0.2, -0.3], [0.0, 0.0], [-1.5, 0.7], [0.4, -0.1]]), obs)
    assert both[:, 1].tolist() == [0.3, -0.3, 0.0, 0.7, -0.1]  # a speed column is left alone
    assert both[0, 0] == 1.0 and both[3, 0] == -1.0  # the sum is clipped to the action range
    assert both[1, 0] == pytest.approx(-0.2 + rudder[1]) and prior.mean_bound == 1.5


@pytest.mark.parametrize("kwargs", [{"limit": 0.0}, {"limit": 1.5}, {"limit": math.nan}, {"limit": True},
                                    {"limit": 0.5, "kp": -1.0}, {"limit": 0.5, "kd_nd": math.inf}])
def test_a_prior_outside_its_ranges_is_refused(kwargs):
    with pytest.raises(ValueError, match="steering prior"):
        SteeringPrior(**kwargs)


def _recorded_run(config: PPOConfig, seed: int, out):
    """Train ``config`` into ``out``, recording each sampled action with its raw observation and each env action."""
    trainer = Trainer(config, seed=seed, out=out)
    sampled, sent = [], []
    distribution, step_envs = trainer.net.distribution, trainer._step_envs

    def recording_distribution(x):
        dist = distribution(x)
        sample = dist.sample

        def recorded_sample():
            action = sample()
            sampled.append((action.numpy().copy(), trainer._obs.copy()))
            return action
        dist.sample = recorded_sample
        return dist

    def recording_step(actions):
        sent.append(np.array(actions))
        return step_envs(actions)

    trainer.net.distribution, trainer._step_envs = recording_distribution, recording_step
    trainer.run()
    return trainer, out, sampled, sent


@pytest.fixture(scope="module")
def prior_run(tmp_path_factory):
    return _recorded_run(TINY_PRIOR, 3, tmp_path_factory.mktemp("ppo-prior"))


def test_the_env_steers_by_the_sampled_action_plus_the_law(prior_run):
    trainer, _, sampled, sent = prior_run
    assert len(sent) == len(sampled) == TINY_PRIOR.total_steps // 3
    prior = SteeringPrior(0.5)
    for (action, obs), env_action in zip(sampled, sent):
        np.testing.assert_array_equal(env_action, prior.apply(action.astype(np.float64), obs))
    assert any(np.abs(prior.rudder(obs)).max() > 0.01 for _, obs in sampled)  # the law did act
    assert trainer._mean_bound == 1.5


def test_the_checkpoint_stores_the_prior_and_the_policy_adds_it(prior_run, tmp_path):
    _, out, _, _ = prior_run
    ckpt = load_checkpoint(out / POLICY_CHECKPOINT)
    assert ckpt.data["steering_prior"] == {"limit": 0.5, "kp": 2.0, "kd_nd": 2.0}
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(6, ckpt.observation_size)).astype(np.float32)
    mean = policy._actor.mean(policy._rms.normalise(obs))
    np.testing.assert_array_equal(policy.actions(obs), np.clip(mean[:, 0] + SteeringPrior(0.5).rudder(obs), -1, 1)
                                  .astype(np.float32)[:, None])
    # the same weights without the prior: another version, and actions without the law
    data = dict(ckpt.data)
    del data["steering_prior"]
    data["config"] = dict(data["config"], prior_limit=0.0)
    save_checkpoint(data, tmp_path / "bare.pt")
    bare = PPOPolicy(tmp_path / "bare.pt")
    assert bare.version != policy.version
    np.testing.assert_array_equal(bare.actions(obs), np.clip(mean, -1, 1).astype(np.float32))


OLD_NETWORK = Path(__file__).parent / "data" / "ppo-v4-fd52b25d50.pt"
"""The ``ppo`` shipped until session 14 (``ppo-v4``, no prior, no rays), kept so that old checkpoints stay tested."""


def test_networks_without_the_prior_keep_their_checkpoints_and_versions():
    old = load_checkpoint(OLD_NETWORK)
    assert "steering_prior" not in old.data and old.steering_prior is None
    assert PPOPolicy(OLD_NETWORK).version == "1+fd52b25d50"  # its version on the board since session 10
    assert PPOConfig().steering_prior is None and CONFIGS["ppo-v4"].steering_prior is None
    assert CONFIGS["ppo-v7"].steering_prior == SteeringPrior(0.5)
    # ppo-v7 is ppo-v4 with the port-alteration term and the prior, nothing else
    assert CONFIGS["ppo-v7"] == dataclasses.replace(CONFIGS["ppo-v4"], name="ppo-v7", port_alteration_weight=20.0,
                                                    prior_limit=0.5)


@pytest.mark.parametrize("prior, config_limit, reason", [
    ({"limit": 0.5, "kp": 2.0}, 0.5, "steering_prior is not one: steering_prior must be a dict of limit, kp"),
    ({"limit": 2.0, "kp": 2.0, "kd_nd": 2.0}, 2.0, "steering_prior is not one: the steering prior needs"),
    ("half rudder", 0.5, "steering_prior is not one"),
    ({"limit": 0.25, "kp": 2.0, "kd_nd": 2.0}, 0.5, r"not the one its config trained with \(prior_limit 0.5\)"),
    (None, 0.5, r"stores no steering_prior, but its config trained with one \(prior_limit 0.5\)"),
    ({"limit": 0.5, "kp": 2.0, "kd_nd": 2.0, "gate_near": 1.0, "gate_far": 4.0}, 0.5,
     r"\(gate_near 1.0\) is not the one its config trained with \(prior_gate_near 0.0\)"),
    ({"limit": 0.5, "kp": 2.0, "kd_nd": 2.0, "gate_near": 0.0, "gate_far": 0.0}, 0.5,
     "an ungated prior stores no gate"),
    ({"limit": 0.5, "kp": 2.0, "kd_nd": 2.0, "gate_near": 3.0, "gate_far": 1.0}, 0.5, "gate needs 0 <= gate_near"),
])
def test_a_checkpoint_with_a_bad_prior_is_refused_with_the_reason(prior_run, tmp_path, prior, config_limit, reason):
    _, out, _, _ = prior_run
    data = dict(load_checkpoint(out / POLICY_CHECKPOINT).data)
    data["config"] = dict(data["config"], prior_limit=config_limit)
    if prior is None:
        del data["steering_prior"]
    else:
        data["steering_prior"] = prior
    save_checkpoint(data, tmp_path / "bad.pt")
    with pytest.raises(CheckpointError, match=reason):
        load_checkpoint(tmp_path / "bad.pt")


@pytest.mark.parametrize("value", ["1.5", "-0.1", "nan"])
def test_the_cli_refuses_a_prior_limit_outside_0_to_1(value, tmp_path, capsys):
    assert cli_main(["--steering-prior", value, "--pilot", "--total-steps", "64", "--out", str(tmp_path)]) == 2
    assert "--steering-prior must be 0 to 1" in capsys.readouterr().err


def _with_rows(obs: np.ndarray, rows: list[dict]) -> np.ndarray:
    """``obs`` (one own row, 7 neighbour rows) with neighbour rows set from dicts of NEIGHBOUR_NAMES values."""
    out = obs.copy()
    for i, values in enumerate(rows):
        for name, value in values.items():
            out[len(OWN_NAMES) + i * len(NEIGHBOUR_NAMES) + NEIGHBOUR_NAMES.index(name)] = value
    return out


def test_the_gate_turns_the_prior_off_while_a_body_would_pass_close_and_on_once_it_is_clear():
    prior, ungated = SteeringPrior(0.5, **GATE), SteeringPrior(0.5)
    base = _obs(-0.3, 0.0, width=56)  # the waypoint to starboard: the law asks for +0.5 (its limit)
    ship = {"size": 0.5, "present": 1.0}
    head_on = _with_rows(base, [dict(ship, x_rel=40.0, y_rel=0.0, vx_rel=-2.0)])            # CPA 0 L, far ahead
    wide = _with_rows(base, [dict(ship, x_rel=40.0, y_rel=3.5, vx_rel=-2.0)])              # passes 2.5 L clear
    passed = _with_rows(base, [dict(ship, x_rel=-1.5, y_rel=2.0, vx_rel=-2.0)])            # astern, 1.5 L clear
    clear = _with_rows(base, [dict(ship, x_rel=40.0, y_rel=6.0, vx_rel=-2.0)])             # 5 L clear
    absent = _with_rows(base, [dict(x_rel=1.0, y_rel=0.0, size=5.0, present=0.0)])          # padding, not a body
    circle = _with_rows(base, [dict(x_rel=20.0, y_rel=0.5, vx_rel=-1.0, size=2.0, present=1.0)])  # a circle ahead
    obs = np.stack([base, head_on, wide, passed, clear, absent, circle])
    gate = prior.gate(obs)
    np.testing.assert_allclose(gate, [1.0, 0.0, 0.5, (2.5 - 0.5 - 0.5 - 1.0) / 3.0, 1.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(prior.rudder(obs), ungated.rudder(obs) * gate)
    assert ungated.gate(obs).tolist() == [1.0] * 7
    # the nearest row decides only if it is the worst: the gate is the minimum over the rows
    both = _with_rows(base, [dict(ship, x_rel=40.0, y_rel=6.0, vx_rel=-2.0), dict(ship, x_rel=40.0, y_rel=3.5,
                                                                                  vx_rel=-2.0)])
    assert prior.gate(both[None]) == pytest.approx([0.5])
    # columns after the rows (the rays) are not rows: the gate reads only the first ``columns``
    with_rays = np.concatenate([obs, np.full((7, 4), 0.1)], axis=1)
    np.testing.assert_array_equal(prior.gate(with_rays, columns=56), gate)
    with pytest.raises(ValueError, match="not a neighbours observation"):
        prior.gate(with_rays)


@pytest.mark.parametrize("kwargs", [{"gate_near": 4.0, "gate_far": 1.0}, {"gate_near": -1.0, "gate_far": 1.0},
                                    {"gate_near": 1.0, "gate_far": 1.0}, {"gate_near": 0.0, "gate_far": math.nan}])
def test_a_gate_outside_its_ranges_is_refused(kwargs):
    with pytest.raises(ValueError, match="steering prior"):
        SteeringPrior(0.5, **kwargs)


def test_ppo_v8_is_ppo_v7_with_the_gate_v9_adds_rays_v10_the_legs_and_the_entry_round_trips():
    assert CONFIGS["ppo-v8"] == dataclasses.replace(CONFIGS["ppo-v7"], name="ppo-v8", prior_gate_near=1.0,
                                                    prior_gate_far=4.0)
    # ppo-v9: the shipped configuration (ppo-v8 without the port-alteration term) with ppo-v6's rays and channels
    assert CONFIGS["ppo-v9"] == dataclasses.replace(CONFIGS["ppo-v8"], name="ppo-v9", port_alteration_weight=0.0,
                                                    rays=16, families=fam.MIXTURE_V6)
    # ppo-v10: the shipped configuration with the multi-leg family, served by the compiled kernel
    assert CONFIGS["ppo-v10"] == dataclasses.replace(CONFIGS["ppo-v8"], name="ppo-v10", port_alteration_weight=0.0,
                                                     families=fam.MIXTURE_V7)
    assert fam.MIXTURE_V7[:-1] == fam.MIXTURE_V4 and fam.MIXTURE_V7[-1].scenario == "static-legs-v1"
    legs = make_vector_env(2, fam.MIXTURE_V7[-1].resolved(), observation="neighbours", action="continuous-normalised")
    assert isinstance(legs, MarineTrafficVectorEnv)
    prior = CONFIGS["ppo-v8"].steering_prior
    assert prior == SteeringPrior(0.5, **GATE) and prior.gated
    assert prior.to_dict() == {"limit": 0.5, "kp": 2.0, "kd_nd": 2.0, **GATE}
    assert SteeringPrior.from_dict(prior.to_dict()) == prior
    assert SteeringPrior(0.5).to_dict() == {"limit": 0.5, "kp": 2.0, "kd_nd": 2.0}  # ungated: the v7 entry


GATED_PRIOR = dataclasses.replace(TINY_PRIOR, name="ppo-gate-test", rays=4, prior_gate_near=1.0, prior_gate_far=4.0,
                                  families=(fam.Family("encounter-dynamic", "encounter-dynamic-v1", 3),))


@pytest.fixture(scope="module")
def gated_run(tmp_path_factory):
    return _recorded_run(GATED_PRIOR, 5, tmp_path_factory.mktemp("ppo-gate"))


def test_the_trainer_gates_the_prior_on_the_neighbour_columns_before_the_rays(gated_run):
    trainer, out, sampled, sent = gated_run
    prior = SteeringPrior(0.5, **GATE)
    columns = trainer.obs_size - 4
    gates = []
    for (action, obs), env_action in zip(sampled, sent):
        np.testing.assert_array_equal(env_action, prior.apply(action.astype(np.float64), obs, columns))
        gates.append(prior.gate(obs, columns))
    gates = np.concatenate(gates)
    assert gates.min() == 0.0 and gates.max() > 0.5  # the encounters' targets closed the gate, and it opened again
    ckpt = load_checkpoint(out / POLICY_CHECKPOINT)
    assert ckpt.data["steering_prior"] == {"limit": 0.5, "kp": 2.0, "kd_nd": 2.0, **GATE}
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    obs = np.stack([o for _, o in sampled])[:, 0].astype(np.float32)
    mean = policy._actor.mean(policy._rms.normalise(obs))
    np.testing.assert_array_equal(policy.actions(obs), np.clip(mean[:, 0] + prior.rudder(obs, columns), -1, 1)
                                  .astype(np.float32)[:, None])


@pytest.mark.parametrize("gate, message", [(["4", "1"], "--steering-prior-gate needs 0 <= NEAR < FAR"),
                                           (["1", "nan"], "--steering-prior-gate needs 0 <= NEAR < FAR")])
def test_the_cli_refuses_a_bad_gate(gate, message, tmp_path, capsys):
    argv = ["--config", "ppo-v7", "--steering-prior-gate", *gate, "--pilot", "--total-steps", "64", "--out",
            str(tmp_path)]
    assert cli_main(argv) == 2
    assert message in capsys.readouterr().err


def test_the_cli_refuses_a_gate_without_the_prior(tmp_path, capsys):
    assert cli_main(["--steering-prior-gate", "1", "4", "--pilot", "--total-steps", "64", "--out",
                     str(tmp_path)]) == 2
    assert "a gate on the steering prior needs the prior" in capsys.readouterr().err


def test_the_shipped_network_is_a_ppo_v14_run_with_its_gated_prior_the_speed_action_and_the_weather_legs():
    shipped = load_checkpoint("ppo")
    config = PPOConfig.from_dict(shipped.data["config"])
    # ppo-v12 (ppo-v11 with the clearance charge doubled and the speed action) with the weather legs (the card's
    # command line)
    assert config == dataclasses.replace(CONFIGS["ppo-v14"], total_steps=12_000_000)
    assert config == dataclasses.replace(CONFIGS["ppo-v12"], name="ppo-v14", families=fam.MIXTURE_V9,
                                         total_steps=12_000_000)
    assert shipped.steering_prior == CONFIGS["ppo-v12"].steering_prior and shipped.observation_options == {}
    assert shipped.data["action"] == "rudder+speed" and shipped.data["env_steps"] >= 12_000_000
