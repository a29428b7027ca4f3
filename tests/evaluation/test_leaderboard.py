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
from real_board import evaluate_board, suite_text

MINI = suite_text("mini-v1", ("dynamic-2-v1", "paper-static-v1"))


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """A results folder with three policies on a small suite (the suite lives in the folder above)."""
    return evaluate_board(tmp_path_factory.mktemp("board"), "mini-v1", ("random", "los-pid", "hold-rudder"),
                          thumbnails=("dynamic-2-v1", "paper-static-v1"), records=True)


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
    written = build(board, tmp_path / "out", verify=False)  # results of a test suite: rendering only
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
    count, problems = check(results_copy, policy_replays=0)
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
    _, problems = check(results_copy, policy_replays=0)
    text = "\n".join(problems)
    assert text.count("suite mini-v1 changed since this result was computed") == 3
    assert "random.mini-v1.json: its aggregate does not follow from its rows" in text
    assert "los-pid.mini-v1.json: scored with score version 0" in text
    assert "hold.json: should be named hold-rudder.mini-v1.json" in text


def test_cli_check_exit_codes(results_copy, board):
    cli = [sys.executable, "-m", "marinetraffic.cli", "leaderboard"]
    (results_copy / "broken.json").write_text("{")
    done = subprocess.run(cli + ["check", "--results", str(results_copy), "--replay", "0"], capture_output=True, text=True,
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
    """The one full check of the committed board in the test suite (every public episode replayed from its compact
    records, the default policy replays): the other tests check small boards of their own."""
    folder = leaderboard.leaderboard_folder()
    results = sorted((folder / "results").glob("*.json"))
    if not results:
        pytest.skip("no committed results yet")
    files = build_files(folder / "results")
    for name, text in files.items():
        assert (folder / name).read_text(encoding="utf-8") == text, "run `marinetraffic leaderboard build`"
    count, problems = check(folder / "results")
    assert count == len(results) and problems == []


# ---- format 2: fingerprints and held-out results (aggregates only) -------------------------------------------

HELD = """\
name: mini-held-v1
split: heldout
description: salted variants and a salted random episode
entries:
  - {scenario: static-line-1-v1, variants: 1}
  - {scenario: dynamic-2-v1, variants: 1}
  - {scenario: paper-static-v1, count: 2}
"""
TEST_SALT = "a-salt-made-up-for-the-tests"


@pytest.fixture(scope="module")
def held_board(board, tmp_path_factory):
    """The public board and held-out results of two policies; both suites in the folder above."""
    root = tmp_path_factory.mktemp("held")
    (root / "mini-v1.yaml").write_text(MINI)
    (root / "mini-held-v1.yaml").write_text(HELD)
    folder = root / "results"
    shutil.copytree(board, folder)
    for policy in ("random", "los-pid"):
        runner.evaluate(policy, root / "mini-held-v1.yaml", out=folder / f"{policy}.mini-held-v1.json",
                        backend="serial", salt=TEST_SALT)
    return folder


@pytest.fixture
def held_copy(held_board, tmp_path, monkeypatch):
    folder = tmp_path / "results"
    shutil.copytree(held_board, folder)
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: held_board.parent)
    return folder


def test_check_passes_on_heldout_results_and_build_shows_them(held_copy):
    count, problems = check(held_copy)
    assert count == 5 and problems == []
    made, suites = leaderboard.entries(leaderboard.load_results(held_copy)[0])
    assert suites == {"public": "mini-v1", "heldout": "mini-held-v1"}
    by_name = {e.policy: e for e in made}
    held = json.loads((held_copy / "los-pid.mini-held-v1.json").read_text())
    assert by_name["los-pid"].heldout.score[0] == held["aggregate"]["score"]["mean"]
    assert by_name["los-pid"].heldout.episodes == 4 and by_name["random"].heldout.delta is None
    files = build_files(held_copy)
    assert leaderboard.fmt_interval(by_name["los-pid"].heldout.score) in files["README.md"]


def test_check_names_every_file_whose_fingerprint_differs(held_copy):
    for name in ("random.mini-v1.json", "los-pid.mini-held-v1.json"):
        _edit(held_copy / name, lambda d: d.update(behaviour_fingerprint="0" * 64))
    _, problems = check(held_copy, policy_replays=0)
    assert sorted(problems) == sorted(
        f"{name}: behaviour fingerprint 000000000000 differs from this code's {problems[0].split('code')[1][3:15]}: "
        "the simulation changed since the result was computed; re-evaluate"
        for name in ("random.mini-v1.json", "los-pid.mini-held-v1.json"))


