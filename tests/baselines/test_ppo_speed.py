"""The PPO trainer's ``rudder+speed`` action: a two-column Gaussian whose second column commands the propeller, the
prior on the rudder alone, the checkpoint's action checked against its size, and the policy's episodes replayable."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.checkpoint import CheckpointError, load_checkpoint, save_checkpoint  # noqa: E402
from marinetraffic.baselines.ppo.policy import PPOPolicy  # noqa: E402
from marinetraffic.baselines.ppo.train import (ACTIONS, CONFIGS, POLICY_CHECKPOINT, PPOConfig, Trainer,  # noqa: E402
                                               cli_main)
from marinetraffic import scenario  # noqa: E402
from marinetraffic.evaluation import compact  # noqa: E402
from marinetraffic.evaluation.record import run_episode  # noqa: E402
from marinetraffic.evaluation.replay import replay  # noqa: E402

SPEED = PPOConfig(name="ppo-speed-test", families=(fam.Family("head-on", "head-on-random-v1", 2),),
                  hidden=(8,), num_steps=16, total_steps=64, num_minibatches=2, update_epochs=1, checkpoint_every=2,
                  mean_bound_coef=0.5, prior_limit=0.5, prior_gate_near=1.0, prior_gate_far=4.0,
                  action="rudder+speed")


@pytest.fixture(scope="module")
def speed_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo-speed")
    trainer = Trainer(SPEED, seed=2, out=out)
    sent = []
    step_envs = trainer._step_envs

    def recording_step(actions):
        sent.append((np.array(actions), trainer._obs.copy()))
        return step_envs(actions)

    trainer._step_envs = recording_step
    trainer.run()
    return trainer, out, sent


def test_the_trainer_samples_two_columns_and_the_prior_steers_the_rudder_alone(speed_run):
    trainer, _, sent = speed_run
    assert trainer.action_size == 2 and trainer.envs[0].single_action_space.shape == (2,)
    assert trainer.net.log_std.shape == (2,)
    assert len(sent) == 32  # two iterations of 16 steps
    for actions, _ in sent:
        assert actions.shape == (2, 2) and np.all(np.abs(actions) <= 1.0)
    # the speed column reaches the env as sampled (only clipped): not every command the design speed
    assert np.std(np.concatenate([a[:, 1] for a, _ in sent])) > 0.05


def test_the_checkpoint_and_policy_command_rudder_and_speed(speed_run):
    _, out, _ = speed_run
    ckpt = load_checkpoint(out / POLICY_CHECKPOINT)
    assert (ckpt.data["action"], ckpt.action_size) == ("rudder+speed", 2)
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    assert policy.action == "rudder+speed"
    obs = np.zeros((3, ckpt.observation_size), dtype=np.float32)
    assert policy.actions(obs).shape == (3, 2)


def test_an_episode_of_the_policy_replays_from_its_rudder_and_rpm_commands(speed_run):
    _, out, _ = speed_run
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    record = run_episode("head-on-v1", policy, 0)
    episode = compact.episode_of(record)
    assert episode.rpm_command is not None  # the speed mode's propeller commands are recorded
    assert len(np.unique(episode.rpm_command[~np.isnan(episode.rpm_command)])) > 1  # and they vary
    played = replay(scenario.load("head-on-v1"), episode, record.meta["policy"])  # the board's audit
    assert compact.trajectory_digest(played) == episode.trajectory_sha256


def test_a_checkpoint_whose_action_does_not_fit_is_refused(speed_run, tmp_path):
    _, out, _ = speed_run
    for change, reason in ((lambda d: d.update(action="paper"), "action must be one of"),
                           (lambda d: d.update(action="continuous-normalised"), "does not fit the action")):
        broken = torch.load(out / POLICY_CHECKPOINT, weights_only=True)
        change(broken)
        save_checkpoint(broken, tmp_path / "broken.pt")
        with pytest.raises(CheckpointError, match=reason):
            load_checkpoint(tmp_path / "broken.pt")


def test_the_configs_before_ppo_v12_keep_the_rudder_alone_and_old_configs_read_as_the_rudder():
    assert ACTIONS == ("continuous-normalised", "rudder+speed")
    assert [k for k, c in CONFIGS.items() if c.action != "continuous-normalised"] == ["ppo-v12", "ppo-v13",
                                                                                         "ppo-v14"]
    old = SPEED.to_dict()
    del old["action"]  # a checkpoint written before the option
    assert PPOConfig.from_dict(old) == dataclasses.replace(SPEED, action="continuous-normalised")


def test_the_cli_refuses_an_unknown_action(capsys):
    with pytest.raises(SystemExit) as info:
        cli_main(["--action", "paper", "--total-steps", "1"])
    assert info.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_the_trainer_refuses_an_action_it_does_not_serve():
    with pytest.raises(ValueError, match="serves the action modes"):
        Trainer(dataclasses.replace(SPEED, action="paper"))
