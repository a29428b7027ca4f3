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
score can be audited and recomputed. A public suite's result ``P.S.json`` gets its compact records ``P.S.compact`` beside it
(:mod:`.compact`: every step's rudder commands and a trajectory digest, kept with each episode in the checkpoint),
from which ``leaderboard check`` replays and rescores every episode; a held-out suite's never.  Progress is kept in a checkpoint next to the output (``OUT.partial``),
rewritten atomically after each episode; ``resume=True`` skips the episodes it holds (after checking it belongs to
the same suite, salt, policy and code versions), and an interruption (Ctrl-C, a crash) leaves it valid.  The
result is written atomically and the checkpoint removed.  The library never prints: pass ``progress`` to be told
of each finished episode.

Guards of a run, each in its own module: the output paths are checked before anything runs and locked for the
run (:mod:`.outputs`); a policy that fails, exits or overruns ``episode_timeout_s`` ends the run with an
:class:`.faults.EpisodeFailure` naming the scenario, seed and step (:mod:`.faults`); local workers are bounded by
the episodes and CPUs and end with their parent (:mod:`.workers`); ``resume`` verifies the records and the
checkpoint it reuses (:mod:`.resume`).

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

import hashlib
import json
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .. import provenance
from ..files import atomic_write_bytes
from .faults import (DEFAULT_EPISODE_TIMEOUT_S, HARD_DEADLINE_FACTOR, HARD_DEADLINE_MARGIN_S, EpisodeFailure,
                     describe, guarded_episode)
from .workers import bind_to_parent

BACKENDS = ("serial", "process", "ray")
CHECKPOINT_FORMAT = "marinetraffic-evaluation-checkpoint"
CHECKPOINT_VERSION = 2  # 2: record digests and the digest of the finished episodes (:mod:`.resume`)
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
    timeout_s: float | None = None  # the per-episode time limit (:mod:`.faults`); None: none
    compact: bool = False  # keep the episode's compact evidence (:mod:`.compact`; public suites only)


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
    try:
        policy = _policy(task.policy_spec, task.policy_options)
    except (Exception, SystemExit) as exc:
        raise EpisodeFailure(task.policy_spec, None, None, None, f"cannot be built: {describe(exc)}") from None
    record = guarded_episode(lambda watched: run_episode(scenario, watched, task.seed), policy,
                             task.policy_spec, task.scenario_id, task.seed, task.timeout_s)
    outcome = {"scenario_id": task.scenario_id, "seed": int(task.seed)}
    if task.records_dir is not None:
        data = record.to_bytes()
        atomic_write_bytes(record_path(task.records_dir, task.scenario_id, task.seed), data)
        outcome["record_sha256"] = hashlib.sha256(data).hexdigest()  # what --resume checks the file against
    rows = [_finite(r.to_dict()) for r in metrics.evaluate_record(record)]
    if task.compact:
        from .compact import episode_of, episode_to_json

        outcome["compact"] = episode_to_json(episode_of(record))
    return {**outcome, "rows": rows, "thumbnail": thumbnail(record) if task.thumbnail else None}


def _warm_up(policy_spec: str, policy_options: tuple = (), parent_pid: int | None = None) -> None:
    """Worker initialiser: end with the parent (:func:`.workers.bind_to_parent`), import the env and build the
    policy before the first task (loads numba caches).  A policy that cannot be built fails its first task."""
    if parent_pid is not None:
        bind_to_parent(parent_pid)
    from ..envs import parallel  # noqa: F401

    try:
        _policy(policy_spec, policy_options)
    except (Exception, SystemExit):
        pass  # play() builds it again and reports why it cannot


# ---- backends -----------------------------------------------------------------------------------------------------

def _run_serial(tasks: list[Task], workers: int) -> Iterable[dict]:
    for task in tasks:
        yield play(task)


def _run_process(tasks: list[Task], workers: int) -> Iterable[dict]:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    from concurrent.futures.process import BrokenProcessPool

    context = multiprocessing.get_context("spawn")
    executor = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_warm_up,
                                   initargs=(tasks[0].policy_spec, tasks[0].policy_options, os.getpid()))
    limit = tasks[0].timeout_s
    hard_deadline = HARD_DEADLINE_FACTOR * limit + HARD_DEADLINE_MARGIN_S if limit else None
    failures: dict[int, EpisodeFailure] = {}  # suite position -> failure
    kill = False
    try:
        # Keep at most 2 tasks per worker in flight, so that an interruption loses little work.
        position = {id(task): i for i, task in enumerate(tasks)}
        queue = list(reversed(tasks))
        running: dict = {}  # future -> (task, when it was handed to the pool)
        while queue or running:
            while queue and len(running) < 2 * workers:
                task = queue.pop()
                running[executor.submit(play, task)] = (task, time.monotonic())
            done, _ = wait(running, timeout=5.0 if hard_deadline else None, return_when=FIRST_COMPLETED)
            if hard_deadline:
                late = [t for t, since in running.values() if time.monotonic() - since > hard_deadline]
                if late:
                    kill = True  # a worker stuck where its own alarm cannot reach (in C code): end the pool
                    task = late[0]
                    raise EpisodeFailure(task.policy_spec, task.scenario_id, task.seed, None,
                                         f"the episode did not finish within {limit:g} s (--episode-timeout) and "
                                         "its worker did not respond; the workers were stopped")
            for future in sorted(done, key=id):
                task, _since = running.pop(future)
                try:
                    yield future.result()
                except EpisodeFailure as exc:
                    # let the other running episodes finish and be kept, then report the first failure in suite
                    # order (not in order of completion, which the scheduler decides), as the serial backend would
                    failures[position[id(task)]] = exc
                    queue.clear()
                except BrokenProcessPool:
                    kill = True
                    playing = sorted({f"{t.scenario_id} seed {t.seed}" for t, _ in running.values()}
                                     | {f"{task.scenario_id} seed {task.seed}"})
                    raise EpisodeFailure(task.policy_spec, None, None, None,
                                         "a worker process died abruptly (killed, out of memory, or the policy "
                                         "ended it with os._exit or a crash) while playing "
                                         + ("one of " if len(playing) > 1 else "") + ", ".join(playing)) from None
        if failures:
            raise failures[min(failures)]
    finally:
        if kill:
            for process in list((getattr(executor, "_processes", None) or {}).values()):
                process.kill()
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
    owner: dict = {}  # ref -> task
    try:
        while queue or running:
            while queue and len(running) < 2 * workers:
                task = queue.pop()
                ref = remote_play.remote(task)
                owner[ref] = task
                running.append(ref)
            done, running = ray.wait(running, num_returns=1)
            for ref in done:
                task = owner.pop(ref)
                try:
                    yield ray.get(ref)
                except ray.exceptions.RayTaskError as exc:  # the task raised: report the cause, not Ray's trace
                    cause = getattr(exc, "cause", None)
                    if isinstance(cause, EpisodeFailure):
                        raise EpisodeFailure(cause.policy, cause.scenario_id, cause.seed, cause.step,
                                             cause.reason) from None
                    if isinstance(cause, RunnerError):
                        raise RunnerError(str(cause)) from None
                    raise EpisodeFailure(task.policy_spec, task.scenario_id, task.seed, None,
                                         describe(cause) if cause is not None else str(exc)) from None
                except ray.exceptions.RayError as exc:  # a worker that died (WorkerCrashedError) and the like
                    raise EpisodeFailure(task.policy_spec, task.scenario_id, task.seed, None,
                                         f"its Ray worker failed ({type(exc).__name__})") from None
    finally:
        for ref in running:
            ray.cancel(ref, force=True)
        for ref in running:  # collect them: Ray prints the traceback of every failed task nobody retrieved
            try:
                ray.get(ref, timeout=10)
            except Exception:  # noqa: BLE001 - cancelled or failed: already reported, or beside the point
                pass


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
             progress: Callable[[dict, int, int], None] | None = None, policy_options: dict | None = None,
             episode_timeout_s: float | None = DEFAULT_EPISODE_TIMEOUT_S,
             notice: Callable[[str], None] | None = None):
    """Evaluate ``policy`` (registered name or ``module:factory``) on ``suite`` (a name, a path or a loaded
    :class:`~.suites.Suite`), write the result to ``out`` and return it (:class:`~.results.ResultFile`).

    ``policy_options`` are keyword options for the policy factory (``--policy-option``), recorded in the result's
    policy block.  ``progress(outcome, done, total)`` is called after each episode (also once per episode skipped on resume).
    ``episode_timeout_s`` limits each episode (:mod:`.faults`; None: no limit); ``notice(text)`` is told what a
    resume had to play again.  ``workers`` is capped by the episodes to play and the CPUs
    (:func:`.workers.bounded_workers`); the result records the number used.  The output paths are checked before
    anything runs and locked for the run (:mod:`.outputs`).
    Raises :class:`RunnerError`, :class:`~.suites.SuiteError` or :class:`~marinetraffic.policies.PolicyError`
    for bad input, and :class:`.faults.EpisodeFailure` when the policy fails in an episode (the finished episodes
    stay in the checkpoint, for ``resume``)."""
    from ..policies import load_policy
    from .outputs import OutputBusy, OutputLock, output_problem
    from .suites import Suite, load_suite

    if backend not in BACKENDS:
        raise RunnerError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    if int(workers) < 1:
        raise RunnerError(f"workers must be at least 1, got {workers}")
    workers = int(workers)
    if episode_timeout_s is not None and not episode_timeout_s > 0:
        raise RunnerError(f"the episode timeout must be a positive number of seconds, got {episode_timeout_s}")
    problem = output_problem(out, records_dir)  # before anything is loaded or simulated
    if problem:
        raise RunnerError(problem)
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
    problem = output_problem(out, records, checkpoint)
    if not problem and suite.split == "public":
        from .compact import compact_path

        if compact_path(out).is_dir():
            problem = f"--out: the compact records path {compact_path(out)} is a folder; move it away"
    if problem:
        raise RunnerError(problem)
    try:
        with OutputLock(out, records):
            return _evaluate_locked(policy, suite, episodes, scenarios, options, policy_object, out, heldout, records,
                                    checkpoint, resume, progress, workers, backend, salt, episode_timeout_s, notice)
    except OutputBusy as exc:
        raise RunnerError(str(exc)) from None


