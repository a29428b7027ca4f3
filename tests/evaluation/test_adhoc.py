"""Ad-hoc evaluations (issue 14): ``evaluate --scenario FILE_OR_ID [--seeds]`` and suites of scenario files
(``split: adhoc``) give adhoc results that ``leaderboard check`` validates (scenario file hashes included) and
``leaderboard build`` never publishes; random files are drawn on every seed to be played before the first episode,
and ``scenario validate`` samples 50 seeds beyond a random file's eval_seeds."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from marinetraffic.cli import main
from marinetraffic.evaluation import adhoc, leaderboard, runner
from marinetraffic.evaluation.results import ResultError, load_result, parse_result
from marinetraffic.evaluation.suites import PUBLIC_SEED_BASE, SuiteError, load_suite

ROOT = Path(__file__).resolve().parents[2]
LIBRARY_CROSSING = ROOT / "scenarios" / "training" / "crossing-random-v1.yaml"
EXAMPLE = ROOT / "examples" / "my-scenario-v1.yaml"


TINY_PUBLIC = """\
name: tiny-v1
split: public
description: two short episodes
thumbnails: [static-line-1-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0]}
  - {scenario: dynamic-2-v1, seeds: [0]}
"""


def _own_crossing(folder: Path, scenario_id: str = "my-crossing-v1", near: float = 14, far: float = 22) -> Path:
    """A copy of the library's random crossing under another id; ``near`` < 1 L lets some draws overlap."""
    text = LIBRARY_CROSSING.read_text().replace("id: crossing-random-v1", f"id: {scenario_id}")
    text = text.replace("uniform: [14, 22]", f"uniform: [{near}, {far}]")
    path = folder / f"{scenario_id}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _overlapping(folder: Path) -> Path:
    # starts 0.05-4 L apart: seeds 22 and 28 of 0-30 draw the target on top of the own ship (measured)
    return _own_crossing(folder, "overlap-random-v1", near=0.05, far=4)


def _evaluate(*args) -> int:
    return main(["evaluate", *args, "--backend", "serial", "--no-progress"])


# ---- seeds --------------------------------------------------------------------------------------------------------

def test_seeds_take_ranges_lists_and_single_seeds():
    assert adhoc.parse_seeds("0-4") == (0, 1, 2, 3, 4)
    assert adhoc.parse_seeds("0,3,7") == (0, 3, 7)
    assert adhoc.parse_seeds("5") == (5,)
    assert adhoc.parse_seeds("0-2,10") == (0, 1, 2, 10)


@pytest.mark.parametrize("text, message", [
    ("9-3", "ends before it starts"), ("a", "expects a range like 0-99"), ("-1", "expects a range like 0-99"),
    ("1,1", "given twice"), ("0-200000", "more than 100000"), ("", "expects a range"),
    (str(2 ** 62), "below 2**62"),
])
def test_bad_seeds_are_refused_with_the_reason(text, message):
    with pytest.raises(ValueError) as info:
        adhoc.parse_seeds(text)
    assert message in str(info.value)


# ---- the direct form ----------------------------------------------------------------------------------------------

