"""baselines/dqn/select.py: the checkpoint-selection rule on hand-made measurements."""

from __future__ import annotations

from pathlib import Path

import pytest

from marinetraffic.baselines.dqn import select


def row(episode, wins_600, cases):
    return {"snapshot": f"ep-{episode:05d}.pt", "episode": episode, "wins_600": wins_600, "cases_reached": cases}


def test_highest_validation_success_wins_unless_a_near_tie_reaches_more_fixed_cases():
    assert select.choose([row(500, 400, 2), row(1000, 420, 2), row(1500, 410, 4)])["episode"] == 1000
    # 415 is within 6 seeds of 420 and reaches all four cases: preferred.
    assert select.choose([row(500, 415, 4), row(1000, 420, 2)])["episode"] == 500
    # Equal on both: the earlier checkpoint.
    assert select.choose([row(1500, 420, 3), row(1000, 420, 3)])["episode"] == 1000


def test_snapshot_names_and_a_run_without_snapshots(tmp_path):
    assert select.episode_of(Path("ep-00500.pt")) == 500
    with pytest.raises(ValueError, match="not a snapshot name"):
        select.episode_of(Path("policy.pt"))
    with pytest.raises(FileNotFoundError, match="train with --snapshot-every"):
        select.snapshots(tmp_path)


def test_pooled_runs_tie_break_by_the_run_given_first():
    a, b = {**row(1000, 420, 3), "order": 5}, {**row(1000, 420, 3), "order": 2}
    assert select.choose([a, b])["order"] == 2


def test_a_snapshot_is_staged_as_the_config_of_its_episode_count(tmp_path, monkeypatch):
    pytest.importorskip("torch")
    import torch

    from marinetraffic.baselines.dqn import config as cfgmod
    from marinetraffic.baselines.dqn.checkpoint import load_checkpoint
    from marinetraffic.baselines.dqn.evaluate import stage_snapshot
    from marinetraffic.baselines.dqn.train import PLOT_NAME, POLICY_CHECKPOINT, Trainer, snapshot_path

    run = cfgmod.PAPER_STATIC.replace(name="test-stage", episodes=4, batch_size=16, learning_starts=16,
                                      buffer_size=500, sync_every=2, epsilon_episodes=2)
    prefix = run.replace(episodes=2, deviations=("the first 2 episodes",))
    monkeypatch.setitem(cfgmod.CONFIGS, "test-stage-2", prefix)
    monkeypatch.setitem(cfgmod.CONFIGS, "test-other", prefix.replace(gamma=0.5))
    Trainer(run, seed=1, out=tmp_path / "run", snapshot_every=2).run()
    staged = stage_snapshot(tmp_path / "run", 2, "test-stage-2", tmp_path / "staged")
    ckpt = load_checkpoint(staged / POLICY_CHECKPOINT, kind="policy")
    snap = load_checkpoint(snapshot_path(tmp_path / "run", 2), kind="policy")
    assert ckpt.config == prefix and ckpt.episode == 2
    assert all(torch.equal(ckpt.data["model"][k], snap.data["model"][k]) for k in snap.data["model"])
    assert (staged / PLOT_NAME).stat().st_size > 0
    with pytest.raises(ValueError, match="beyond the episode count"):
        stage_snapshot(tmp_path / "run", 2, "test-other", tmp_path / "x")
    with pytest.raises(ValueError, match="has 2 episodes, the snapshot 4"):
        stage_snapshot(tmp_path / "run", 4, "test-stage-2", tmp_path / "x")
