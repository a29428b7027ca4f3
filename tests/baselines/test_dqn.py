"""The paper's DQN (baselines/dqn): schedules, network mirror, replay, gradient step, trainer, resume, CLI, policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")


import marinetraffic  # noqa: E402
from marinetraffic.baselines.dqn import config as cfgmod  # noqa: E402
from marinetraffic.baselines.dqn.checkpoint import CheckpointError, load_checkpoint  # noqa: E402
from marinetraffic.baselines.dqn.network import NumpyMirror, QNetwork  # noqa: E402
from marinetraffic.baselines.dqn.policy import DQNPolicy  # noqa: E402
from marinetraffic.baselines.dqn.replay import ReplayBuffer  # noqa: E402
from marinetraffic.baselines.dqn.train import (EVAL_SEED_BASE, LOG_NAME, PLOT_NAME, POLICY_CHECKPOINT,  # noqa: E402
                                               SNAPSHOT_DIR, TRAINING_CHECKPOINT, Trainer, episode_seed,
                                               moving_average, snapshot_path)

# A small but complete configuration: the paper's static set-up with a short buffer and small batches, so that a
# few episodes already make gradient steps.
SMALL = cfgmod.PAPER_STATIC.replace(name="test-small", episodes=4, batch_size=16, learning_starts=16,
                                    buffer_size=500, sync_every=2, train_every=10)


# ---- schedules --------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("config", [cfgmod.PAPER_STATIC, cfgmod.PAPER_DYNAMIC])
def test_learning_rate_schedule_is_continuous_exponential_decay(config):
    for k in (0, 1, 7, 12_345, 50_000, 100_000, 137_777):
        assert config.learning_rate(k) == pytest.approx(0.00075 * config.lr_decay_rate ** (k / 50_000), rel=1e-12)
    assert config.learning_rate(50_000) == pytest.approx(0.00075 * config.lr_decay_rate)
    # continuous, not staircase: strictly decreasing between decay boundaries
    assert config.learning_rate(25_000) < config.learning_rate(24_999)


def test_table1_values():
    s, d = cfgmod.PAPER_STATIC, cfgmod.PAPER_DYNAMIC
    for c in (s, d):
        assert (c.lr0, c.lr_decay_steps, c.hidden, c.activation, c.gamma, c.batch_size, c.buffer_size, c.tau,
                c.target_update_every, c.max_episode_steps) == (0.00075, 50_000, (128, 128), "tanh", 0.97, 128,
                                                                100_000, 0.01, 1, 160)
        assert not c.double_dqn and c.deviations == ()
    assert (s.lr_decay_rate, s.episodes, s.train_every) == (0.4, 9_000, 10)
    assert (d.lr_decay_rate, d.episodes, d.train_every) == (0.5, 8_000, 5)
    assert s.scenario == marinetraffic.PAPER_STATIC_SCENARIO and d.scenario == marinetraffic.PAPER_DYNAMIC_SCENARIO


@pytest.mark.parametrize("paper, improved", [(cfgmod.PAPER_STATIC, cfgmod.IMPROVED_STATIC),
                                             (cfgmod.PAPER_DYNAMIC, cfgmod.IMPROVED_DYNAMIC)])
def test_improved_configs_differ_from_table1_only_where_documented(paper, improved):
    a, b = paper.to_dict(), improved.to_dict()
    changed = {k for k in a if a[k] != b[k]}
    assert changed == {"name", "double_dqn", "epsilon_end", "epsilon_episodes", "train_every", "deviations"}
    assert len(improved.deviations) == 3 and improved.double_dqn
    assert improved.epsilon(0) == 1.0 and improved.epsilon(paper.episodes - 1) == pytest.approx(0.02)


def test_scaled_static_adds_only_observation_scaling():
    a, b = cfgmod.IMPROVED_STATIC.to_dict(), cfgmod.SCALED_STATIC.to_dict()
    assert {k for k in a if a[k] != b[k]} == {"name", "scale_observations", "deviations"}
    assert len(cfgmod.SCALED_STATIC.deviations) == 4


def test_the_policy_mirror_adds_in_float64_so_that_float32_rounding_never_picks_the_action():
    """Two actions 0.01 apart on values near 2^20, where float32 rounds the gap away (one unit in the last place is
    0.125): the float32 mirror sees a tie and takes the lower index, the policy's float64 mirror the larger value."""
    net = QNetwork(7, 5)
    with torch.no_grad():
        for layer in net.layers[:-1]:
            layer.weight.zero_()
            layer.bias.fill_(10.0)  # every hidden unit at tanh(10)
        out = net.layers[-1]
        out.weight.zero_()
        out.weight[1:3] = 8192.0  # 128 units x 8192 = 2^20
        out.bias.zero_()
        out.bias[2] = 0.01
    x = np.zeros((1, 7), dtype=np.float32)
    assert NumpyMirror(net).greedy(x).tolist() == [1]
    assert NumpyMirror(net, dtype=np.float64).greedy(x).tolist() == [2]
    assert NumpyMirror(net, dtype=np.float64).q_values(x).dtype == np.float64