def test_direct_form_writes_an_adhoc_result_that_check_accepts_and_build_leaves_out(tmp_path, monkeypatch, capsys):
    board = tmp_path / "board"
    scenario = _own_crossing(tmp_path / "mine")
    monkeypatch.chdir(tmp_path)
    assert _evaluate("--policy", "los-pid", "--scenario", str(scenario), "--seeds", "0-2") == 0, \
        capsys.readouterr().err
    out = tmp_path / "los-pid.my-crossing-v1.json"  # the default name: <policy>.<scenario-id>.json, here
    result = load_result(out)
    assert (result.suite.name, result.suite.split, result.suite.version) == ("adhoc", "adhoc", 1)
    assert [(e.scenario_id, e.seed) for e in result.episodes] == [("my-crossing-v1", s) for s in (0, 1, 2)]
    info = result.scenarios["my-crossing-v1"]
    assert info.file == "mine/my-crossing-v1.yaml"  # relative to the result's folder
    from marinetraffic import scenario as scenario_module
    assert info.content_hash == scenario_module.load(scenario).content_hash
    assert info.family == "custom" and len(result.thumbnails) == 1

    # on a board beside a public result (of a two-episode public suite: its compact records replay in no time)
    # check accepts both, build shows the public one only
    (tmp_path / "suites").mkdir()
    (tmp_path / "suites" / "tiny-v1.yaml").write_text(TINY_PUBLIC)
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: tmp_path / "suites")
    runner.evaluate("los-pid", tmp_path / "suites" / "tiny-v1.yaml", out=board / "results" / "los-pid.tiny-v1.json",
                    backend="serial")
    before = leaderboard.build_files(board / "results")
    shutil.copy(out, board / "results")
    shutil.copytree(tmp_path / "mine", board / "results" / "mine")  # the scenario travels with the result
    assert leaderboard.check(board / "results") == (2, [])
    assert leaderboard.build_files(board / "results") == before
    assert "my-crossing-v1" not in "".join(before.values())

    # the file changed since: check says so; the file gone: nothing to compare, the rest is still checked
    edited = board / "results" / "mine" / "my-crossing-v1.yaml"
    edited.write_text(edited.read_text().replace("description: \"", "description: \"Edited. "))
    _, problems = leaderboard.check(board / "results", policy_replays=0)  # about the file, not the policy
    assert len(problems) == 1 and problems[0].startswith("los-pid.my-crossing-v1.json: scenario my-crossing-v1 "
                                                         "changed since this result was computed")
    assert "mine/my-crossing-v1.yaml's now" in problems[0]
    edited.unlink()
    assert leaderboard.check(board / "results", policy_replays=0) == (2, [])


def test_direct_form_on_a_library_id_and_its_checks(tmp_path, capsys):
    results = tmp_path / "results"
    out = results / "hold-rudder.head-on-v1.json"
    assert _evaluate("--policy", "hold-rudder", "--scenario", "head-on-v1", "--out", str(out)) == 0, \
        capsys.readouterr().err
    data = json.loads(out.read_text())
    assert data["scenarios"]["head-on-v1"] == {"family": "colregs",
                                               "content_hash": data["scenarios"]["head-on-v1"]["content_hash"]}
    assert [e["seed"] for e in data["episodes"]] == [0]  # a fixed file without eval_seeds: seed 0
    assert leaderboard.check(results) == (1, [])
    # misnamed, doctored, or a scenario hash the library does not have: refused with the reason
    out.rename(results / "hold-rudder.adhoc.json")
    _, problems = leaderboard.check(results)
    assert problems == ["hold-rudder.adhoc.json: should be named hold-rudder.head-on-v1.json (an adhoc result: "
                        "policy.scenario.json)"]
    (results / "hold-rudder.adhoc.json").rename(out)
    data["scenarios"]["head-on-v1"]["content_hash"] = "1" * 64
    for row in data["rows"]:
        row["scenario_hash"] = "1" * 64
    out.write_text(json.dumps(data))
    _, problems = leaderboard.check(results)
    assert problems == [f"{out.name}: scenario head-on-v1 changed since this result was computed (content hash "
                        f"111111111111, the library's now {problems[0].split('now ')[1]}"]


def test_a_result_that_is_not_adhoc_may_not_look_like_one():
    data = json.loads((ROOT / "leaderboard" / "results" / "los-pid.public-v3.json").read_text())
    first = sorted(data["scenarios"])[0]
    data["scenarios"][first]["file"] = "x.yaml"
    with pytest.raises(ResultError, match="only an adhoc result is named 'adhoc' or plays scenario files"):
        parse_result(json.dumps(data))
    data["scenarios"][first].pop("file")
    data["suite"]["split"] = "adhoc"
    assert parse_result(json.dumps(data)).suite.split == "adhoc"  # an adhoc result of a named suite is fine
    data["suite"]["split"] = "elsewhere"
    with pytest.raises(ResultError, match="suite.split"):
        parse_result(json.dumps(data))


# The committed board's full check is test_leaderboard.py's test_committed_leaderboard_is_built_from_the_committed_
# results (one full check of it per test run: it replays every public episode, about 40 CPU s).


