"""The PPO trainer's clearance term (baselines/ppo/shaping.py, ``PPOConfig.clearance_weight``): the observed
clearance, its agreement with the score's clearance credit, the reward it charges in the trainer, the log's
clearance columns and the named configs."""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.shaping import (clearance_charge, clearance_shortfall,  # noqa: E402
                                                 observed_clearance_L)
from marinetraffic.baselines.ppo.train import (CONFIGS, LOG_NAME, PPOConfig, Trainer, build_parser,  # noqa: E402
                                               cli_main)
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402
from marinetraffic.evaluation.score import clearance_credit  # noqa: E402

K = 3


def _obs(*neighbours):
    """One neighbours observation (k = 3) with the given (x_rel, y_rel, size) rows present, the rest padding."""
    row = np.zeros(len(OWN_NAMES) + K * len(NEIGHBOUR_NAMES))
    for slot, (x, y, size) in enumerate(neighbours):
        base = len(OWN_NAMES) + slot * len(NEIGHBOUR_NAMES)
        row[base + NEIGHBOUR_NAMES.index("x_rel")] = x
        row[base + NEIGHBOUR_NAMES.index("y_rel")] = y
        row[base + NEIGHBOUR_NAMES.index("size")] = size
        row[base + NEIGHBOUR_NAMES.index("present")] = 1.0
    return row


def test_observed_clearance_is_range_less_both_sizes_over_present_rows():
    obs = np.stack([
        _obs((3.0, 4.0, 0.5)),                      # 5 - 0.5 - 0.5 own half length
        _obs((3.0, 4.0, 0.5), (0.0, -2.0, 0.25)),   # the nearer surface: 2 - 0.25 - 0.5
        _obs(),                                     # nothing in view
        _obs((0.3, 0.0, 0.5)),                      # overlapping: clamped to contact
    ])
    got = observed_clearance_L(obs)
    np.testing.assert_allclose(got[:2], [4.0, 1.25])
    assert math.isinf(got[2]) and got[3] == 0.0


def test_observed_clearance_refuses_another_observation():
    with pytest.raises(ValueError, match="neighbours observation"):
        observed_clearance_L(np.zeros((2, 9)))


def test_shortfall_is_one_minus_the_scores_clearance_credit():
    d = np.array([0.0, 1e-9, 0.3, 1.0, 1.5, 2.0, 2.7, 4.0, 6.0])
    expected = [1.0 - clearance_credit(x) for x in d]
    np.testing.assert_allclose(clearance_shortfall(d), expected, atol=1e-9)
    assert clearance_shortfall(np.array([np.inf]))[0] == 0.0


def test_the_instalments_sum_to_the_episodes_charge_on_its_minimum():
    track = np.array([np.inf, 7.0, 3.5, 3.5, 2.2, 1.4, 0.9, 1.6, 5.0])  # observed clearance, step by step
    running = np.minimum.accumulate(track)
    paid = [clearance_charge(running[t - 1:t], running[t:t + 1], 50.0)[0] for t in range(1, len(track))]
    assert all(p >= 0.0 for p in paid) and paid[-1] == 0.0 and paid[-2] == 0.0  # drawing clear costs nothing
    assert math.isclose(sum(paid), 50.0 * (1.0 - clearance_credit(0.9)), rel_tol=1e-12)
    with pytest.raises(ValueError, match="cannot rise"):
        clearance_charge(np.array([1.0]), np.array([2.0]), 1.0)


TINY = PPOConfig(name="ppo-shaping-test", families=(fam.Family("multi-scripted", "multi-crossing-scripted-v1", 3),),
                 hidden=(8,), num_steps=8, total_steps=48, num_minibatches=2, update_epochs=1, checkpoint_every=100)


def test_the_trainer_charges_the_clearance_term_on_the_step_reward():
    weight = 7.0
    plain = Trainer(TINY, seed=5)
    shaped = Trainer(dataclasses.replace(TINY, clearance_weight=weight), seed=5)
    rng = np.random.default_rng(0)
    charged = 0
    for _ in range(60):
        actions = rng.uniform(-1, 1, (3, 1))
        before = shaped._ep_min_clearance.copy()
        o0, r0, te0, tr0, _, ended0 = plain._step_envs(actions)
        o1, r1, te1, tr1, _, ended1 = shaped._step_envs(actions)
        np.testing.assert_array_equal(o0, o1)  # the term changes rewards only
        live = ~(te0 | tr0)
        np.testing.assert_array_equal(shaped._ep_min_clearance[live],
                                      np.minimum(before, observed_clearance_L(o0))[live])
        expected = weight * (clearance_shortfall(shaped._ep_min_clearance) - clearance_shortfall(before))
        np.testing.assert_allclose((r0 - r1)[live], expected[live], atol=1e-9)
        charged += int((expected[live] > 0).sum())
        assert ended0 == ended1
    assert charged > 0  # the crossing ships came inside 4 L at least once


def test_the_log_has_the_observed_clearance_columns(tmp_path):
    trainer = Trainer(dataclasses.replace(TINY, clearance_weight=5.0), seed=1, out=tmp_path)
    trainer.run()
    with open(tmp_path / LOG_NAME) as fh:
        rows = list(csv.DictReader(fh))
    assert rows and {"near_miss", "median_clearance"} <= set(rows[0])


def test_named_configs_keep_the_default_and_differ_only_in_the_clearance_term():
    assert CONFIGS["ppo"] == PPOConfig() and PPOConfig().clearance_weight == 0.0
    shaped = CONFIGS["ppo-clearance"]
    assert shaped.clearance_weight > 0.0
    assert dataclasses.replace(shaped, name="ppo", clearance_weight=0.0) == PPOConfig()
    assert build_parser().parse_args(["--config", "ppo-clearance"]).config == "ppo-clearance"
    assert PPOConfig.from_dict(shaped.to_dict()) == shaped


def test_a_bad_clearance_weight_is_refused(tmp_path, capsys):
    assert cli_main(["--clearance-weight", "-1", "--out", str(tmp_path / "x")]) == 2
    assert "--clearance-weight" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
