"""The evaluation runner: play every episode of a suite with a policy, score it, write one result file.

>>> from marinetraffic.evaluation import runner
>>> result = runner.evaluate("los-pid", "public-v1", out="los-pid.public-v1.json", workers=2)

Each episode (scenario, seed) is independent: the env is reset with the seed and the policy is ``reset(seed)``
before it, so an episode's outcome depends on nothing else and the result is the same whatever the backend and the
number of workers (rows are put in suite order at the end).  Backends:

- ``serial``: in this process.
- ``process`` (default): local worker processes started with ``spawn`` (safe with threads and on every OS; the
  numba kernels are cached on disk, so a worker compiles nothing twice).  Each worker builds the policy once.
- ``ray``: the same episodes as Ray tasks, for a cluster (``ray.init()`` is called when Ray is not initialised yet:
  ``RAY_ADDRESS`` selects a cluster, otherwise a local one with ``workers`` CPUs).

Each episode's record (``.npz``, :mod:`.record`) is written to ``records/<scenario>/seed-<seed>.npz``, so every
score can be audited and recomputed.  Progress is kept in a checkpoint next to the output (``OUT.partial``),
rewritten atomically after each episode; ``resume=True`` skips the episodes it holds (after checking it belongs to
the same suite, salt, policy and code versions), and an interruption (Ctrl-C, a crash) leaves it valid.  The
result is written atomically and the checkpoint removed.  The library never prints: pass ``progress`` to be told
of each finished episode.

Every result records the behaviour fingerprint of the code that ran it (:func:`.golden.behaviour_fingerprint`,
computed once per process before the first episode; it is part of the checkpoint's identity, so a resume across a
change of the simulation is refused).

Held-out suites (split ``heldout``) keep their episodes secret: the result carries aggregates only (no rows, no
seeds, no thumbnails), their scenario variants are drawn in the workers (:mod:`marinetraffic.scenario.variants`),
and the full rows, records and checkpoint exist only in memory unless ``records_dir`` names a folder outside the
source checkout (then the records go there and the checkpoint beside them, as ``checkpoint.json``, so that
``resume`` works).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .. import provenance

BACKENDS = ("serial", "process", "ray")
CHECKPOINT_FORMAT = "marinetraffic-evaluation-checkpoint"
CHECKPOINT_VERSION = 1
N_BOOT = 2000


class RunnerError(RuntimeError):
    """The evaluation cannot run as asked (bad backend, a checkpoint of another run, a changed scenario...)."""


@dataclass(frozen=True)
class Task:
    """One episode for a worker; everything in it pickles and is plain data."""

    policy_spec: str
    policy_options: tuple  # ((key, value), ...) for the policy factory: --policy-option
    scenario_id: str
    seed: int
    content_hash: str
    records_dir: str | None
    thumbnail: bool
    variant: bool = False  # play the salted variant keyed by the seed (held-out suites)
    scenario_file: str | None = None  # adhoc suites: the scenario file to play instead of the library's id


# ---- the worker side ----------------------------------------------------------------------------------------------

_POLICIES: dict = {}
_SCENARIOS: dict = {}


def _policy(spec: str, options: tuple = ()):
    key = (spec, options)
    if key not in _POLICIES:
        from ..policies import load_policy

        _POLICIES[key] = load_policy(spec, **dict(options))
    return _POLICIES[key]


def _scenario(scenario_id: str, scenario_file: str | None = None):
    key = scenario_file or scenario_id
    if key not in _SCENARIOS:
        from .. import scenario

        _SCENARIOS[key] = scenario.load(Path(scenario_file) if scenario_file else scenario_id)
    return _SCENARIOS[key]


def record_path(records_dir: str | os.PathLike, scenario_id: str, seed: int) -> Path:
    """Where the record of one episode goes."""
    return Path(records_dir) / scenario_id / f"seed-{int(seed)}.npz"


def play(task: Task) -> dict:
    """Play, record and score one episode.  Returns a JSON-able outcome: ``{scenario_id, seed, rows,
    thumbnail}``.  Runs in any process: it only needs the task."""
    from . import metrics
    from .record import run_episode
    from .results import _finite, thumbnail

    scenario = _scenario(task.scenario_id, task.scenario_file)
    if task.variant:
        from ..scenario.variants import VariantScenario

        scenario = VariantScenario(scenario, task.seed)
    if scenario.content_hash != task.content_hash:
        raise RunnerError(f"scenario {task.scenario_id} changed while the evaluation was running (its content "
                          "hash differs from the one the run started with)")
    record = run_episode(scenario, _policy(task.policy_spec, task.policy_options), task.seed)
    if task.records_dir is not None:
        record.save(record_path(task.records_dir, task.scenario_id, task.seed))
    rows = [_finite(r.to_dict()) for r in metrics.evaluate_record(record)]
    return {"scenario_id": task.scenario_id, "seed": int(task.seed), "rows": rows,
            "thumbnail": thumbnail(record) if task.thumbnail else None}


def _warm_up(policy_spec: str, policy_options: tuple = ()) -> None:
    """Worker initialiser: import the env and build the policy before the first task (loads numba caches)."""
    from ..envs import parallel  # noqa: F401

    _policy(policy_spec, policy_options)


# ---- backends -----------------------------------------------------------------------------------------------------

def _run_serial(tasks: list[Task], workers: int) -> Iterable[dict]:
    for task in tasks:
        yield play(task)


def _run_process(tasks: list[Task], workers: int) -> Iterable[dict]:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    context = multiprocessing.get_context("spawn")
    executor = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_warm_up,
                                   initargs=(tasks[0].policy_spec, tasks[0].policy_options))
    try:
        # Keep at most 2 tasks per worker in flight, so that an interruption loses little work.
        queue = list(reversed(tasks))
        running = set()
        while queue or running:
            while queue and len(running) < 2 * workers:
                running.add(executor.submit(play, queue.pop()))
            done, running = wait(running, return_when=FIRST_COMPLETED)
            for future in sorted(done, key=id):
                yield future.result()
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


def _run_ray(tasks: list[Task], workers: int) -> Iterable[dict]:
    from ..extras import MissingExtra, require

    try:
        ray = require("ray", "the ray backend")
    except MissingExtra as exc:
        raise RunnerError(str(exc)) from None
    if not ray.is_initialized():
        if os.environ.get("RAY_ADDRESS"):
            ray.init(log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    remote_play = ray.remote(num_cpus=1, max_retries=0)(play)
    queue = list(reversed(tasks))
    running: list = []
    try:
        while queue or running:
            while queue and len(running) < 2 * workers:
                running.append(remote_play.remote(queue.pop()))
            done, running = ray.wait(running, num_returns=1)
            for ref in done:
                yield ray.get(ref)
    finally:
        for ref in running:
            ray.cancel(ref, force=True)


_BACKENDS: dict[str, Callable] = {"serial": _run_serial, "process": _run_process, "ray": _run_ray}


# ---- the run ------------------------------------------------------------------------------------------------------

def checkpoint_path(out: str | os.PathLike) -> Path:
    out = Path(out)
    return out.with_name(out.name + ".partial")


def default_records_dir(out: str | os.PathLike) -> Path:
    out = Path(out)
    return out.with_name(out.stem + ".records")


HELDOUT_CHECKPOINT = "checkpoint.json"
"""A held-out run's checkpoint, in its records folder (outside the checkout) when one is named."""


