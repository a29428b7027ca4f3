"""A small public suite and the real results of a few policies on it, for the tests of the leaderboard and of its
forgery checks: one owner for the suite text and the evaluation loop, so that both test files judge the same kind
of board."""

from __future__ import annotations

from pathlib import Path

from marinetraffic.evaluation import runner

SMALL_SUITE = """\
name: {name}
split: public
description: a few short episodes
thumbnails: [{thumbnails}]
entries:
  - {{scenario: static-line-1-v1, seeds: [0]}}
  - {{scenario: dynamic-2-v1, seeds: [0]}}
  - {{scenario: paper-static-v1, count: 2}}
"""


def suite_text(name: str, thumbnails: tuple[str, ...] = ("dynamic-2-v1",)) -> str:
    return SMALL_SUITE.format(name=name, thumbnails=", ".join(thumbnails))


def evaluate_board(root: Path, name: str, policies: tuple[str, ...], *, thumbnails=("dynamic-2-v1",),
                   records: bool = False) -> Path:
    """Write suite ``name`` into ``root`` and evaluate ``policies`` on it (serial backend) into ``root/results``;
    with ``records`` the full episode records go to ``root/records/<policy>``.  Returns the results folder."""
    (root / f"{name}.yaml").write_text(suite_text(name, thumbnails))
    folder = root / "results"
    for policy in policies:
        runner.evaluate(policy, root / f"{name}.yaml", out=folder / f"{policy}.{name}.json", backend="serial",
                        records_dir=root / "records" / policy if records else None)
    return folder
