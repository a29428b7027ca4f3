"""Hostile runs of ``marinetraffic evaluate`` (issue 15 items 3, 6, 7, 8, 12): policies that raise, exit, die, hang
or return bad actions; output paths that cannot be written; two runs on one output; ``kill -9`` of the parent;
absurd worker counts.  Every failure is one clear line with the program's prefix, never a traceback."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from marinetraffic.evaluation import faults, outputs, runner, workers
from marinetraffic.evaluation.results import load_result
from marinetraffic.evaluation.suites import load_suite

HERE = Path(__file__).parent
PROG = "marinetraffic evaluate: error:"

TINY = """\
name: tiny-v1
split: public
description: a few short episodes for tests
thumbnails: [static-line-1-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0, 1]}
  - {scenario: dynamic-2-v1, seeds: [3]}
"""


@pytest.fixture
def suite_file(tmp_path):
    path = tmp_path / "tiny-v1.yaml"
    path.write_text(TINY)
    return path


def _env(**extra):
    path = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, **extra)


def _evaluate(*args, env=None):
    return subprocess.run([sys.executable, "-m", "marinetraffic.cli", "evaluate", "--no-progress", *args],
                          capture_output=True, text=True, timeout=600, env=env or _env())


def _no_traceback(done):
    assert "Traceback" not in done.stderr, done.stderr


# ---- policy faults (item 6) ---------------------------------------------------------------------------------------

FAULTS = [  # (factory, backend, what the message must say)
    ("raises", "serial", "scenario static-line-1-v1 seed 0 at step 3: it raised RuntimeError: the planner lost"),
    ("raises", "process", "scenario static-line-1-v1 seed 0 at step 3: it raised RuntimeError: the planner lost"),
    ("raises", "ray", "at step 3: it raised RuntimeError: the planner lost"),  # (used to be Ray's RayTaskError)
    ("exits", "serial", "at step 2: the policy called sys.exit(0)"),
    ("exits", "process", "at step 2: the policy called sys.exit(0)"),
    ("nan_action", "serial", "at step 1: its actions were refused"),
    ("forgets", "process", "at step 1: its actions were refused (an action for every live agent, from the action "
                           "space): no action for agent 'own'"),
    ("dies", "process", "a worker process died abruptly"),
]


@pytest.mark.parametrize("factory, backend, says", FAULTS)
def test_a_failing_policy_is_named_with_its_episode_and_exits_3(suite_file, tmp_path, factory, backend, says):
    if backend == "ray":
        pytest.importorskip("ray")
    out = tmp_path / "out" / "r.json"
    done = _evaluate("--policy", f"faulty_policies:{factory}", "--suite", str(suite_file), "--backend", backend,
                     "--workers", "2", "--out", str(out))
    _no_traceback(done)
    assert done.returncode == 3, done.stderr
    assert f"{PROG} policy faulty_policies:{factory} failed" in done.stderr and says in done.stderr, done.stderr
    assert not out.exists()
    assert runner.checkpoint_path(out).exists() and "--resume" in done.stderr  # resumable


def test_a_nan_action_says_what_the_action_space_wants(suite_file, tmp_path):
    done = _evaluate("--policy", "faulty_policies:nan_action", "--suite", str(suite_file), "--backend", "serial",
                     "--out", str(tmp_path / "r.json"))
    assert done.returncode == 3
    assert "nan" in done.stderr and "Discrete(5)" in done.stderr and "cannot convert" not in done.stderr


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_the_finished_episodes_are_kept_and_resume_needs_only_the_rest(suite_file, tmp_path, backend):
    # fails only on seed 3 (the third episode): the two others finish, on either backend
    out = tmp_path / "r.json"
    done = _evaluate("--policy", "faulty_policies:fails_on_seed", "--suite", str(suite_file), "--backend", backend,
                     "--workers", "2", "--out", str(out))
    assert done.returncode == 3, done.stderr
    assert "scenario dynamic-2-v1 seed 3 at step 0: it raised KeyError: 'own'" in done.stderr
    kept = json.loads(runner.checkpoint_path(out).read_text())["done"]
    assert sorted(kept) == ["static-line-1-v1@0", "static-line-1-v1@1"]


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_a_policy_that_never_returns_meets_the_episode_timeout(suite_file, tmp_path, backend):
    # 15 s: building the env and playing step 0 must fit inside the limit even on a loaded 2-core machine (a fresh
    # worker process may load its compiled kernels then; 5 s was too little at load 6-7, beside two training jobs),
    # so that the hang at step 1 is what the alarm stops.
    done = _evaluate("--policy", "faulty_policies:hangs", "--suite", str(suite_file), "--backend", backend,
                     "--workers", "2", "--episode-timeout", "15", "--out", str(tmp_path / "r.json"))
    _no_traceback(done)
    assert done.returncode == 3, done.stderr
    assert "at step 1: the episode did not finish within 15 s (--episode-timeout)" in done.stderr


def test_the_failure_crosses_process_boundaries_with_its_fields():
    import pickle

    failure = faults.EpisodeFailure("p", "head-on-v1", 7, 12, "it raised ValueError: x")
    again = pickle.loads(pickle.dumps(failure))
    assert str(again) == "policy p failed on scenario head-on-v1 seed 7 at step 12: it raised ValueError: x"
    assert (again.scenario_id, again.seed, again.step) == ("head-on-v1", 7, 12)


def test_a_policy_that_catches_everything_cannot_swallow_the_timeout():
    assert not issubclass(faults.EpisodeTimeout, Exception)


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "soon"])
def test_bad_episode_timeouts_are_usage_errors(suite_file, tmp_path, text):
    done = _evaluate("--policy", "random", "--suite", str(suite_file), "--episode-timeout", text,
                     "--out", str(tmp_path / "r.json"))
    assert done.returncode == 2 and f"{PROG} argument --episode-timeout" in done.stderr


# ---- workers (item 8) ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("text", ["0", "-3", "two"])
def test_worker_counts_below_one_are_usage_errors(suite_file, tmp_path, text):
    done = _evaluate("--policy", "random", "--suite", str(suite_file), "--workers", text,
                     "--out", str(tmp_path / "r.json"))
    assert done.returncode == 2 and f"{PROG} argument --workers" in done.stderr


def test_workers_are_bounded_by_episodes_and_cpus(monkeypatch):
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    cpus = workers.usable_cpus()
    assert workers.bounded_workers(1000, "process", 3) == min(3, cpus)
    assert workers.bounded_workers(10**9, "process", 10**6) == cpus
    assert workers.bounded_workers(10**9, "serial", 10**6) == 1
    assert workers.bounded_workers(4, "process", 0) == 1  # a resume with nothing left
    assert workers.bounded_workers(1000, "ray", 50) == min(50, cpus)
    monkeypatch.setenv("RAY_ADDRESS", "ray://cluster:10001")  # a cluster has CPUs of its own
    assert workers.bounded_workers(1000, "ray", 50) == 50


def test_a_result_records_the_workers_it_used(tmp_path, suite_file):
    suite = load_suite(suite_file)
    serial = runner.evaluate("hold-rudder", suite, out=tmp_path / "s.json", backend="serial", workers=10**9)
    assert serial.run.workers == 1 and load_result(tmp_path / "s.json").run.workers == 1
    process = runner.evaluate("hold-rudder", suite, out=tmp_path / "p.json", backend="process", workers=1000)
    assert process.run.workers == min(3, workers.usable_cpus())


# ---- output paths (item 12) ---------------------------------------------------------------------------------------

def test_output_paths_that_cannot_be_written_are_refused_before_any_episode(suite_file, tmp_path):
    a_file = tmp_path / "plain.txt"
    a_file.write_text("x")
    folder = tmp_path / "taken.json"
    folder.mkdir()
    marker = tmp_path / "marker"
    marker.mkdir()
    cases = [("", "--out must end in .json"),
             (str(folder), "is a folder; name a file inside it"),
             (str(a_file / "r.json"), "is a file, not a folder"),
             (str(a_file / "deeper" / "r.json"), "is a file, not a folder")]
    for out, says in cases:
        # a policy that marks the start of its first decision, then sleeps for an hour
        done = _evaluate("--policy", "faulty_policies:sleepy", "--suite", str(suite_file), "--backend", "serial",
                         "--out", out, env=_env(MARINETRAFFIC_TEST_MARKER=str(marker)))
        _no_traceback(done)
        assert done.returncode == 2, (out, done.stderr)
        assert done.stderr.startswith(PROG) and says in done.stderr, (out, done.stderr)
        assert not list(marker.iterdir())  # refused before any episode started


def test_records_and_checkpoint_paths_that_cannot_be_written(tmp_path):
    a_file = tmp_path / "plain.txt"
    a_file.write_text("x")
    assert "is a file, not a folder" in outputs.output_problem(tmp_path / "r.json", records=a_file)
    assert "is a file, not a folder" in outputs.output_problem(tmp_path / "r.json", records=a_file / "sub")
    (tmp_path / "r.json.partial").mkdir()
    assert "checkpoint" in outputs.output_problem(tmp_path / "r.json", checkpoint=tmp_path / "r.json.partial")
    assert outputs.output_problem(tmp_path / "new" / "deeper" / "r.json", records=tmp_path / "rec") is None


def test_an_unwritable_folder_is_found_by_writing_not_by_permissions(tmp_path, monkeypatch):
    # root ignores mode bits, so a chmod alone says nothing: make the probe fail as a read-only mount would
    import tempfile

    def read_only(*args, **kwargs):
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    problem = outputs.output_problem(tmp_path / "r.json")
    assert problem == f"--out: cannot write in {tmp_path} (Read-only file system)"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through mode bits")
def test_a_read_only_folder_is_refused(tmp_path):  # pragma: no cover - CI runs as a user
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        assert "cannot write in" in outputs.output_problem(folder / "r.json")
    finally:
        folder.chmod(0o755)


def test_the_library_checks_outputs_before_simulating(tmp_path, suite_file, monkeypatch):
    called = []
    monkeypatch.setattr(runner, "plan", lambda *a, **k: called.append(1))
    folder = tmp_path / "x.json"
    folder.mkdir()
    with pytest.raises(runner.RunnerError, match="is a folder"):
        runner.evaluate("random", load_suite(suite_file), out=folder, backend="serial")
    assert not called


# ---- the lock (item 3) --------------------------------------------------------------------------------------------

def test_a_second_run_on_the_same_out_refuses_at_once(suite_file, tmp_path):
    out = tmp_path / "r.json"
    marker = tmp_path / "marker"
    marker.mkdir()
    # The first run sleeps an hour a step (it is killed below): it holds the lock for as long as the second run
    # takes to start, however loaded the machine, and never writes the result itself.
    first = subprocess.Popen([sys.executable, "-m", "marinetraffic.cli", "evaluate", "--no-progress", "--policy",
                              "faulty_policies:sleepy", "--policy-option", "delay_s=3600", "--suite",
                              str(suite_file), "--backend", "serial", "--out", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=_env(MARINETRAFFIC_TEST_MARKER=str(marker)))
    try:
        deadline = time.monotonic() + 300
        while not any(marker.iterdir()) and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert first.poll() is None, first.communicate()
        second = _evaluate("--policy", "random", "--suite", str(suite_file), "--backend", "serial",
                           "--out", str(out))
        _no_traceback(second)
        assert second.returncode == 2 and second.stderr.startswith(PROG), second.stderr
        assert "in use by another evaluation" in second.stderr and f"(process {first.pid})" in second.stderr
        # nothing of the second run's: no records of a random policy among the first one's
        assert not out.exists()
    finally:
        first.kill()
        first.communicate()
    # the kernel drops a dead holder's lock: the next run proceeds (kill -9 leaves no stale lock)
    third = _evaluate("--policy", "hold-rudder", "--suite", str(suite_file), "--backend", "serial",
                      "--out", str(out))
    assert third.returncode == 0, third.stderr
    assert not (tmp_path / ".r.json.lock").exists()


def test_the_lock_guards_the_records_folder_too(tmp_path):
    with outputs.OutputLock(tmp_path / "a.json", tmp_path / "shared-records"):
        with pytest.raises(outputs.OutputBusy, match="shared-records"):
            with outputs.OutputLock(tmp_path / "b.json", tmp_path / "shared-records"):
                pass
        with outputs.OutputLock(tmp_path / "c.json", tmp_path / "other-records"):
            pass
    with outputs.OutputLock(tmp_path / "b.json", tmp_path / "shared-records"):  # released
        pass


# ---- kill -9 (item 7) ---------------------------------------------------------------------------------------------

def _children(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_evaluate_ends_its_workers(suite_file, tmp_path):
    marker = tmp_path / "marker"
    marker.mkdir()
    parent = subprocess.Popen([sys.executable, "-m", "marinetraffic.cli", "evaluate", "--no-progress", "--policy",
                               "faulty_policies:sleepy", "--suite", str(suite_file), "--backend", "process",
                               "--workers", "2", "--out", str(tmp_path / "r.json")],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              env=_env(MARINETRAFFIC_TEST_MARKER=str(marker)))
    deadline = time.monotonic() + 300
    while len(list(marker.iterdir())) < 2 and parent.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    busy = {int(p.name.split("-")[1]) for p in marker.iterdir()}
    assert len(busy) == 2 and parent.poll() is None  # both workers inside an episode, sleeping for an hour
    children = _children(parent.pid)
    assert busy <= children
    os.kill(parent.pid, signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 60
    while any(_alive(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [pid for pid in children if _alive(pid)]
    for pid in left:  # do not leave them behind if the test fails
        os.kill(pid, signal.SIGKILL)
    assert not left, f"workers {left} outlived their parent"


def test_a_worker_binds_itself_to_its_parent():
    how = subprocess.run([sys.executable, "-c", "import os; from marinetraffic.evaluation import workers; "
                          "print(workers.bind_to_parent(os.getppid()))"], capture_output=True, text=True)
    assert how.stdout.strip() == ("pdeathsig" if sys.platform.startswith("linux") else "poll")
    # a parent that is already gone: the worker ends at once instead of running on
    gone = subprocess.run([sys.executable, "-c", "from marinetraffic.evaluation import workers; "
                           "workers.bind_to_parent(1 if __import__('os').getppid() != 1 else 2); print('ran on')"],
                          capture_output=True, text=True)
    assert gone.returncode == 1 and "ran on" not in gone.stdout
