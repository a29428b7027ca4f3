"""The PPO trainer's potential-based progress term (baselines/ppo/progress_shaping.py, ``PPOConfig.progress_weight``),
the exploration-noise ceiling (``max_log_std``) and the give-way logging switch (``log_give_way``)."""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.network import ActorCritic  # noqa: E402
from marinetraffic.baselines.ppo.progress_shaping import D_WP, progress_term  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, LOG_NAME, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402

WIDTH = len(OWN_NAMES) + 2 * len(NEIGHBOUR_NAMES)


def _obs(*d_wp):
    obs = np.zeros((len(d_wp), WIDTH))
    obs[:, D_WP] = d_wp
    return obs


def test_the_term_is_gamma_phi_after_minus_phi_before_with_phi_minus_weight_distance():
    before, after = _obs(10.0, 10.0, 4.0), _obs(9.7, 10.3, 4.0)
    got = progress_term(before, after, np.zeros(3, bool), 0.99, 2.0)
    np.testing.assert_allclose(got, [2.0 * (10.0 - 0.99 * 9.7), 2.0 * (10.0 - 0.99 * 10.3), 2.0 * 4.0 * 0.01])
    assert got[0] > 0.0 > got[1]  # a step towards the waypoint pays, a step away costs
    assert got[2] > 0.0  # standing still pays (1 - gamma) weight d: the drift of a negative potential


def test_a_terminal_state_has_zero_potential_and_a_leg_switch_is_paid_nothing():
    before, after = _obs(0.6, 12.0, 0.4), _obs(0.45, 12.2, 15.0)  # goal; a collision far out; a leg switch
    got = progress_term(before, after, np.array([True, True, False]), 0.99, 3.0)
    np.testing.assert_allclose(got, [3.0 * 0.6, 3.0 * 12.0, 0.0])
    with pytest.raises(ValueError, match="gamma"):
        progress_term(before, after, np.zeros(3, bool), 0.0, 1.0)


def test_over_an_episode_the_discounted_terms_telescope_to_minus_the_first_potential():
    """Whatever the path, sum_t gamma^t F_t = -Phi(s_0) = weight d_0 on an episode that terminates (Ng et al.)."""
    rng = np.random.default_rng(4)
    gamma, weight = 0.97, 1.5
    for _ in range(5):
        d = np.concatenate([[12.0], 12.0 + np.cumsum(rng.uniform(-0.4, 0.35, 40))])
        done = np.zeros(len(d) - 1, bool)
        done[-1] = True
        terms = [progress_term(_obs(d[t]), _obs(d[t + 1]), done[t:t + 1], gamma, weight)[0] for t in range(len(d) - 1)]
        assert math.isclose(sum(gamma ** t * f for t, f in enumerate(terms)), weight * d[0], rel_tol=1e-12)


TINY = PPOConfig(name="ppo-progress-test", families=(fam.Family("paper-static", "paper-static-v1", 3),),
                 hidden=(8,), num_steps=8, total_steps=48, num_minibatches=2, update_epochs=1, checkpoint_every=100)


def test_the_trainer_adds_the_progress_term_to_the_step_reward():
    weight = 2.0
    plain = Trainer(TINY, seed=5)
    shaped = Trainer(dataclasses.replace(TINY, progress_weight=weight), seed=5)
    rng = np.random.default_rng(1)
    paid = ended = 0
    for _ in range(120):
        actions = rng.uniform(-1, 1, (3, 1))
        before = shaped._obs.copy()
        o0, r0, te0, tr0, fin0, end0 = plain._step_envs(actions)
        o1, r1, te1, tr1, _, end1 = shaped._step_envs(actions)
        np.testing.assert_array_equal(o0, o1)  # the term changes rewards only
        live = ~(te0 | tr0)
        expected = progress_term(before, o0, te0, TINY.gamma, weight)
        np.testing.assert_allclose((r1 - r0)[live], expected[live], atol=1e-9)
        for i in np.flatnonzero(te0):  # a terminated copy: the whole potential of its last observation is paid
            assert math.isclose(r1[i] - r0[i], weight * float(before[i, D_WP]), rel_tol=1e-9, abs_tol=1e-9)
            ended += 1
        paid += int((np.abs(expected[live]) > 0).sum())
        plain._obs, shaped._obs = o0, o1
        assert end0 == end1
    assert paid > 0 and ended > 0


