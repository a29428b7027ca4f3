"""DQN from demonstrations (baselines/dqn/demonstrations.py and the DQfD parts of train.py): the large-margin loss,
demonstration files made by the plan search and rebuilt by replay (refused when they do not replay), a short run
with demonstrations that resumes exactly, and configs without demonstrations untouched."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.dqn import config as cfgmod  # noqa: E402
from marinetraffic.baselines.dqn import demonstrations as demo  # noqa: E402
from marinetraffic.baselines.dqn.checkpoint import load_checkpoint  # noqa: E402
from marinetraffic.baselines.dqn.train import (POLICY_CHECKPOINT, TRAINING_CHECKPOINT, Trainer,  # noqa: E402
                                               episode_seed, large_margin_loss, snapshot_path)

SCENARIO = "encounter-dynamic-plus-v3.yaml"  # the dynamic-plus-4 training scenario


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("demos") / "set.json"
    data = demo.generate(SCENARIO, path, seeds=3, progress=False)
    return path, data


def small(path, **changes):
    values = dict(name="test-dqfd", episodes=4, batch_size=16, learning_starts=16, buffer_size=500, sync_every=2,
                  demonstrations=str(path), demo_pretrain_steps=10, demo_share=0.25)
    values.update(changes)
    return cfgmod.DYNAMIC_PLUS_4.replace(**values)


def _rewrite(src, dst, change):
    data = json.loads(src.read_text())
    change(data)
    dst.write_text(json.dumps(data))
    return dst


# ---- the loss ---------------------------------------------------------------------------------------------------

def test_large_margin_loss_by_hand():
    q = torch.tensor([[1.0, 2.0, 0.5], [3.0, 0.0, 0.0], [0.0, 5.0, 4.0]], requires_grad=True)
    a = torch.tensor([0, 1, 1])
    # row 0: max(1, 2.8, 1.3) - 1 = 1.8; row 1: max(3.8, 0, 0.8) - 0 = 3.8; row 2: the demonstrated action leads by
    # 1 > 0.8: max(0.8, 5, 4.8) - 5 = 0.
    loss = large_margin_loss(q, a, 0.8)
    assert loss.item() == pytest.approx((1.8 + 3.8 + 0.0) / 3)
    loss.backward()
    # Descent raises the demonstrated action's value and lowers the offending one; row 2 is left alone.
    g = q.grad.numpy() * 3
    assert np.allclose(g, [[-1, 1, 0], [1, -1, 0], [0, 0, 0]])
    assert large_margin_loss(q.detach(), a, 0.0).item() == pytest.approx((1.0 + 3.0) / 3)


# ---- configs ----------------------------------------------------------------------------------------------------

def test_configs_without_demonstrations_serialise_as_before():
    for name, config in cfgmod.CONFIGS.items():
        if config.demonstrations is None and not config.dagger_labels:  # (labels use the demo_* fields too)
            d = config.to_dict()
            assert not set(cfgmod.DEMO_FIELDS) & set(d), name
            assert cfgmod.DQNConfig.from_dict(d) == config
    with pytest.raises(ValueError, match="need a demonstrations file"):
        cfgmod.PAPER_STATIC.replace(demo_share=0.25)
    with pytest.raises(ValueError, match="demo_share > 0 or demo_pretrain_steps > 0"):
        cfgmod.PAPER_STATIC.replace(demonstrations="x.json")
    with pytest.raises(ValueError, match="demo_share"):
        cfgmod.PAPER_STATIC.replace(demonstrations="x.json", demo_share=1.0)
    with_demos = cfgmod.PAPER_STATIC.replace(demonstrations="x.json", demo_share=0.5)
    assert cfgmod.DQNConfig.from_dict(with_demos.to_dict()) == with_demos
    assert with_demos.to_dict()["demo_share"] == 0.5


def test_a_run_without_demonstrations_has_none_of_their_state(tmp_path):
    config = cfgmod.PAPER_STATIC.replace(name="test-plain", episodes=2, batch_size=16, learning_starts=16,
                                         buffer_size=500, sync_every=2)
    trainer = Trainer(config, seed=3, out=tmp_path)
    trainer.run()
    assert trainer.demos is None and trainer.demo_rng is None and trainer.gradient_steps > 0
    data = load_checkpoint(tmp_path / TRAINING_CHECKPOINT).data
    assert set(data["rng"]) == {"explore", "replay"}
    assert set(data["counters"]) == {"env_steps", "gradient_steps", "wall_s"}
    assert set(load_checkpoint(tmp_path / POLICY_CHECKPOINT).data["training"]) == {"env_steps", "gradient_steps",
                                                                                  "wall_s"}


# ---- demonstration files ----------------------------------------------------------------------------------------

def test_generated_set_rebuilds_into_winning_transitions(demo_file):
    path, data = demo_file
    assert data["seeds_searched"] == 3 and data["first_seed"] == demo.DEMO_SEED_BASE
    assert len(data["episodes"]) + len(data["lost"]) + len(data["unverified"]) == 3 and data["episodes"]
    demos = demo.load(str(path))
    assert all(2**62 <= d.seed < 2**63 for d in demos.episodes)
    tr = demo.rebuild(demos, cfgmod.DYNAMIC_PLUS_4.resolved_scenario(), observation="neighbours", action="paper",
                      max_steps=160)
    assert len(tr) == sum(d.steps for d in demos.episodes) and tr.obs.shape[1] == 63
    # Each episode's rewards add up to its stored return, and only its last transition is terminal.
    k = 0
    for d in demos.episodes:
        assert float(tr.reward[k:k + d.steps].astype(np.float64).sum()) == pytest.approx(d.ret, rel=1e-5)
        assert list(tr.done[k:k + d.steps]) == [0.0] * (d.steps - 1) + [1.0]
        assert "".join(map(str, tr.action[k:k + d.steps])) == d.actions
        np.testing.assert_array_equal(tr.obs[k + 1:k + d.steps], tr.next_obs[k:k + d.steps - 1])
        k += d.steps


def test_generation_resumes_where_it_stopped(demo_file, tmp_path):
    path, data = demo_file
    part = tmp_path / "part.json"
    demo.generate(SCENARIO, part, seeds=1, progress=False)
    with pytest.raises(demo.DemonstrationError, match="exists; pass --resume"):
        demo.generate(SCENARIO, part, seeds=3, progress=False)
    resumed = demo.generate(SCENARIO, part, seeds=3, progress=False, resume=True)
    assert resumed["episodes"] == data["episodes"] and resumed["lost"] == data["lost"]
    with pytest.raises(demo.DemonstrationError, match="'first_seed' differs"):
        demo.generate(SCENARIO, part, seeds=3, first_seed=2**62, progress=False, resume=True)


def test_a_changed_or_bad_file_is_refused_with_the_reason(demo_file, tmp_path):
    path, _ = demo_file
    scenario = cfgmod.DYNAMIC_PLUS_4.resolved_scenario()

    def rebuild(p):
        return demo.rebuild(demo.load(str(p)), scenario, observation="neighbours", action="paper")

    def flip(data):  # the first demonstration steers hard to the other side from its first step on
        e = data["episodes"][0]
        e["actions"] = "".join(str(4 - int(c)) for c in e["actions"])

    with pytest.raises(demo.DemonstrationError, match=r"episode 0 \(seed \d+\):"):
        rebuild(_rewrite(path, tmp_path / "flipped.json", flip))

    def scale_return(data):
        data["episodes"][0]["return"] += 1.0

    with pytest.raises(demo.DemonstrationError, match="return .* differs from the file's"):
        rebuild(_rewrite(path, tmp_path / "ret.json", scale_return))

    def other_scenario(data):
        data["scenario"] = "encounter-dynamic-v1"

    with pytest.raises(demo.DemonstrationError, match="made on 'encounter-dynamic-v1'"):
        rebuild(_rewrite(path, tmp_path / "scen.json", other_scenario))

    def short(data):
        data["episodes"][0]["steps"] += 1

    with pytest.raises(demo.DemonstrationError, match=r"episodes\[0\]'.steps: expected the number of actions"):
        demo.load(str(_rewrite(path, tmp_path / "steps.json", short)))
    bad = tmp_path / "bad.json"
    bad.write_text('{\n "format": "marinetraffic-dqn-demonstrations",\n oops\n}')
    with pytest.raises(demo.DemonstrationError, match="line 3: not JSON"):
        demo.load(str(bad))
    with pytest.raises(demo.DemonstrationError, match="cannot be read"):
        demo.load(str(tmp_path / "missing.json"))


def test_the_trainer_refuses_demonstrations_that_share_a_seed_with_its_episodes(demo_file, tmp_path):
    path, _ = demo_file

    def clash(data):
        data["episodes"][0]["seed"] = episode_seed(0, 1)

    bad = _rewrite(path, tmp_path / "clash.json", clash)
    with pytest.raises(demo.DemonstrationError, match="also episode seeds of run seed 0"):
        Trainer(small(bad), seed=0)


# ---- training with demonstrations -------------------------------------------------------------------------------

def test_smoke_run_with_demonstrations_pretrains_mixes_batches_and_resumes_exactly(demo_file, tmp_path):
    path, _ = demo_file
    config = small(path)
    full = Trainer(config, seed=5, out=tmp_path / "full", snapshot_every=2)
    seen = []
    history = full.run(on_pretrain=lambda step, loss: seen.append((step, loss)))
    assert [s for s, _ in seen] == list(range(1, 11)) and all(math.isfinite(x) for _, x in seen)
    assert full.pretrain_steps == 10 and full.demo_batch == 4
    assert full.gradient_steps == 10 + full.env_steps // 4 - math.ceil(16 / 4) + 1
    assert [r["episode"] for r in history] == [0, 1, 2, 3]
    # Snapshot 0 is the network after pre-training, before any episode.
    pre = load_checkpoint(snapshot_path(tmp_path / "full", 0), kind="policy")
    assert pre.episode == 0 and pre.data["training"]["pretrain_steps"] == 10 and pre.config == config
    # Pre-training moved the network towards the demonstrations: J_E on them is lower than at initialisation.
    fresh = Trainer(config.replace(demo_pretrain_steps=0), seed=5)
    tr = full.demos
    obs, act = torch.from_numpy(tr.obs), torch.from_numpy(tr.action)
    net = pre.network()
    with torch.no_grad():
        assert large_margin_loss(net(obs), act, 0.8) < large_margin_loss(fresh.q_network(obs), act, 0.8)

    # Interrupted after the first block and resumed: the same run.
    part = tmp_path / "part"
    Trainer(config.replace(episodes=2), seed=5, out=part).run()
    resumed = Trainer(config, seed=5, out=part, resume=True)
    assert resumed.pretrain_steps == 10 and resumed.episode == 2
    final = resumed.run()
    assert [r["loss"] for r in final] == [r["loss"] for r in history]
    assert [r["return"] for r in final] == [r["return"] for r in history]
    a = load_checkpoint(tmp_path / "full" / POLICY_CHECKPOINT).data["model"]
    b = load_checkpoint(part / POLICY_CHECKPOINT).data["model"]
    assert all(torch.equal(a[k], b[k]) for k in a)
    # Without the demonstration share the batches are the replay's alone: another run.
    other = Trainer(config.replace(demo_share=0.0), seed=5).run()
    assert [r["loss"] for r in other] != [r["loss"] for r in history]