def test_input_scaling_is_part_of_the_network_and_its_mirror(tmp_path):
    from marinetraffic.baselines.dqn.network import OBSERVATION_SCALES, input_scale_for
    from marinetraffic.envs.observations import PAPER_DYNAMIC_NAMES

    names = PAPER_DYNAMIC_NAMES
    scale = input_scale_for(names)
    torch.manual_seed(6)
    scaled = QNetwork(9, 5, input_scale=scale)
    plain = QNetwork(9, 5)
    plain.load_state_dict({k: v for k, v in scaled.state_dict().items() if k != "input_scale"})
    x = torch.randn(4, 9) * 10
    torch.testing.assert_close(scaled(x), plain(x * torch.tensor(scale)))
    np.testing.assert_allclose(NumpyMirror(scaled).q_values(x.numpy()), scaled(x).detach().numpy(), rtol=1e-5,
                               atol=1e-5)
    assert OBSERVATION_SCALES["d_wp"] == pytest.approx(1 / 18)
    with pytest.raises(ValueError, match="no observation scale"):
        input_scale_for(["d_c", "mystery"])


def test_collision400_variant_trains_on_the_same_draws_with_only_the_penalty_changed():
    c = cfgmod.PAPER_STATIC_COLLISION400
    a, b = cfgmod.PAPER_STATIC.to_dict(), c.to_dict()
    assert {k for k in a if a[k] != b[k]} == {"name", "scenario", "eval_scenario", "deviations"}
    assert c.evaluation_scenario == marinetraffic.PAPER_STATIC_SCENARIO
    train = marinetraffic.parallel_env(c.resolved_scenario())
    test = marinetraffic.parallel_env(c.evaluation_scenario)
    for seed in (0, 1_000_052, 2**62 + 5):
        train.reset(seed=seed)
        test.reset(seed=seed)
        assert train.instance.circles == test.instance.circles
        np.testing.assert_array_equal(train.instance.vessels[0].route_m, test.instance.vessels[0].route_m)
    assert train.instance.rewards.collision_static == -400.0
    assert test.instance.rewards.collision_static == -100.0
    import dataclasses

    rest = [f.name for f in dataclasses.fields(train.instance.rewards) if f.name != "collision_static"]
    assert all(getattr(train.instance.rewards, n) == getattr(test.instance.rewards, n) for n in rest)


def test_epsilon_schedule_is_linear_per_episode_from_one_to_zero():
    c = cfgmod.PAPER_STATIC
    n = c.episodes
    assert c.epsilon(0) == 1.0
    assert c.epsilon(n - 1) == 0.0
    for e in (1, 100, 4_321, 8_000):
        assert c.epsilon(e) == pytest.approx(1.0 - e / (n - 1), abs=1e-15)
    assert c.epsilon(n + 10) == 0.0
    short = c.replace(episodes=5)
    assert [short.epsilon(e) for e in range(5)] == pytest.approx([1.0, 0.75, 0.5, 0.25, 0.0])


