"""The leaderboard: deterministic build, ranking, escaping of submitted text, the paired difference to LOS-PID,
refusal of invalid results, ``check`` catching changed scenarios and suites, stale scores and doctored aggregates;
the committed README/index are what the committed results build to."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from marinetraffic.evaluation import leaderboard, runner
from marinetraffic.evaluation.leaderboard import LeaderboardError, build, build_files, check

MINI = """\
name: mini-v1
split: public
description: three short episodes
thumbnails: [dynamic-2-v1, paper-static-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0]}
  - {scenario: dynamic-2-v1, seeds: [0]}
  - {scenario: paper-static-v1, count: 2}
"""


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """A results folder with three policies on a small suite (the suite lives in the folder above)."""
    root = tmp_path_factory.mktemp("board")
    suite = root / "mini-v1.yaml"
    suite.write_text(MINI)
    folder = root / "results"
    for policy in ("random", "los-pid", "hold-rudder"):
        runner.evaluate(policy, suite, out=folder / f"{policy}.mini-v1.json", backend="serial",
                        records_dir=root / "records" / policy)
    return folder


@pytest.fixture
def results_copy(board, tmp_path):
    folder = tmp_path / "results"
    shutil.copytree(board, folder)
    return folder


def _edit(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def test_build_is_deterministic_and_ranked(board, tmp_path):
    first = build_files(board)
    again = build_files(board)
    assert first == again
    # a copy of the folder (other paths, other file order on disk) builds the same bytes
    other = tmp_path / "elsewhere"
    shutil.copytree(board, other)
    assert build_files(other) == first
    written = build(board, tmp_path / "out")
    out = tmp_path / "out"
    assert {p.relative_to(out).as_posix(): p.read_text(encoding="utf-8") for p in written} == first
    scores = {}
    for path in board.glob("*.json"):
        data = json.loads(path.read_text())
        scores[data["policy"]["name"]] = data["aggregate"]["score"]["mean"]
    ranked = sorted(scores, key=lambda name: -scores[name])
    readme = first["README.md"]
    positions = [readme.index(f"| {rank} | [{name}](cards/{name}-v1.html) v") for rank, name in enumerate(ranked, 1)]
    assert positions == sorted(positions)
    assert "## Submit your policy" in readme and "marinetraffic evaluate --policy" in readme
    html = first["index.html"]
    assert html.count('<tr data-policy="') == 3 and html.count('<svg class="thumb"') == 6
    for banned in ("http://", "https://", "src=", "<link"):
        assert banned not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")


def test_difference_to_los_pid_is_paired_and_zero_for_itself(board):
    made, _ = leaderboard.entries(leaderboard.load_results(board)[0])
    by_name = {e.policy: e for e in made}
    assert by_name["los-pid"].public.delta is None  # no difference to itself is shown
    from marinetraffic.evaluation import metrics

    rows = {name: json.loads((board / f"{name}.mini-v1.json").read_text())["rows"] for name in by_name}
    expected = metrics.paired_difference(rows["random"], rows["los-pid"], n_boot=2000, seed=0)
    assert by_name["random"].public.delta[0] == pytest.approx(expected["mean"])
    assert expected["matched"] == 4


def test_submitted_text_is_escaped(results_copy):
    path = results_copy / "random.mini-v1.json"
    _edit(path, lambda d: d["policy"].update(name="<script>alert(1)</script>|x"))
    files = build_files(results_copy)
    assert "<script>alert" not in files["index.html"]
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in files["index.html"]
    assert "<script>alert" not in files["README.md"] and "\\|x" in files["README.md"]
    assert all("<script>alert" not in text for text in files.values())  # the description pages too


def test_build_refuses_an_invalid_result(results_copy):
    _edit(results_copy / "random.mini-v1.json", lambda d: d["rows"][0].update(score=250))
    with pytest.raises(LeaderboardError, match=r"random.mini-v1.json: rows\[0\].score"):
        build_files(results_copy)


def test_check_passes_on_consistent_results(board, monkeypatch, tmp_path):
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: board.parent)
    count, problems = check(board)
    assert count == 3 and problems == []


def test_check_catches_a_changed_scenario_hash(results_copy, monkeypatch, board):
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: board.parent)

    def change(d):
        d["scenarios"]["dynamic-2-v1"]["content_hash"] = "1" * 64
        for row in d["rows"]:
            if row["scenario_id"] == "dynamic-2-v1":
                row["scenario_hash"] = "1" * 64

    _edit(results_copy / "random.mini-v1.json", change)
    count, problems = check(results_copy)
    assert count == 3
    assert problems == ["random.mini-v1.json: scenario dynamic-2-v1 changed since this result was computed "
                        "(content hash 111111111111, now " + problems[0].split("now ")[1]]
    assert problems[0].endswith("re-evaluate")


def test_check_catches_a_changed_suite_stale_score_bad_name_and_doctored_aggregate(results_copy, monkeypatch,
                                                                                    board, tmp_path):
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "mini-v1.yaml").write_text(MINI.replace("count: 2", "count: 3"))
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: suites)
    _edit(results_copy / "random.mini-v1.json", lambda d: d["aggregate"]["score"].update(mean=99.0))
    _edit(results_copy / "los-pid.mini-v1.json", lambda d: d.update(score_version="0"))
    (results_copy / "hold-rudder.mini-v1.json").rename(results_copy / "hold.json")
    _, problems = check(results_copy)
    text = "\n".join(problems)
    assert text.count("suite mini-v1 changed since this result was computed") == 3
    assert "random.mini-v1.json: its aggregate does not follow from its rows" in text
    assert "los-pid.mini-v1.json: scored with score version 0" in text
    assert "hold.json: should be named hold-rudder.mini-v1.json" in text


def test_cli_check_exit_codes(results_copy, board):
    cli = [sys.executable, "-m", "marinetraffic.cli", "leaderboard"]
    (results_copy / "broken.json").write_text("{")
    done = subprocess.run(cli + ["check", "--results", str(results_copy)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1 and "broken.json:1:2: invalid JSON" in done.stderr
    refused = subprocess.run(cli + ["build", "--results", str(results_copy), "--out", str(results_copy)],
                             capture_output=True, text=True, timeout=120)
    assert refused.returncode == 1 and "broken.json" in refused.stderr
    assert not (results_copy / "index.html").exists()
    stale = subprocess.run(cli + ["schema", "--check", "--out", str(results_copy / "none.json")],
                           capture_output=True, text=True, timeout=120)
    assert stale.returncode == 1


def test_committed_leaderboard_is_built_from_the_committed_results():
    folder = leaderboard.leaderboard_folder()
    results = sorted((folder / "results").glob("*.json"))
    if not results:
        pytest.skip("no committed results yet")
    files = build_files(folder / "results")
    for name, text in files.items():
        assert (folder / name).read_text(encoding="utf-8") == text, "run `marinetraffic leaderboard build`"
    count, problems = check(folder / "results")
    assert count == len(results) and problems == []