@pytest.mark.parametrize("args, message", [
    (["--scenario", "head-on-v1", "--suite", "public-v2"], "not allowed with argument"),
    ([], "one of the arguments --suite --scenario is required"),
    (["--suite", "public-v2"], "--out FILE.json is required with --suite"),
    (["--suite", "public-v2", "--out", "x.json", "--seeds", "0-3"], "--seeds goes with --scenario"),
    (["--scenario", "head-on-v1", "--seeds", "3-1"], "the range 3-1 ends before it starts"),
    (["--scenario", "haed-on-v1"], "no scenario 'haed-on-v1' in the library; did you mean 'head-on-v1'"),
    (["--scenario", "nowhere/mine-v1.yaml"], "cannot read the file"),
    (["--scenario", "head-on-v1", "--out", "x.csv"], "--out must end in .json"),
    (["--scenario", "head-on-v1", "--policy-option", "nope=1"], "nope"),
])
def test_cli_usage_errors_exit_2_with_the_reason(args, message, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    try:
        code = _evaluate("--policy", "hold-rudder", *args)
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and "marinetraffic evaluate: error:" in err and message in err, err
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_the_seeds_to_play_are_drawn_before_the_first_episode(tmp_path, monkeypatch, capsys):
    scenario = _overlapping(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert _evaluate("--policy", "hold-rudder", "--scenario", str(scenario), "--seeds", "20-30") == 2
    err = capsys.readouterr().err
    assert "2 of 11 seed(s) cannot be drawn (a reset with one of them raises): 22, 28" in err
    assert "seed 22: " in err and "vessels[1].position: the start of 'target' overlaps the start of 'own'" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [scenario.name]
    assert _evaluate("--policy", "hold-rudder", "--scenario", str(scenario), "--seeds", "0-5") == 0


# ---- suites of scenario files -------------------------------------------------------------------------------------

def _suite(folder: Path, body: str, name: str = "mine.yaml") -> Path:
    path = folder / name
    path.write_text(body)
    return path


def test_an_adhoc_suite_plays_files_relative_to_it_and_library_ids(tmp_path):
    _own_crossing(tmp_path / "suite" / "files")
    path = _suite(tmp_path / "suite", "name: my-crossings-v1\nsplit: adhoc\ndescription: mine\n"
                                      "thumbnails: [my-crossing-v1]\nentries:\n"
                                      "  - {scenario: files/my-crossing-v1.yaml, count: 2}\n"
                                      "  - {scenario: head-on-v1, seeds: [0]}\n")
    suite = load_suite(path)  # its name is not its file's: fine for an adhoc suite
    assert (suite.name, suite.split) == ("my-crossings-v1", "adhoc")
    assert [(e.scenario_id, e.seed) for e in suite.episodes()] == [
        ("my-crossing-v1", PUBLIC_SEED_BASE), ("my-crossing-v1", PUBLIC_SEED_BASE + 1), ("head-on-v1", 0)]
    assert suite.episodes()[0].scenario_file == str((tmp_path / "suite" / "files" / "my-crossing-v1.yaml").resolve())
    results = tmp_path / "results"
    out = results / "hold-rudder.my-crossings-v1.json"
    result = runner.evaluate("hold-rudder", path, out=out, backend="serial")
    assert result.suite.split == "adhoc" and result.scenarios["my-crossing-v1"].file == \
        "../suite/files/my-crossing-v1.yaml" and result.scenarios["head-on-v1"].file is None
    assert [t.scenario_id for t in result.thumbnails] == ["my-crossing-v1"]
    assert leaderboard.check(results) == (1, [])
    assert leaderboard.build_files(results)["README.md"].count("hold-rudder") == 0
    out.rename(results / "hold-rudder.mine.json")
    _, problems = leaderboard.check(results)
    assert problems == ["hold-rudder.mine.json: should be named hold-rudder.my-crossings-v1.json (an adhoc result: "
                        "policy.suite.json)"]


@pytest.mark.parametrize("body, message", [
    ("name: mine-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: files/my-crossing-v1.yaml, count: 1}\n",
     "mine.yaml:5:6: entries[0].scenario: 'files/my-crossing-v1.yaml' is a scenario file: a suite of scenario files "
     "is ad hoc (its results never go on the leaderboard): write 'split: adhoc'"),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: files/nope-v1.yaml, seeds: [0]}\n",
     "cannot read the file"),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: files/my-crossing-v1.yaml, seeds: [0]}\n"
     "  - {scenario: crossing-random-v1, seeds: [0]}\n  - {scenario: ./files/my-crossing-v1.yaml, seeds: [1]}\n",
     "mine.yaml:7:6: entries[2].scenario: scenario id 'my-crossing-v1' is also played by entries[0]"),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: files/fixed-v1.yaml, count: 3}\n",
     "has no randomness"),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: files/overlap-random-v1.yaml, "
     "seeds: [20, 21, 22]}\n", "entries[0].scenario: " ),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: head-on-v1, variants: 2}\n",
     "salted variants are for held-out suites; a adhoc suite"),
    ("name: mine-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: files/broken-v1.yaml, seeds: [0]}\n",
     "broken-v1.yaml:3:1: id: "),
])
def test_adhoc_suite_errors_name_the_file_line_and_reason(tmp_path, body, message):
    files = tmp_path / "files"
    _own_crossing(files)
    _overlapping(files)
    (files / "fixed-v1.yaml").write_text((ROOT / "scenarios" / "colregs" / "head-on-v1.yaml").read_text()
                                         .replace("id: head-on-v1", "id: fixed-v1"))
    (files / "broken-v1.yaml").write_text("format_version: 1\ndescription: x\nid: Broken\n")
    with pytest.raises(SuiteError) as info:
        load_suite(_suite(tmp_path, body))
    assert message in str(info.value), str(info.value)
    if "overlap" in body:
        assert "1 of 3 seed(s) cannot be drawn (a reset with one of them raises): 22" in str(info.value)