def test_the_noise_ceiling_caps_the_sampling_std_but_not_the_mean():
    net = ActorCritic(5, 1, (4,), initial_log_std=0.5, max_log_std=-1.0)
    assert float(net.log_std.detach()) == pytest.approx(-1.0)  # starts at the ceiling, not above it
    x = torch.zeros((3, 5))
    with torch.no_grad():
        net.log_std.fill_(0.5)  # as if the optimiser had pushed it up
    dist = net.distribution(x)
    np.testing.assert_allclose(dist.stddev.detach().numpy(), math.exp(-1.0), rtol=1e-6)
    free = ActorCritic(5, 1, (4,), initial_log_std=0.5)
    free.load_state_dict(net.state_dict())
    np.testing.assert_allclose(free.distribution(x).stddev.detach().numpy(), math.exp(0.5), rtol=1e-6)
    np.testing.assert_array_equal(free.distribution(x).mean.detach().numpy(), dist.mean.detach().numpy())
    with torch.no_grad():
        net.log_std.fill_(-1.0)
    net.distribution(x).entropy().sum().backward()  # at the ceiling the gradient still reaches the parameter,
    assert float(net.log_std.grad) == pytest.approx(3.0)  # so the optimiser can lower the noise (dH/dlog std = 1)
    trainer = Trainer(dataclasses.replace(TINY, initial_log_std=0.5, max_log_std=-1.0), seed=1)
    assert trainer._effective_log_std() == pytest.approx(-1.0)


def test_the_give_way_columns_are_classified_only_when_asked(tmp_path):
    assert not TINY.logs_give_way and CONFIGS["ppo-colregs"].logs_give_way
    assert dataclasses.replace(TINY, log_give_way=True).logs_give_way
    crossing = dataclasses.replace(TINY, families=(fam.Family("crossing-give-way", "crossing-give-way-random-v1", 3),))
    off, on = Trainer(crossing, seed=2, out=tmp_path / "off"), Trainer(dataclasses.replace(
        crossing, log_give_way=True), seed=2, out=tmp_path / "on")
    off.run(), on.run()
    rows = {}
    for name in ("off", "on"):
        with open(tmp_path / name / LOG_NAME) as fh:
            rows[name] = list(csv.DictReader(fh))
    assert all(r["give_way_share"] == "nan" for r in rows["off"])
    assert any(float(r["give_way_share"]) > 0.0 for r in rows["on"])  # the crossing ship puts own ship in give-way
    assert [r["return"] for r in rows["off"]] == [r["return"] for r in rows["on"]]  # logging changes no training
    with pytest.raises(ValueError, match="log_give_way"):
        Trainer(dataclasses.replace(crossing, port_turn_weight=1.0, log_give_way=False), seed=2)


def test_the_new_options_are_checked_on_the_command_line(tmp_path, capsys):
    assert cli_main(["--progress-weight", "-1", "--out", str(tmp_path / "a")]) == 2
    assert "--progress-weight" in capsys.readouterr().err
    assert cli_main(["--max-log-std", "inf", "--out", str(tmp_path / "b")]) == 2
    assert "--max-log-std" in capsys.readouterr().err
    assert cli_main(["--config", "ppo-colregs", "--no-log-give-way", "--out", str(tmp_path / "c")]) == 2
    assert "--no-log-give-way" in capsys.readouterr().err
    assert not any((tmp_path / x).exists() for x in "abc")


def test_the_mean_bound_loss_is_zero_inside_the_action_range_and_grows_outside():
    from marinetraffic.baselines.ppo.network import mean_bound_loss

    inside = torch.tensor([[-1.0], [0.3], [1.0]])
    assert float(mean_bound_loss(inside)) == 0.0
    mean = torch.tensor([[3.0], [-1.5], [0.0], [1.0]], requires_grad=True)
    loss = mean_bound_loss(mean)
    assert float(loss.detach()) == pytest.approx((2.0 ** 2 + 0.5 ** 2) / 4)
    loss.backward()
    np.testing.assert_allclose(mean.grad.numpy()[:, 0], [1.0, -0.25, 0.0, 0.0])  # pulls only the outside means in


def test_the_mean_bound_term_pulls_a_saturated_policy_back_and_the_log_counts_it(tmp_path):
    config = dataclasses.replace(TINY, total_steps=24 * 6, update_epochs=4, learning_rate=0.01, mean_bound_coef=5.0)
    trainer = Trainer(config, seed=3, out=tmp_path)
    with torch.no_grad():  # a policy whose mean rudder is far outside the range everywhere
        trainer.net.actor[-1].bias.fill_(4.0)
    trainer.run()
    with open(tmp_path / LOG_NAME) as fh:
        rows = list(csv.DictReader(fh))
    outside = [float(r["mean_outside_range"]) for r in rows]
    assert outside[0] == 1.0  # every copy-step of the first rollout had its mean outside [-1, 1]
    plain = Trainer(dataclasses.replace(config, mean_bound_coef=0.0), seed=3)
    with torch.no_grad():
        plain.net.actor[-1].bias.fill_(4.0)
    plain.run()
    pulled = float(plain.net.actor[-1].bias.detach()) - float(trainer.net.actor[-1].bias.detach())
    assert pulled > 0.1  # the term pulled the mean in