def test_config_round_trip_and_validation():
    c = cfgmod.PAPER_DYNAMIC
    assert cfgmod.DQNConfig.from_dict(c.to_dict()) == c
    with pytest.raises(ValueError, match="unknown config fields"):
        cfgmod.DQNConfig.from_dict({**c.to_dict(), "lr": 1.0})
    with pytest.raises(ValueError, match="tau"):
        c.replace(tau=0.0)
    with pytest.raises(ValueError, match="unknown DQN config"):
        cfgmod.get_config("nope")


# ---- network, replay, learner -----------------------------------------------------------------------------------

def test_tf_agents_initialisation_statistics():
    torch.manual_seed(0)
    net = QNetwork(7, 5, (128, 128), "tanh", "tf-agents")
    w0 = net.layers[0].weight.detach()
    assert float(w0.std()) == pytest.approx(math.sqrt(2 / 7), rel=0.1)
    assert float(w0.abs().max()) <= 2 * math.sqrt(2 / 7) / 0.87962566103423978 + 1e-6
    assert float(net.layers[-1].weight.detach().abs().max()) <= 0.03
    assert torch.all(net.layers[-1].bias == -0.2)
    assert torch.all(net.layers[0].bias == 0.0)


def _random_replay(rng, n, obs_size=7, reward=None):
    buf = ReplayBuffer(n, obs_size)
    for _ in range(n):
        buf.add(rng.normal(size=obs_size), int(rng.integers(5)), float(rng.normal()) if reward is None else reward,
                rng.normal(size=obs_size), bool(rng.random() < 0.1))
    return buf


def test_numpy_mirror_tracks_the_torch_network_through_training():
    trainer = Trainer(SMALL, seed=1)
    rng = np.random.default_rng(0)
    buf = _random_replay(rng, 200)
    x = rng.normal(size=(32, 7)).astype(np.float32)
    for _ in range(5):
        trainer.train_step(buf.sample(rng, 16))
        with torch.no_grad():
            expected = trainer.q_network(torch.from_numpy(x)).numpy()
        np.testing.assert_allclose(trainer.q_numpy.q_values(x), expected, rtol=1e-5, atol=1e-5)
    assert trainer.gradient_steps == 5


def test_gradient_step_applies_the_scheduled_rate_and_soft_target_update():
    config = SMALL.replace(lr_decay_steps=3, lr_decay_rate=0.5)
    trainer = Trainer(config, seed=2)
    rng = np.random.default_rng(1)
    buf = _random_replay(rng, 64, reward=1.0)
    for k in range(4):
        target_before = [p.clone() for p in trainer.target_network.parameters()]
        loss = trainer.train_step(buf.sample(rng, 16))
        assert math.isfinite(loss)
        assert trainer.optimizer.param_groups[0]["lr"] == pytest.approx(config.learning_rate(k))
        for tb, t, o in zip(target_before, trainer.target_network.parameters(), trainer.q_network.parameters()):
            torch.testing.assert_close(t, 0.99 * tb + 0.01 * o)
    assert trainer.learning_rate == pytest.approx(config.learning_rate(4))


def test_first_gradient_step_is_the_textbook_adam_step_at_lr0():
    # From a fresh Adam state the bias-corrected moments are g and g**2, so the step is -lr0 g / (|g| + eps):
    # torch.optim.Adam with beta = (0.9, 0.999), eps = 1e-8, no weight decay, at the schedule's first rate.
    trainer = Trainer(SMALL, seed=4)
    assert isinstance(trainer.optimizer, torch.optim.Adam)
    rng = np.random.default_rng(4)
    before = [p.detach().clone() for p in trainer.q_network.parameters()]
    trainer.train_step(_random_replay(rng, 64).sample(rng, 16))
    for p, p0 in zip(trainer.q_network.parameters(), before):
        g = p.grad
        expected = p0 - SMALL.lr0 * g / (g.abs() + 1e-8)
        torch.testing.assert_close(p.detach(), expected, rtol=1e-5, atol=1e-9)