def test_library_suites_stay_public_or_heldout_and_named_as_their_file(tmp_path, monkeypatch):
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: tmp_path)
    path = _suite(tmp_path, "name: lib-v1\nsplit: adhoc\ndescription: x\nentries:\n  - {scenario: head-on-v1, "
                            "seeds: [0]}\n", "lib-v1.yaml")
    with pytest.raises(SuiteError, match="a library suite is 'public' or 'heldout'"):
        load_suite(path)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    path = _suite(elsewhere, "name: other-v1\nsplit: public\ndescription: x\nentries:\n"
                             "  - {scenario: head-on-v1, seeds: [0]}\n", "mine-v1.yaml")
    with pytest.raises(SuiteError, match="must match the file name"):  # a public suite may become a library one
        load_suite(path)


# ---- scenario validate --------------------------------------------------------------------------------------------

def test_validate_draws_more_seeds_and_names_those_that_fail(tmp_path, capsys):
    from marinetraffic.cli import scenario as scenario_cli

    assert scenario_cli.PUBLIC_FIRST_SEED == PUBLIC_SEED_BASE
    assert scenario_cli.sample_seeds(4) == [0, 1, PUBLIC_SEED_BASE, PUBLIC_SEED_BASE + 1]
    bad = _overlapping(tmp_path)
    good = _own_crossing(tmp_path)
    assert main(["scenario", "validate", str(bad), str(good), str(EXAMPLE)]) == 1
    captured = capsys.readouterr()
    assert f"{bad}: 1 of 50 seed(s) cannot be drawn (a reset with one of them raises): 22\n  seed 22: " in captured.err
    assert "1 of 3 file(s) invalid" in captured.err
    assert f"ok  {good}  (my-crossing-v1, random, 50 more seeds drawn" in captured.out
    assert f"ok  {EXAMPLE}  (my-scenario-v1, random, 47 more seeds drawn" in captured.out  # 0-2 are its eval_seeds
    assert main(["scenario", "validate", str(bad), "--samples", "0"]) == 0
    assert main(["scenario", "validate", str(bad), "--samples", "-1"]) == 2
    assert "--samples must be 0 or more" in capsys.readouterr().err