def _evaluate_locked(policy, suite, episodes, scenarios, options, policy_object, out, heldout, records, checkpoint,
                     resume, progress, workers, backend, salt, episode_timeout_s, notice):
    """:func:`evaluate` once its input is checked and its outputs are locked."""
    from .. import __version__
    from ..policies import observation_options
    from . import adhoc, metrics
    from .golden import behaviour_fingerprint
    from .resume import done_digest
    from .results import ResultFile, save_result
    from .suites import salt_digest
    from .workers import bounded_workers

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
    again = 0
    if resume and checkpoint is not None and checkpoint.exists():
        done, again = _read_checkpoint(checkpoint, identity, records)
    elif resume and out.exists() and not heldout:
        done, again = _done_from_result(out, identity, records, thumbs)
    if suite.split == "public":  # an episode finished before compact records were kept is played again
        stale = [key for key, outcome in done.items() if "compact" not in outcome]
        for key in stale:
            del done[key]
        again += len(stale)
    if again and notice is not None:
        notice(f"{again} finished episode(s) have no record matching the checkpoint (deleted or changed): "
               "playing them again")

    def save_checkpoint() -> None:
        if checkpoint is None:
            return
        data = {"format": CHECKPOINT_FORMAT, "format_version": CHECKPOINT_VERSION, "identity": identity,
                "done": done, "done_sha256": done_digest(done)}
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
                  e.scenario_file, episode_timeout_s, suite.split == "public")
             for e in episodes if e.key not in done]
    workers = bounded_workers(workers, backend, len(tasks))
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
    evidence = _save_compact(out, suite, policy_object, fingerprint, episodes, done) \
        if suite.split == "public" else None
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
                "action": policy_object.action, "options": options,
                "observation_options": observation_options(policy_object) or None},
        scenarios={sid: {"family": s.family, "content_hash": s.content_hash,
                         **({"file": files[sid]} if sid in files else {})} for sid, s in sorted(scenarios.items())},
        # held-out: aggregates only (the rows and seeds stay in memory, or in the records outside the checkout)
        episodes=None if heldout else [{"scenario_id": e.scenario_id, "seed": e.seed} for e in episodes],
        rows=None if heldout else rows,
        aggregate=metrics.aggregate(rows, n_boot=N_BOOT, seed=0),
        thumbnails=[done[f"{sid}@{seed}"]["thumbnail"] for sid, seed in thumbs.items()
                    if done[f"{sid}@{seed}"].get("thumbnail") is not None],
        compact_records=evidence,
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