def test_huber_td_loss_matches_hand_computation():
    trainer = Trainer(SMALL.replace(gamma=0.97), seed=3)
    rng = np.random.default_rng(3)
    obs = (rng.normal(size=(4, 7)) * 3).astype(np.float32)
    nxt = (rng.normal(size=(4, 7)) * 3).astype(np.float32)
    act = np.array([1, 0, 4, 2])
    rew = np.array([5.0, -0.2, 0.3, -100.0], dtype=np.float32)
    done = np.array([0.0, 1.0, 0.0, 1.0], dtype=np.float32)
    with torch.no_grad():
        q = trainer.q_network(torch.from_numpy(obs)).numpy()[np.arange(4), act]
        nq = trainer.target_network(torch.from_numpy(nxt)).numpy().max(axis=1)
    y = rew + 0.97 * (1 - done) * nq
    err = np.abs(q - y)
    assert err.min() <= 1.0 < err.max()  # both branches of the Huber loss
    huber = np.where(err <= 1.0, 0.5 * err ** 2, err - 0.5).mean()
    assert trainer.train_step((obs, act, rew, nxt, done)) == pytest.approx(float(huber), rel=1e-5)


def test_replay_ring_buffer_and_state_round_trip():
    buf = ReplayBuffer(3, 2)
    for i in range(5):
        buf.add([i, i], i, float(i), [i + 1, i + 1], i == 4)
    assert len(buf) == 3 and buf.pos == 2
    assert sorted(buf.action.tolist()) == [2, 3, 4]  # the two oldest were overwritten
    other = ReplayBuffer(3, 2)
    other.load_state_dict(buf.state_dict())
    for name in ("obs", "next_obs", "action", "reward", "done"):
        np.testing.assert_array_equal(getattr(other, name), getattr(buf, name))
    assert (other.pos, other.size) == (buf.pos, buf.size)
    with pytest.raises(ValueError, match="does not fit"):
        ReplayBuffer(4, 2).load_state_dict(buf.state_dict())


# ---- seeds ------------------------------------------------------------------------------------------------------

def test_training_seeds_are_disjoint_from_evaluation_seeds():
    seeds = [episode_seed(0, e) for e in range(2_000)]
    assert len(set(seeds)) == len(seeds)
    assert all(2**62 <= s < 2**63 for s in seeds)
    assert min(seeds) > EVAL_SEED_BASE + 10**6
    assert episode_seed(1, 0) != episode_seed(0, 0)


def test_moving_average_skips_nan():
    np.testing.assert_allclose(moving_average([1, np.nan, 3, 5], window=2), [1, 1, 3, 4])


# ---- trainer: smoke, determinism, resume ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("dqn-run")
    trainer = Trainer(SMALL, seed=7, out=out)
    history = trainer.run()
    return out, trainer, history


def test_training_smoke_writes_log_checkpoints_and_plot(trained):
    out, trainer, history = trained
    assert [r["episode"] for r in history] == [0, 1, 2, 3]
    assert all(r["end"] in ("goal", "collision", "wandering", "time_limit") for r in history)
    losses = [r["loss"] for r in history if not math.isnan(r["loss"])]
    assert losses and all(math.isfinite(x) and x >= 0 for x in losses)
    assert trainer.gradient_steps == trainer.env_steps // 10 - math.ceil(SMALL.learning_starts / 10) + 1
    assert [r["epsilon"] for r in history] == [SMALL.epsilon(e) for e in range(4)]
    for name in (LOG_NAME, PLOT_NAME, POLICY_CHECKPOINT, TRAINING_CHECKPOINT):
        assert (out / name).stat().st_size > 0
    rows = (out / LOG_NAME).read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("episode,seed,steps,return")
    ckpt = load_checkpoint(out / POLICY_CHECKPOINT, kind="policy")
    assert ckpt.episode == 4 and ckpt.seed == 7 and ckpt.config == SMALL
    assert ckpt.observation_size == 7 and ckpt.action_size == 5
    net = ckpt.network()
    x = torch.randn(3, 7)
    torch.testing.assert_close(net(x), trainer.q_network(x))