def plan(suite, salt: str | None = None):
    """The episodes of a suite and the library scenarios they use: ``(episodes, {id: Scenario})``."""
    from .. import scenario as scenario_module

    episodes = suite.episodes(salt)
    scenarios = {}
    for episode in episodes:
        if episode.scenario_id not in scenarios:
            source = Path(episode.scenario_file) if episode.scenario_file else episode.scenario_id
            scenarios[episode.scenario_id] = scenario_module.load(source)
    return episodes, scenarios


def evaluate(policy: str, suite, *, out: str | os.PathLike, workers: int = 1, backend: str = "process",
             salt: str | None = None, resume: bool = False, records_dir: str | os.PathLike | None = None,
             progress: Callable[[dict, int, int], None] | None = None, policy_options: dict | None = None):
    """Evaluate ``policy`` (registered name or ``module:factory``) on ``suite`` (a name, a path or a loaded
    :class:`~.suites.Suite`), write the result to ``out`` and return it (:class:`~.results.ResultFile`).

    ``policy_options`` are keyword options for the policy factory (``--policy-option``), recorded in the result's
    policy block.  ``progress(outcome, done, total)`` is called after each episode (also once per episode skipped on resume).
    Raises :class:`RunnerError`, :class:`~.suites.SuiteError` or :class:`~marinetraffic.policies.PolicyError`
    for bad input."""
    from .. import __version__
    from ..files import atomic_write_bytes
    from ..policies import load_policy
    from . import adhoc, metrics
    from .golden import behaviour_fingerprint
    from .results import ResultFile, save_result
    from .suites import Suite, load_suite, salt_digest

    if backend not in BACKENDS:
        raise RunnerError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if int(workers) < 1:
        raise RunnerError(f"workers must be at least 1, got {workers}")
    workers = int(workers)
    suite = suite if isinstance(suite, Suite) else load_suite(suite)
    episodes, scenarios = plan(suite, salt)
    options = dict(sorted((policy_options or {}).items()))
    policy_object = load_policy(policy, **options)
    out = Path(out)
    heldout = suite.split == "heldout"
    if heldout:
        records = Path(records_dir) if records_dir is not None else None
        if records is not None and provenance.inside_checkout(records):
            raise RunnerError(f"{records}: held-out records hold every secret seed and episode; name a folder "
                              "outside the source checkout (or none: then they stay in memory)")
        checkpoint = records / HELDOUT_CHECKPOINT if records is not None else None
        if resume and checkpoint is None:
            raise RunnerError("a held-out run keeps its checkpoint only beside records outside the checkout: "
                              "give --records DIR to resume")
    else:
        records = Path(records_dir) if records_dir is not None else default_records_dir(out)
        checkpoint = checkpoint_path(out)
    thumbs = {}
    for episode in episodes:  # the first episode of each thumbnail scenario (held-out suites have none)
        if episode.scenario_id in suite.thumbnails and episode.scenario_id not in thumbs:
            thumbs[episode.scenario_id] = episode.seed
    fingerprint = behaviour_fingerprint()

    identity = {
        "suite": {"name": suite.name, "content_hash": suite.content_hash,
                  "salt_sha256": salt_digest(salt) if salt else None},
        "policy": {"spec": policy, "name": policy_object.name, "version": str(policy_object.version),
                   "options": options},
        "package_version": __version__, "score_version": metrics.SCORE_VERSION,
        "metrics_version": metrics.METRICS_VERSION,
        "scenarios": {sid: s.content_hash for sid, s in sorted(scenarios.items())},
        "behaviour_fingerprint": fingerprint,
    }
    done: dict[str, dict] = {}
    if resume and checkpoint is not None and checkpoint.exists():
        done = _read_checkpoint(checkpoint, identity)
    elif resume and out.exists() and not heldout:
        done = _done_from_result(out, identity)

    def save_checkpoint() -> None:
        if checkpoint is None:
            return
        data = {"format": CHECKPOINT_FORMAT, "format_version": CHECKPOINT_VERSION, "identity": identity,
                "done": done}
        atomic_write_bytes(checkpoint, json.dumps(data, sort_keys=True, allow_nan=False).encode("utf-8"))

    total = len(episodes)
    count = 0
    for episode in episodes:
        if episode.key in done:
            count += 1
            if progress is not None:
                progress(done[episode.key], count, total)
    tasks = [Task(policy, tuple(options.items()), e.scenario_id, e.seed, scenarios[e.scenario_id].content_hash,
                  str(records) if records is not None else None, thumbs.get(e.scenario_id) == e.seed, e.variant,
                  e.scenario_file)
             for e in episodes if e.key not in done]
    started = time.perf_counter()
    if tasks:
        save_checkpoint()
        for outcome in _BACKENDS[backend](tasks, workers):
            done[f"{outcome['scenario_id']}@{outcome['seed']}"] = outcome
            save_checkpoint()
            count += 1
            if progress is not None:
                progress(outcome, count, total)
    wall_time_s = time.perf_counter() - started

    rows = [row for e in episodes for row in done[e.key]["rows"]]
    files = adhoc.scenario_files(suite, out)  # adhoc suites: where each scenario file lies, seen from the result
    commit, dirty = provenance.git_commit()
    result = ResultFile(
        package_version=__version__, git_commit=commit, git_dirty=dirty,
        score_version=metrics.SCORE_VERSION, metrics_version=metrics.METRICS_VERSION,
        behaviour_fingerprint=fingerprint,
        suite={"name": suite.name, "version": suite.version, "split": suite.split,
               "content_hash": suite.content_hash, "salt_sha256": salt_digest(salt) if salt else None},
        policy={"spec": policy, "name": policy_object.name, "version": str(policy_object.version),
                "privileged": bool(policy_object.privileged), "observation": policy_object.observation,
                "action": policy_object.action, "options": options},
        scenarios={sid: {"family": s.family, "content_hash": s.content_hash,
                         **({"file": files[sid]} if sid in files else {})} for sid, s in sorted(scenarios.items())},
        # held-out: aggregates only (the rows and seeds stay in memory, or in the records outside the checkout)
        episodes=None if heldout else [{"scenario_id": e.scenario_id, "seed": e.seed} for e in episodes],
        rows=None if heldout else rows,
        aggregate=metrics.aggregate(rows, n_boot=N_BOOT, seed=0),
        thumbnails=[done[f"{sid}@{seed}"]["thumbnail"] for sid, seed in thumbs.items()
                    if done[f"{sid}@{seed}"].get("thumbnail") is not None],
        run={"backend": backend, "workers": workers, "wall_time_s": round(wall_time_s, 3),
             "python": platform.python_version(), "platform": sys.platform},
    )
    save_result(result, out)
    if checkpoint is not None:
        try:
            checkpoint.unlink()
        except FileNotFoundError:
            pass
    return result


