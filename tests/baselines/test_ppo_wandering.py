"""The PPO trainer's charge on a wandering ending (``PPOConfig.wandering_penalty``, ``--wandering-penalty``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.train import PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import OWN_NAMES  # noqa: E402

CHI_E = OWN_NAMES.index("chi_e")
CONFIG = PPOConfig(name="ppo-wandering-test", families=(fam.Family("paper-static", "paper-static-v1", 4),),
                   hidden=(8,), num_steps=8, total_steps=64, num_minibatches=2, update_epochs=1,
                   checkpoint_every=100, clearance_weight=0.0, wandering_penalty=0.0)


def _steer_beside_the_waypoint(obs):
    """A course 0.2 rad to starboard of the waypoint's bearing: the ship passes it outside its circle."""
    return np.clip(-2.0 * (obs[:, CHI_E] - 0.2), -1.0, 1.0)[:, None]


def test_the_charge_lands_on_the_wandering_step_and_nowhere_else():
    free = Trainer(CONFIG, seed=5)
    charged = Trainer(dataclasses.replace(CONFIG, wandering_penalty=300.0), seed=5)
    endings = []
    for _ in range(400):
        action = _steer_beside_the_waypoint(free._obs)
        obs_a, rew_a, *_, ended_a = free._step_envs(action)
        obs_b, rew_b, *_, ended_b = charged._step_envs(action)
        np.testing.assert_array_equal(obs_a, obs_b)  # the charge changes the reward, not the episodes
        assert [e[:2] for e in ended_a] == [e[:2] for e in ended_b]
        endings += [e[1] for e in ended_a]
        free._obs, charged._obs = obs_a, obs_b
        diff = rew_a - rew_b  # 300 on each copy whose episode wandered on this step, else 0
        assert np.all((diff == 0.0) | (diff == 300.0))
        assert np.count_nonzero(diff) == sum(e[1] == "wandering" for e in ended_a)
        if "wandering" in endings:
            break
    assert "wandering" in endings


def test_the_cli_refuses_a_negative_or_infinite_charge(tmp_path, capsys):
    for bad in ("-1", "inf", "nan"):
        assert cli_main(["--wandering-penalty", bad, "--out", str(tmp_path / "x")]) == 2
        assert "--wandering-penalty" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