def test_check_recomputes_the_fingerprint(held_copy, monkeypatch):
    from marinetraffic.evaluation import golden

    # the code that runs now plays the golden rollouts differently: every result was computed before that change
    golden.behaviour_fingerprint.cache_clear()
    monkeypatch.setattr(golden, "fingerprint", lambda: "f" * 64)
    try:
        _, problems = check(held_copy, policy_replays=0)
    finally:
        golden.behaviour_fingerprint.cache_clear()
    assert len(problems) == 5 and all("differs from this code's ffffffffffff" in p for p in problems)
    assert sorted(p.split(":")[0] for p in problems) == sorted(p.name for p in held_copy.glob("*.json"))


def test_check_verifies_heldout_versions_counts_scenarios_and_suite(held_copy, tmp_path, monkeypatch):
    _edit(held_copy / "los-pid.mini-held-v1.json", lambda d: d["aggregate"]["counts"].update(episodes=3))
    _edit(held_copy / "random.mini-held-v1.json", lambda d: (d.update(metrics_version="0"),
                                                             d["scenarios"].pop("dynamic-2-v1")))
    _, problems = check(held_copy, policy_replays=0)
    text = "\n".join(problems)
    assert "los-pid.mini-held-v1.json: its aggregate counts 3 episodes; suite mini-held-v1 has 4" in text
    assert "random.mini-held-v1.json: metrics version 0" in text
    assert "random.mini-held-v1.json: its scenarios are not those of suite mini-held-v1" in text
    _edit(held_copy / "random.mini-held-v1.json", lambda d: d["suite"].update(salt_sha256="a" * 64))
    _, problems = check(held_copy, policy_replays=0)
    assert ("random.mini-held-v1.json: evaluated with another salt than los-pid.mini-held-v1.json (salt sha256 "
            "aaaaaaaaaaaa, not ") in "\n".join(problems)
    suites = tmp_path / "suites"
    suites.mkdir()
    (suites / "mini-v1.yaml").write_text(MINI)
    (suites / "mini-held-v1.yaml").write_text(HELD.replace("count: 2", "count: 3"))
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: suites)
    _, problems = check(held_copy, policy_replays=0)
    assert sum("suite mini-held-v1 changed since this result was computed" in p for p in problems) == 2


def test_check_refuses_format_1_results_with_the_advice_to_re_evaluate(held_copy):
    _edit(held_copy / "random.mini-v1.json", lambda d: (d.update(format_version=1), d.pop("behaviour_fingerprint")))
    count, problems = check(held_copy, policy_replays=0)
    assert count == 5 and len(problems) == 1
    assert problems[0].startswith(str(held_copy / "random.mini-v1.json")) and problems[0].endswith("re-evaluate the policy")


def test_build_refuses_and_writes_nothing_when_check_fails(tmp_path):
    # a result of a suite that is not in the library fails `check`, so `build` (which verifies first) writes nothing
    board = tmp_path / "board"
    (board / "results").mkdir(parents=True)
    suite = tmp_path / "mini-v1.yaml"
    suite.write_text(MINI)
    runner.evaluate("hold-rudder", suite, out=board / "results" / "hold-rudder.mini-v1.json", backend="serial")
    with pytest.raises(leaderboard.LeaderboardError, match="no suite 'mini-v1'"):
        leaderboard.build(folder=board)
    assert sorted(p.name for p in board.iterdir()) == ["results"]


def test_check_of_a_missing_or_empty_folder_fails(tmp_path):
    count, problems = check(tmp_path / "nowhere")
    assert count == 0 and "no such folder" in problems[0]
    (tmp_path / "empty").mkdir()
    count, problems = check(tmp_path / "empty")
    assert count == 0 and "no result files" in problems[0]


def test_the_cli_works_on_dot_leaderboard_or_dir_never_the_package(tmp_path):
    cli = [sys.executable, "-m", "marinetraffic.cli", "leaderboard"]
    done = subprocess.run(cli + ["check"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and done.stderr.startswith("leaderboard/results: no such folder")
    done = subprocess.run(cli + ["build", "--dir", "board"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1 and "board/results: no such folder" in done.stderr
    assert not (tmp_path / "board").exists()