def test_same_seed_same_losses_and_actions(trained):
    _, trainer, history = trained
    # The first two episodes of a 2-episode run with the 4-episode epsilon schedule are those of the 4-episode run.
    fixed = SMALL.replace(episodes=2, epsilon_episodes=4)
    a = Trainer(fixed, seed=7).run()
    assert [r["loss"] for r in a] == [r["loss"] for r in history[:2]]
    assert [r["return"] for r in a] == [r["return"] for r in history[:2]]
    other = Trainer(fixed, seed=8).run()
    assert [r["return"] for r in other] != [r["return"] for r in a]


def test_resume_continues_the_episode_counter_and_reproduces_the_run(trained, tmp_path):
    _, _, history = trained

    class Stop(Exception):
        pass

    def interrupt(row):
        if row["episode"] == 2:  # inside the second block: the checkpoint holds episodes 0-1
            raise Stop

    with pytest.raises(Stop):
        Trainer(SMALL, seed=7, out=tmp_path).run(interrupt)
    assert load_checkpoint(tmp_path / TRAINING_CHECKPOINT).episode == 2
    resumed = Trainer(SMALL, seed=7, out=tmp_path, resume=True)
    assert resumed.episode == 2 and len(resumed.history) == 2
    seen = []
    final = resumed.run(lambda row: seen.append(row["episode"]))
    assert seen == [2, 3]
    assert [r["loss"] for r in final] == [r["loss"] for r in history]
    assert [r["return"] for r in final] == [r["return"] for r in history]
    assert len((tmp_path / LOG_NAME).read_text().splitlines()) == 5  # header + 4 rows, none duplicated
    with pytest.raises(CheckpointError, match="seed"):
        Trainer(SMALL, seed=8, out=tmp_path, resume=True)


def test_snapshots_keep_the_network_of_each_kth_episode_and_change_nothing_else(trained, tmp_path):
    _, _, history = trained
    trainer = Trainer(SMALL, seed=7, out=tmp_path, snapshot_every=2)
    final = trainer.run()
    assert [r["loss"] for r in final] == [r["loss"] for r in history]  # the run is the one without snapshots
    assert sorted(p.name for p in (tmp_path / SNAPSHOT_DIR).iterdir()) == ["ep-00002.pt", "ep-00004.pt"]
    assert snapshot_path(tmp_path, 2) == tmp_path / SNAPSHOT_DIR / "ep-00002.pt"
    early = load_checkpoint(snapshot_path(tmp_path, 2), kind="policy")
    last = load_checkpoint(snapshot_path(tmp_path, 4), kind="policy")
    assert (early.episode, last.episode) == (2, 4) and early.seed == last.seed == 7 and early.config == SMALL
    # The episode-2 snapshot holds the network after two episodes (a 2-episode run on the same schedules), not
    # the final one; the episode-4 snapshot is the policy.pt of the finished run.
    prefix = Trainer(SMALL.replace(episodes=2, epsilon_episodes=4), seed=7)
    prefix.run()
    final_state = load_checkpoint(tmp_path / POLICY_CHECKPOINT).data["model"]
    for key, value in prefix.q_network.state_dict().items():
        torch.testing.assert_close(early.data["model"][key], value, rtol=0, atol=0)
        torch.testing.assert_close(last.data["model"][key], final_state[key], rtol=0, atol=0)
    assert any(not torch.equal(early.data["model"][k], final_state[k]) for k in final_state)
    assert DQNPolicy(snapshot_path(tmp_path, 2)).act  # loads as a policy


def test_snapshots_need_a_multiple_of_sync_every_and_an_output_folder(tmp_path):
    with pytest.raises(ValueError, match=r"multiple of config '.*'s sync_every \(2\), got 3"):
        Trainer(SMALL, seed=7, out=tmp_path, snapshot_every=3)
    with pytest.raises(ValueError, match="multiple"):
        Trainer(SMALL, seed=7, out=tmp_path, snapshot_every=0)
    with pytest.raises(ValueError, match="needs an output folder"):
        Trainer(SMALL, seed=7, snapshot_every=2)


