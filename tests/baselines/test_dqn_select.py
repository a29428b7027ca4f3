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
