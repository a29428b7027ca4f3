"""Suites and the evaluation runner: schema errors with positions, salted held-out seeds, backend equivalence
(serial, 2 worker processes, Ray), resume after an interruption, checkpoints of another run, audit records, the
evaluate CLI (including Ctrl-C)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from marinetraffic.evaluation import metrics, runner
from marinetraffic.evaluation.record import EpisodeRecord
from marinetraffic.evaluation.results import load_result
from marinetraffic.evaluation.suites import (HELDOUT_SEED_BASE, PUBLIC_SEED_BASE, TRAINING_SEED_FLOOR, SuiteError,
                                             heldout_seed, load_suite, salt_digest)

TINY = """\
name: tiny-v1
split: public
description: a few short episodes for tests
thumbnails: [static-line-1-v1, paper-static-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0, 1]}
  - {scenario: dynamic-2-v1, seeds: [3]}
  - {scenario: paper-static-v1, count: 2}
"""


@pytest.fixture
def tiny_suite(tmp_path):
    path = tmp_path / "tiny-v1.yaml"
    path.write_text(TINY)
    return load_suite(path)


def _write_suite(tmp_path, text, name="bad-v1"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(textwrap.dedent(text))
    return path


# ---- suites -------------------------------------------------------------------------------------------------------

def test_built_in_suites_load_and_public_seeds_are_disjoint_from_training():
    public = load_suite("public-v1")
    assert public.split == "public" and public.version == 1
    episodes = public.episodes()
    ids = {e.scenario_id for e in episodes}
    from marinetraffic import scenario

    library = {s.id: s for s in scenario.library()}
    # every library scenario outside training is in the public suite, and the training distributions too; the weather
    # scenarios and the v2 versions came after public-v1 was frozen (a suite never changes: they are in public-v2)
    after_v1 = {"crossing-beam-wind-v1", "head-on-head-seas-v1", "square-wind-current-v1", "being-overtaken-v2",
                "overtaking-v2", "narrow-channel-v2", "crossing-random-v2", "multi-crossing-v2",
                "crossing-random-weather-v1"} | AFTER_PUBLIC_V2
    assert after_v1 <= set(library)
    assert {i for i, s in library.items() if s.family == "weather"} <= after_v1
    assert {i for i, s in library.items() if s.family != "training"} - after_v1 <= ids
    assert not after_v1 & ids
    assert {i for i, s in library.items() if s.family == "training"} - after_v1 <= ids
    random_seeds = [e.seed for e in episodes if library[e.scenario_id].is_random]
    assert random_seeds and min(random_seeds) >= PUBLIC_SEED_BASE and max(random_seeds) < TRAINING_SEED_FLOOR
    assert len({e.key for e in episodes}) == len(episodes)
    heldout = load_suite("heldout-v2")
    assert heldout.split == "heldout"
    with pytest.raises(SuiteError, match="salt"):
        heldout.episodes()


AFTER_PUBLIC_V2 = {"head-on-v2", "crossing-stand-on-v2", "being-overtaken-v3", "head-on-head-seas-v2",
                   "narrow-channel-v3", "square-wind-current-v2", "channel-bend-v1", "harbour-entrance-v1",
                   "island-crossing-v1", "encounter-dynamic-v1", "encounters-random-v1", "head-on-random-v1",
                   "crossing-give-way-random-v1", "crossing-stand-on-random-v1", "overtaking-random-v1",
                   "being-overtaken-random-v1"}
"""The format-2 successors and new scenarios of issues 11 and 13, which came after public-v2 was frozen (a suite
never changes)."""


def test_public_v2_is_public_v1_with_the_newest_versions_and_the_weather():
    from marinetraffic import scenario

    # The library as public-v2 was frozen on: without the scenarios that came after it.
    library = {s.id: s for s in scenario.library() if s.id not in AFTER_PUBLIC_V2}
    newest = {}
    for sid in library:
        name, version = sid.rsplit("-v", 1)
        if int(version) > newest.get(name, 0):
            newest[name] = int(version)
    v1, v2 = load_suite("public-v1"), load_suite("public-v2")
    assert v2.split == "public" and v2.version == 2
    ids_v1 = {e.scenario_id for e in v1.episodes()}
    ids_v2 = {e.scenario_id for e in v2.episodes()}
    # exactly the newest version of every scenario in public-v1, plus the weather family (the training family in
    # random weather, crossing-random-weather-v1, came with it and waits for a later suite: issue 12 asked for this
    # composition)
    same_name = {f"{sid.rsplit('-v', 1)[0]}-v{newest[sid.rsplit('-v', 1)[0]]}" for sid in ids_v1}
    weather = {i for i, s in library.items() if s.family == "weather"}
    assert len(weather) == 3
    assert ids_v2 == same_name | weather
    assert {"being-overtaken-v2", "overtaking-v2", "narrow-channel-v2", "crossing-random-v2",
            "multi-crossing-v2"} <= ids_v2
    for sid in ids_v2:  # no superseded version
        name, version = sid.rsplit("-v", 1)
        assert int(version) == newest[name], sid
    # the random entries keep public-v1's counts and the public seed range
    counts_v1 = {e.scenario_id.rsplit("-v", 1)[0]: 0 for e in v1.episodes()}
    for e in v1.episodes():
        counts_v1[e.scenario_id.rsplit("-v", 1)[0]] += 1
    for e in v2.episodes():
        if library[e.scenario_id].is_random:
            assert PUBLIC_SEED_BASE <= e.seed < TRAINING_SEED_FLOOR
    for name, count in counts_v1.items():
        assert sum(e.scenario_id.rsplit("-v", 1)[0] == name for e in v2.episodes()) == count, name
    assert len({e.key for e in v2.episodes()}) == len(v2.episodes())


def test_public_v3_holds_the_newest_version_of_every_scenario_and_heldout_v3_mirrors_it():
    from marinetraffic import scenario

    library = {s.id: s for s in scenario.library()}
    newest = {}
    for sid in library:
        name, version = sid.rsplit("-v", 1)
        newest[name] = max(newest.get(name, 0), int(version))
    v3 = load_suite("public-v3")
    ids = {e.scenario_id for e in v3.episodes()}
    fixed_or_family = {i for i, s in library.items() if s.family != "training"}
    # every non-training scenario in its newest version, none superseded
    assert {f"{n}-v{v}" for n, v in newest.items() if f"{n}-v{v}" in fixed_or_family} == ids & fixed_or_family
    for sid in ids:
        name, version = sid.rsplit("-v", 1)
        assert int(version) == newest[name], sid
    # the training distributions: the paper's, the crossings and the encounter-rich ones of issue 13
    assert {"paper-static-v1", "paper-dynamic-v1", "crossing-random-v2", "multi-crossing-v2",
            "encounter-dynamic-v1", "encounters-random-v1"} == ids - fixed_or_family
    assert {"island-crossing-v1", "channel-bend-v1", "harbour-entrance-v1", "head-on-v2"} <= ids
    for e in v3.episodes():
        if library[e.scenario_id].is_random:
            assert PUBLIC_SEED_BASE <= e.seed < TRAINING_SEED_FLOOR
    heldout = load_suite("heldout-v3")
    assert heldout.split == "heldout"
    mirrored = heldout.episodes("a salt for the test")
    assert sorted(e.scenario_id for e in mirrored) == sorted(e.scenario_id for e in v3.episodes())
    assert not {e.seed for e in mirrored} & {e.seed for e in v3.episodes()}


def test_heldout_seeds_come_from_the_salt_only():
    suite = load_suite("heldout-v2")
    a = suite.episodes("salt-a")
    assert a == suite.episodes("salt-a")  # deterministic
    b = suite.episodes("salt-b")
    assert [e.scenario_id for e in a] == [e.scenario_id for e in b]
    assert not {e.seed for e in a} & {e.seed for e in b}
    public_seeds = {e.seed for e in load_suite("public-v1").episodes()}
    for e in a:
        assert HELDOUT_SEED_BASE <= e.seed < TRAINING_SEED_FLOOR and e.seed not in public_seeds
    assert heldout_seed("s", "heldout-v2", "paper-static-v1", 0) != heldout_seed("s", "heldout-v2",
                                                                                "paper-static-v1", 1)
    digest = salt_digest("salt-a")
    assert len(digest) == 64 and "salt-a" not in digest and digest != salt_digest("salt-b")
    with pytest.raises(SuiteError, match="public"):
        load_suite("public-v1").episodes("salt-a")


@pytest.mark.parametrize("body, where, message", [
    ("name: bad-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1, seed: [0]}\n",
     ":5:", "unknown key 'seed'; did you mean 'seeds'?"),
    ("name: bad-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1, count: 3}\n",
     ":5:", "has no randomness"),
    ("name: bad-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1, seeds: [0]}\n"
     "  - {scenario: haed-on-v1, seeds: [0]}\n", ":6:", "did you mean head-on-v1"),
    ("name: bad-v1\nsplit: heldout\ndescription: x\nentries:\n  - {scenario: paper-static-v1, seeds: [1]}\n",
     ":5:", "publishes no seeds"),
    ("name: bad-v1\nsplit: secret\ndescription: x\nentries:\n  - {scenario: head-on-v1, seeds: [0]}\n",
     ":2:", "'public', 'heldout' or 'adhoc'"),
    ("name: other-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1, seeds: [0]}\n",
     ":1:", "must match the file name"),
    ("name: bad-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1, seeds: [0, 0]}\n",
     ":5:", "duplicate seeds"),
    ("name: bad-v1\nsplit: public\ndescription: x\nentries:\n  - {scenario: head-on-v1}\n",
     ":5:", "one of 'seeds: [...]', 'count: N' or 'variants: N'"),
    ("name: bad-v1\nsplit: public\ndescription: x\nthumbnails: [square-v1]\nentries:\n"
     "  - {scenario: head-on-v1, seeds: [0]}\n", ":4:", "not in the suite"),
    ("name: bad-v1\nsplit: public\ndescription: x\nentries: [\n", ":", "invalid YAML"),
])
def test_suite_errors_name_file_line_and_reason(tmp_path, body, where, message):
    path = _write_suite(tmp_path, body)
    with pytest.raises(SuiteError) as info:
        load_suite(path)
    text = str(info.value)
    assert "bad-v1.yaml" + where in text, text
    assert message in text, text


def test_unknown_suite_name_suggests():
    with pytest.raises(SuiteError, match="did you mean public-v3"):
        load_suite("public-v4")


# ---- the runner ---------------------------------------------------------------------------------------------------

def _same(a, b):
    assert a.row_dicts() == b.row_dicts()
    assert a.aggregate == b.aggregate
    assert [t.model_dump() for t in a.thumbnails] == [t.model_dump() for t in b.thumbnails]


def test_serial_and_two_processes_give_the_same_rows(tiny_suite, tmp_path):
    # the random policy: a stochastic policy shows whether every episode really depends on its seed only
    serial = runner.evaluate("random", tiny_suite, out=tmp_path / "s.json", backend="serial")
    process = runner.evaluate("random", tiny_suite, out=tmp_path / "p.json", backend="process", workers=2)
    _same(serial, process)
    assert load_result(tmp_path / "p.json").row_dicts() == serial.row_dicts()
    # rows in suite order, one per agent, seeds as listed, and the stochastic policy differs across seeds
    assert [(r["scenario_id"], r["seed"]) for r in serial.row_dicts()] == \
        [(e.scenario_id, e.seed) for e in tiny_suite.episodes()]
    lines = [r for r in serial.row_dicts() if r["scenario_id"] == "static-line-1-v1"]
    assert lines[0]["rudder_effort"] != lines[1]["rudder_effort"]
    assert [t.scenario_id for t in serial.thumbnails] == ["static-line-1-v1", "paper-static-v1"]
    assert serial.thumbnails[1].seed == PUBLIC_SEED_BASE
    assert serial.suite.salt_sha256 is None and serial.run.backend == "serial"
    assert serial.scenarios["dynamic-2-v1"].family == "paper"


@pytest.mark.slow  # starting a local Ray cluster takes 10-40 s
def test_ray_backend_gives_the_same_rows(tiny_suite, tmp_path):
    ray = pytest.importorskip("ray")
    serial = runner.evaluate("random", tiny_suite, out=tmp_path / "s.json", backend="serial")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        remote = runner.evaluate("random", tiny_suite, out=tmp_path / "r.json", backend="ray", workers=2)
    finally:
        ray.shutdown()
    _same(serial, remote)


def test_resume_after_an_interruption_gives_the_same_file(tiny_suite, tmp_path, monkeypatch):
    whole = runner.evaluate("random", tiny_suite, out=tmp_path / "whole.json", backend="serial")
    out = tmp_path / "cut.json"

    def stop_after_two(outcome, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.evaluate("random", tiny_suite, out=out, backend="serial", progress=stop_after_two)
    assert not out.exists()
    partial = json.loads(runner.checkpoint_path(out).read_text())  # valid JSON, two episodes kept
    assert sorted(partial["done"]) == ["static-line-1-v1@0", "static-line-1-v1@1"]

    played = []
    real_play = runner.play
    monkeypatch.setattr(runner, "play", lambda task: played.append(task.seed) or real_play(task))
    resumed = runner.evaluate("random", tiny_suite, out=out, backend="serial", resume=True)
    assert played == [3, PUBLIC_SEED_BASE, PUBLIC_SEED_BASE + 1]  # the two done episodes were not replayed
    _same(whole, resumed)
    assert not runner.checkpoint_path(out).exists()
    # resuming a finished run plays nothing and rewrites the same rows
    played.clear()
    again = runner.evaluate("random", tiny_suite, out=out, backend="serial", resume=True)
    assert played == [] and again.row_dicts() == whole.row_dicts()


def test_a_checkpoint_of_another_run_is_refused(tiny_suite, tmp_path):
    out = tmp_path / "cut.json"

    def stop(outcome, done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.evaluate("random", tiny_suite, out=out, backend="serial", progress=stop)
    with pytest.raises(runner.RunnerError, match="another run.*policy"):
        runner.evaluate("hold-rudder", tiny_suite, out=out, backend="serial", resume=True)


def test_records_audit_every_row(tiny_suite, tmp_path):
    result = runner.evaluate("los-pid", tiny_suite, out=tmp_path / "r.json", backend="serial")
    records = runner.default_records_dir(tmp_path / "r.json")
    for episode in tiny_suite.episodes():
        record = EpisodeRecord.load(runner.record_path(records, episode.scenario_id, episode.seed))
        again = [r.to_dict() for r in metrics.evaluate_record(record)]
        rows = [r for r in result.row_dicts() if (r["scenario_id"], r["seed"]) == (episode.scenario_id,
                                                                                   episode.seed)]
        assert json.dumps(again, sort_keys=True) == json.dumps(rows, sort_keys=True)


def test_bad_backend_and_workers(tiny_suite, tmp_path):
    with pytest.raises(runner.RunnerError, match="backend"):
        runner.evaluate("random", tiny_suite, out=tmp_path / "x.json", backend="dask")
    with pytest.raises(runner.RunnerError, match="workers"):
        runner.evaluate("random", tiny_suite, out=tmp_path / "x.json", workers=0)


# ---- the CLI ------------------------------------------------------------------------------------------------------

def _cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "marinetraffic.cli", *args], capture_output=True, text=True,
                          timeout=300, **kwargs)


def test_cli_evaluate_writes_a_valid_result(tmp_path):
    suite = tmp_path / "tiny-v1.yaml"
    suite.write_text(TINY)
    out = tmp_path / "res" / "random.tiny-v1.json"
    done = _cli("evaluate", "--policy", "random", "--suite", str(suite), "--backend", "serial", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "score" in done.stdout and "5 episodes" in done.stdout
    assert "ep/s" in done.stderr or "ep]" in done.stderr or "5/5" in done.stderr  # the progress bar
    result = load_result(out)
    assert len(result.episodes) == 5 and (out.parent / "random.tiny-v1.records").is_dir()


def test_cli_evaluate_refuses_bad_input(tmp_path):
    out = tmp_path / "x.json"
    no_salt = _cli("evaluate", "--policy", "random", "--suite", "heldout-v2", "--out", str(out),
                   env={k: v for k, v in os.environ.items() if k != "MARINETRAFFIC_SALT"})
    assert no_salt.returncode == 2 and "salt" in no_salt.stderr
    unknown = _cli("evaluate", "--policy", "no-such-policy", "--suite", "public-v1", "--out", str(out))
    assert unknown.returncode == 2 and "unknown policy" in unknown.stderr
    assert not out.exists()


def test_cli_ctrl_c_leaves_a_valid_partial_file_and_resume_finishes(tmp_path):
    suite = tmp_path / "tiny-v1.yaml"
    suite.write_text(TINY)
    out = tmp_path / "cut.json"
    partial = runner.checkpoint_path(out)
    # A policy that sleeps at every decision: the run lasts seconds, so the interrupt always lands mid-run.
    args = [sys.executable, "-m", "marinetraffic.cli", "evaluate", "--policy", "slow_policy:make", "--suite",
            str(suite), "--backend", "serial", "--no-progress", "--out", str(out)]
    path = os.pathsep.join([str(Path(__file__).parent), os.environ.get("PYTHONPATH", "")])
    env = dict(os.environ, PYTHONPATH=path)
    # A background job (nohup, CI) inherits SIGINT ignored, and Python then never raises KeyboardInterrupt:
    # give the child the default disposition, as a terminal's foreground process has.
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if partial.exists() and json.loads(partial.read_text())["done"]:
            break
        time.sleep(0.02)
    if proc.poll() is not None:
        pytest.skip("the run finished before it could be interrupted")
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before the interrupt arrived")
    assert proc.returncode == 130, stderr
    assert "--resume" in stderr
    kept = json.loads(partial.read_text())  # a valid checkpoint
    assert 1 <= len(kept["done"]) < 5 and not out.exists()
    done = _cli(*args[3:], "--resume", env=env)
    assert done.returncode == 0, done.stderr
    assert len(load_result(out).episodes) == 5 and not partial.exists()


def test_cli_evaluate_takes_the_salt_from_the_environment(tmp_path):
    suite = tmp_path / "held-v1.yaml"
    suite.write_text("name: held-v1\nsplit: heldout\ndescription: one variant\nentries:\n"
                     "  - {scenario: static-line-1-v1, variants: 1}\n")
    out = tmp_path / "res" / "random.held-v1.json"
    env = {**os.environ, "MARINETRAFFIC_SALT": "made-up-test-salt"}
    done = _cli("evaluate", "--policy", "random", "--suite", str(suite), "--backend", "serial", "--no-progress",
                "--out", str(out), env=env)
    assert done.returncode == 0, done.stderr
    assert "1 episodes" in done.stdout and "aggregates only" in done.stdout
    result = load_result(out)
    assert result.suite.salt_sha256 == salt_digest("made-up-test-salt") and result.rows is None
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]  # no records, no checkpoint
    assert "made-up-test-salt" not in done.stdout + done.stderr + out.read_text()
def test_the_newest_built_in_suite_of_a_family():
    from marinetraffic.evaluation import leaderboard
    from marinetraffic.evaluation.suites import newest_suite

    assert newest_suite("public") == "public-v3"
    assert newest_suite("no-such-family") is None
    # the leaderboard's reproduce commands name the suites of its results, or the newest built-in ones
    assert "--suite public-v1 " in leaderboard._reproduce({"public": "public-v1"})
    assert "--suite public-v3 " in leaderboard._reproduce({})