def test_cli_snapshot_every_writes_snapshots_and_refuses_an_off_schedule_value(tmp_path, monkeypatch, capsys):
    from marinetraffic.baselines.dqn.train import cli_main

    monkeypatch.setitem(cfgmod.CONFIGS, "test-small", SMALL)  # sync_every 2, 4 episodes
    out = tmp_path / "run"
    base = ["--config", "test-small", "--seed", "7", "--out", str(out), "--no-progress"]
    assert cli_main(base + ["--snapshot-every", "3"]) == 2
    assert "positive multiple of config 'test-small'" in capsys.readouterr().err and not out.exists()
    with pytest.raises(SystemExit):
        cli_main(base + ["--snapshot-every", "-2"])
    assert cli_main(base + ["--snapshot-every", "4"]) == 0
    assert sorted(p.name for p in (out / SNAPSHOT_DIR).iterdir()) == ["ep-00004.pt"]
    assert load_checkpoint(snapshot_path(out, 4), kind="policy").episode == 4


def test_training_checkpoint_of_the_hand_written_adam_format_is_refused_for_resume(trained, tmp_path):
    out, _, _ = trained
    data = load_checkpoint(out / TRAINING_CHECKPOINT, kind="training").data
    assert data["format_version"] == 2 and data["optimizer"]["param_groups"][0]["betas"] == (0.9, 0.999)
    # Format 1 as the trainer wrote it before torch.optim.Adam: the hand-written Adam's moments under "agent".
    old = {k: v for k, v in data.items() if k not in ("target_model", "optimizer")}
    old.update(format_version=1, agent={"online": data["model"], "target": data["target_model"],
                                        "optimizer": {"step": 3, "betas": [0.9, 0.999], "eps": 1e-8,
                                                      "exp_avg": [], "exp_avg_sq": []},
                                        "gradient_steps": 3})
    run = tmp_path / "old-run"
    run.mkdir()
    torch.save(old, run / TRAINING_CHECKPOINT)
    with pytest.raises(CheckpointError, match="format-version-1 training checkpoint.*hand-written Adam"):
        Trainer(SMALL, seed=7, out=run, resume=True)
    # ... while its network still loads as a policy, as every shipped (format 1, policy) checkpoint does.
    policy = DQNPolicy(run / TRAINING_CHECKPOINT)
    x = np.zeros((1, 7), dtype=np.float32)
    with torch.no_grad():
        expected = load_checkpoint(out / TRAINING_CHECKPOINT).network()(torch.from_numpy(x)).numpy()
    np.testing.assert_allclose(policy.q_values(x), expected, rtol=1e-6)
    p = tmp_path / "incomplete.pt"
    torch.save({k: v for k, v in data.items() if k != "optimizer"}, p)
    with pytest.raises(CheckpointError, match=r"a training checkpoint without \['optimizer'\]"):
        load_checkpoint(p)


# ---- checkpoint refusal -----------------------------------------------------------------------------------------

def _refused(path, pattern):
    with pytest.raises(CheckpointError, match=pattern) as info:
        load_checkpoint(path)
    assert str(path) in str(info.value)