def _save_compact(out: Path, suite, policy_object, fingerprint: str, episodes, done: dict) -> dict:
    """Write the public result's compact records beside it (:mod:`.compact`); what the result says of them."""
    from . import compact

    evidence = compact.CompactRecords(
        policy={"name": policy_object.name, "version": str(policy_object.version)},
        suite={"name": suite.name, "content_hash": suite.content_hash}, behaviour_fingerprint=fingerprint,
        episodes=tuple(compact.episode_from_json(done[e.key]["compact"], e.scenario_id, e.seed) for e in episodes))
    path, digest = compact.save(evidence, compact.compact_path(out))
    return {"file": path.name, "sha256": digest}


def _read_checkpoint(path: Path, identity: dict, records) -> tuple[dict[str, dict], int]:
    """The finished episodes a checkpoint holds that can be reused, and how many must be played again
    (:func:`.resume.verified_checkpoint`)."""
    from .resume import ResumeError, verified_checkpoint

    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise RunnerError(f"{path}: unreadable checkpoint ({exc}); delete it to start afresh") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT or not isinstance(data.get("done"), dict):
        raise RunnerError(f"{path}: not a marinetraffic evaluation checkpoint; delete it to start afresh")
    if data.get("format_version") != CHECKPOINT_VERSION:
        raise RunnerError(f"{path}: checkpoint format version {data.get('format_version')!r} (this marinetraffic "
                          f"writes version {CHECKPOINT_VERSION}, with record digests); delete it to start afresh")
    if data.get("identity") != identity:
        differs = sorted(k for k in identity if data.get("identity", {}).get(k) != identity[k])
        raise RunnerError(f"{path}: the checkpoint belongs to another run (different {', '.join(differs)}); "
                          "delete it or run without --resume")
    try:
        return verified_checkpoint(data["done"], data.get("done_sha256"), path, records, record_path)
    except (ResumeError, KeyError, TypeError) as exc:
        if isinstance(exc, ResumeError):
            raise RunnerError(str(exc)) from None
        raise RunnerError(f"{path}: malformed checkpoint; delete it to start afresh") from None


def _done_from_result(out: Path, identity: dict, records, thumbs: dict) -> tuple[dict[str, dict], int]:
    """Resuming a finished run of the same run: its episodes rebuilt from their records
    (:func:`.resume.from_records`), else start afresh."""
    from .results import ResultError, load_result
    from .resume import ResumeError, from_records

    try:
        result = load_result(out)
    except ResultError:
        return {}, 0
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
        return {}, 0
    try:
        return from_records(result, identity, records, record_path, thumbs)
    except ResumeError as exc:
        raise RunnerError(f"{out}: {exc}") from None
