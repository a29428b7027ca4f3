"""The course-keeping prior of the PPO baseline (``--steering-prior``,
:mod:`marinetraffic.baselines.ppo.steering_prior`): its law, the trainer's env actions (the sampled action plus the
law), the checkpoint that stores it and the policy that adds it, and the refusals of bad priors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.checkpoint import CheckpointError, load_checkpoint, save_checkpoint  # noqa: E402
from marinetraffic.baselines.ppo.policy import PPOPolicy  # noqa: E402
from marinetraffic.baselines.ppo.steering_prior import FULL_RUDDER_RAD, SteeringPrior  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, POLICY_CHECKPOINT, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import OWN_NAMES  # noqa: E402

CHI_E, R = OWN_NAMES.index("chi_e"), OWN_NAMES.index("r")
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


@pytest.fixture(scope="module")
def prior_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo-prior")
    trainer = Trainer(TINY_PRIOR, seed=3, out=out)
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


def test_networks_without_the_prior_keep_their_checkpoints_and_versions():
    shipped = load_checkpoint("ppo")
    assert "steering_prior" not in shipped.data and shipped.steering_prior is None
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
    (None, 0.5, r"steering_prior \(limit 0.0\) is not the one its config trained with"),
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