def test_refuses_malformed_and_foreign_files(trained, tmp_path):
    out, _, _ = trained
    good = (out / POLICY_CHECKPOINT).read_bytes()

    p = tmp_path / "empty.pt"
    p.write_bytes(b"")
    _refused(p, "empty")

    p = tmp_path / "config.json"
    p.write_text('{"format": "marinetraffic-dqn"}')
    _refused(p, "JSON")

    p = tmp_path / "truncated.pt"
    p.write_bytes(good[: len(good) // 2])
    _refused(p, "truncated or corrupt")

    import zipfile

    p = tmp_path / "sb3.zip"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("data", "{}")
        zf.writestr("policy.pth", b"\0")
        zf.writestr("_stable_baselines3_version", "2.3.0")
    _refused(p, "Stable-Baselines3")

    p = tmp_path / "other.zip"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("readme.txt", "hello")
    _refused(p, "not one written by torch.save")

    p = tmp_path / "tensor.pt"
    torch.save(torch.zeros(3), p)
    _refused(p, "Tensor, not a checkpoint dict")

    p = tmp_path / "state_dict.pt"
    torch.save(QNetwork(7, 5).state_dict(), p)
    _refused(p, "format tag is None")

    p = tmp_path / "object.pt"
    torch.save({"format": "marinetraffic-dqn", "x": np.random.default_rng(0)}, p)
    _refused(p, "weights_only")

    import pickle

    p = tmp_path / "bare.pkl"
    p.write_bytes(pickle.dumps({"a": 1}))
    _refused(p, "bare pickle")

    data = load_checkpoint(out / POLICY_CHECKPOINT).data
    p = tmp_path / "newer.pt"
    torch.save({**data, "format_version": 99}, p)
    _refused(p, "newer")

    p = tmp_path / "missing.pt"
    torch.save({k: v for k, v in data.items() if k != "model"}, p)
    _refused(p, "missing fields")

    p = tmp_path / "shapes.pt"
    torch.save({**data, "model": QNetwork(9, 5).state_dict()}, p)
    _refused(p, "do not match")

    with pytest.raises(CheckpointError, match="expected a training checkpoint"):
        load_checkpoint(out / POLICY_CHECKPOINT, kind="training")
    with pytest.raises(FileNotFoundError, match="neither a file nor a shipped checkpoint"):
        load_checkpoint(tmp_path / "nothing.pt")


# ---- policy -----------------------------------------------------------------------------------------------------

def test_policy_is_greedy_over_the_network_and_steers_every_agent(trained):
    out, trainer, _ = trained
    policy = DQNPolicy(out / POLICY_CHECKPOINT)
    assert (policy.observation, policy.action, policy.privileged) == ("paper-static", "paper", False)
    rng = np.random.default_rng(3)
    obs = {f"ship{i}": rng.normal(size=7).astype(np.float32) for i in range(3)}
    actions = policy.act(obs, {})
    with torch.no_grad():
        q = trainer.q_network(torch.from_numpy(np.stack([obs[a] for a in sorted(obs)])))
    assert actions == {a: int(q[i].argmax()) for i, a in enumerate(sorted(obs))}
    assert policy.q_values(np.stack(list(obs.values()))).dtype == np.float64  # the float64 mirror decides
    assert policy.act({}, {}) == {}
    with pytest.raises(ValueError, match="7 observation values"):
        policy.act({"own": np.zeros(9, dtype=np.float32)}, {})


def test_cli_train_finds_the_trainer_through_the_entry_point(tmp_path, monkeypatch, capsys):
    from importlib import metadata

    from marinetraffic import cli
    from marinetraffic.cli import train as train_cli

    ep = metadata.EntryPoint(name="dqn", value="marinetraffic.baselines.dqn.train:cli_main",
                             group=train_cli.ENTRY_POINT_GROUP)
    monkeypatch.setattr(train_cli, "available", lambda: {"dqn": ep})
    out = tmp_path / "run"
    args = ["train", "dqn", "--config", "static", "--episodes", "1", "--out", str(out), "--no-progress"]
    assert cli.main(args) == 0
    assert load_checkpoint(out / POLICY_CHECKPOINT).episode == 1
    assert cli.main(args) == 2  # refuses to overwrite a run
    assert "--resume" in capsys.readouterr().err
    assert cli.main(["train", "nope"]) == 2
    assert "unknown trainer" in capsys.readouterr().err


def test_scaled_network_checkpoint_round_trip(tmp_path):
    trainer = Trainer(SMALL.replace(episodes=2, scale_observations=True), seed=3, out=tmp_path)
    trainer.run()
    policy = DQNPolicy(tmp_path / POLICY_CHECKPOINT)
    x = np.random.default_rng(0).normal(size=(6, 7)).astype(np.float32) * 10
    with torch.no_grad():
        expected = trainer.q_network(torch.from_numpy(x)).numpy()
    np.testing.assert_allclose(policy.q_values(x), expected, rtol=1e-5, atol=1e-5)
    assert "input_scale" in load_checkpoint(tmp_path / POLICY_CHECKPOINT).data["model"]