def _read_checkpoint(path: Path, identity: dict) -> dict[str, dict]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise RunnerError(f"{path}: unreadable checkpoint ({exc}); delete it to start afresh") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT \
            or data.get("format_version") != CHECKPOINT_VERSION or not isinstance(data.get("done"), dict):
        raise RunnerError(f"{path}: not a marinetraffic evaluation checkpoint; delete it to start afresh")
    if data.get("identity") != identity:
        differs = sorted(k for k in identity if data.get("identity", {}).get(k) != identity[k])
        raise RunnerError(f"{path}: the checkpoint belongs to another run (different {', '.join(differs)}); "
                          "delete it or run without --resume")
    return data["done"]


def _done_from_result(out: Path, identity: dict) -> dict[str, dict]:
    """Resuming a finished run: take its rows when the result is of the same run, else start afresh."""
    from .results import ResultError, load_result

    try:
        result = load_result(out)
    except ResultError:
        return {}
    same = (result.suite.name == identity["suite"]["name"]
            and result.suite.content_hash == identity["suite"]["content_hash"]
            and result.suite.salt_sha256 == identity["suite"]["salt_sha256"]
            and result.policy.spec == identity["policy"]["spec"]
            and result.policy.version == identity["policy"]["version"]
            and result.policy.options == identity["policy"]["options"]
            and result.package_version == identity["package_version"]
            and result.score_version == identity["score_version"]
            and result.metrics_version == identity["metrics_version"]
            and result.behaviour_fingerprint == identity["behaviour_fingerprint"]
            and {k: v.content_hash for k, v in result.scenarios.items()} == identity["scenarios"])
    if not same:
        return {}
    thumbs = {(t.scenario_id, t.seed): t.model_dump(mode="json") for t in result.thumbnails}
    done: dict[str, dict] = {}
    for row in result.row_dicts():
        key = f"{row['scenario_id']}@{row['seed']}"
        done.setdefault(key, {"scenario_id": row["scenario_id"], "seed": row["seed"], "rows": [],
                              "thumbnail": thumbs.get((row["scenario_id"], row["seed"]))})["rows"].append(row)
    return done
