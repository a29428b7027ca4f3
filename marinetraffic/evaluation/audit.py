"""What ``leaderboard check`` verifies beyond a result's schema and hashes: that its rows happened.

- :func:`public_problems`: a public result's compact records (:mod:`.compact`) must exist, match the digest the
  result names, belong to its policy, suite and fingerprint and cover exactly its episodes; every episode is
  replayed through the simulator (:mod:`.replay`), must give the recorded trajectory digest, and every row's
  metrics, verdicts and score, and every thumbnail, are recomputed from the replayed record and compared with the
  file's (the first differing field of each row is named); a sample of episodes is played again by the policy
  itself when it is one of the package's (:func:`policy_replay_problems`: its commands, rudder and rpm, must be the
  recorded ones).
- :func:`identity_problems`: the package's own policies (registered by marinetraffic itself) are built from the
  registry and their declared name, version, privilege, modes and observation options must be theirs; a result
  computed with another policy may not take the name of one of them; two files may not give one policy name two
  spellings (case, punctuation, look-alike characters) or two versions.  A submitted policy's privilege is
  declared, not verified (said in a note).
- :func:`commit_problems`: when the board lies in a git checkout, a result's commit must be a commit of it, an
  ancestor of HEAD, with a clean tree, and carry the package version the result states.

Floats of replayed rows are compared with a relative tolerance of 1e-9 (and thumbnails to their 0.1 m rounding):
the same machine reproduces them bit for bit, another libm may move the last bits; a forged value is off by far
more.  Nothing here imports or runs a policy other than the package's own.
"""

from __future__ import annotations

import math
import random
import re
import subprocess
import unicodedata
from pathlib import Path

import numpy as np

from ..confined import shown_cell

DEFAULT_POLICY_REPLAYS = 2
"""Episodes of each result played again by the policy itself when ``check`` is not told otherwise."""
ROW_TOLERANCE = 1e-9
THUMBNAIL_TOLERANCE_M = 0.1 + 1e-9
MAX_ROW_PROBLEMS = 10


# ---- comparing recomputed values -----------------------------------------------------------------------------------

def _shown(value) -> str:
    """A value for a message: numbers as they are, text quoted and cut (:func:`~marinetraffic.confined.shown_cell`)."""
    if value is None or isinstance(value, (bool, int, float)):
        return repr(value)
    if isinstance(value, dict):  # observation options: a few short keys (the result schema's names)
        return "{" + ", ".join(f"{shown_cell(str(k))}: {_shown(v)}" for k, v in list(value.items())[:8]) + "}"
    return shown_cell(value if isinstance(value, str) else repr(value))


def first_difference(stored, again, tolerance: float, where: str = "", absolute: bool = False) -> str | None:
    """The path of the first field where ``stored`` and ``again`` differ (floats within ``tolerance``, relative
    unless ``absolute``), with both values; None when they agree."""
    number = (int, float)
    if isinstance(again, bool) or isinstance(stored, bool):
        same = type(stored) is type(again) and stored == again
    elif isinstance(again, number) and isinstance(stored, number):
        a, b = float(stored), float(again)
        same = a == b or (math.isfinite(a) and math.isfinite(b)
                          and (abs(a - b) <= tolerance if absolute else math.isclose(a, b, rel_tol=tolerance,
                                                                                    abs_tol=tolerance)))
    elif isinstance(again, dict) and isinstance(stored, dict):
        for key in sorted(set(stored) | set(again), key=str):
            if key not in again:
                return f"{where}{key}: not a field the metrics compute"
            if key not in stored:
                return f"{where}{key}: missing"
            found = first_difference(stored[key], again[key], tolerance, f"{where}{key}.", absolute)
            if found:
                return found
        return None
    elif isinstance(again, (list, tuple)) and isinstance(stored, (list, tuple)):
        if len(stored) != len(again):
            return f"{where.rstrip('.')}: {len(stored)} items in the file, {len(again)} when replayed"
        for i, (s, a) in enumerate(zip(stored, again)):
            found = first_difference(s, a, tolerance, f"{where.rstrip('.')}[{i}].", absolute)
            if found:
                return found
        return None
    else:
        same = stored == again
    if same:
        return None
    return f"{where.rstrip('.')}: {_shown(stored)} in the file, {_shown(again)} when replayed"


# ---- public results: compact records, replay, rows ----------------------------------------------------------------

def _expected_thumbnails(result, suite) -> list[tuple[str, int]]:
    """The episodes the runner draws: the first of each thumbnail scenario of the suite."""
    wanted = set(suite.thumbnails) if suite is not None else set()
    chosen: dict[str, int] = {}
    for e in result.episodes:
        if e.scenario_id in wanted and e.scenario_id not in chosen:
            chosen[e.scenario_id] = e.seed
    return list(chosen.items())


def public_problems(path: Path, result, suite, scenario_of, *, policy_replays: int = 0,
                    replay_seed: int | None = None, notes: list | None = None) -> list[str]:
    """The problems of a public result against its compact records (module docstring).  ``scenario_of(id)`` gives
    the loaded library scenario (or None: already reported); ``policy_replays`` episodes are played by the policy
    again when it is one of the package's."""
    from . import compact, metrics
    from .replay import ReplayError, replay
    from .results import _finite, thumbnail

    where = path.name
    declared = result.compact_records
    expected = compact.compact_path(path)
    if declared is None:
        return [f"{where}: no compact records (results written before marinetraffic kept them carry nothing to "
                "replay): re-evaluate"]
    if declared.file != expected.name:
        return [f"{where}: its compact records are named {shown_cell(declared.file)}; they must be {expected.name}"]
    try:
        records = compact.load(expected)
    except compact.CompactError as exc:
        return [f"{where}: {exc}"]
    if compact.file_sha256(expected) != declared.sha256:
        return [f"{where}: {expected.name} is not the file the result names (sha256 differs): the records were "
                "replaced or edited"]
    problems = []
    if records.policy != {"name": result.policy.name, "version": result.policy.version}:
        problems.append(f"{where}: {expected.name} was written for another policy")
    if records.suite != {"name": result.suite.name, "content_hash": result.suite.content_hash}:
        problems.append(f"{where}: {expected.name} was written for another suite")
    if records.behaviour_fingerprint != result.behaviour_fingerprint:
        problems.append(f"{where}: {expected.name} was written by code of another behaviour fingerprint")
    if [e.key for e in records.episodes] != [f"{e.scenario_id}@{e.seed}" for e in result.episodes]:
        problems.append(f"{where}: {expected.name} does not hold exactly the result's episodes, in order")
    if problems:
        return problems
    policy = result.policy.model_dump(mode="json")
    rows_of: dict[str, list[tuple[int, dict]]] = {}
    for i, row in enumerate(result.row_dicts()):
        rows_of.setdefault(f"{row['scenario_id']}@{row['seed']}", []).append((i, row))
    thumbs = {f"{t.scenario_id}@{t.seed}": (k, t.model_dump(mode="json")) for k, t in enumerate(result.thumbnails)}
    wanted = [f"{sid}@{seed}" for sid, seed in _expected_thumbnails(result, suite)]
    if sorted(thumbs) != sorted(wanted):
        problems.append(f"{where}: its thumbnails are not those of the suite's thumbnail scenarios "
                        f"({', '.join(wanted) or 'none'})")
    row_problems = 0
    for episode in records.episodes:
        scenario = scenario_of(episode.scenario_id)
        if scenario is None:
            continue  # the scenario's absence or change is reported by check
        try:
            record = replay(scenario, episode, policy)
        except ReplayError as exc:
            problems.append(f"{where}: episode {episode.key} in {expected.name}: {exc}")
            continue
        except (ValueError, RuntimeError, KeyError) as exc:  # the env refusing what the file says (its modes...)
            problems.append(f"{where}: episode {episode.key} in {expected.name} cannot be replayed "
                            f"({type(exc).__name__}: {shown_cell(str(exc), 80)})")
            continue
        if compact.trajectory_digest(record) != episode.trajectory_sha256:
            problems.append(f"{where}: episode {episode.key}: the recorded commands do not give the recorded "
                            "trajectory (digest differs)")
            continue
        again = {r["agent"]: r for r in (_finite(x.to_dict()) for x in metrics.evaluate_record(record))}
        stored = rows_of.get(episode.key, [])
        if sorted(r["agent"] for _, r in stored) != sorted(again):
            problems.append(f"{where}: episode {episode.key}: rows for agents {sorted(r['agent'] for _, r in stored)}"
                            f", the replay has {sorted(again)}")
            continue
        for i, row in stored:
            found = first_difference(row, again[row["agent"]], ROW_TOLERANCE)
            if found:
                row_problems += 1
                if row_problems <= MAX_ROW_PROBLEMS:
                    problems.append(f"{where}: rows[{i}] ({episode.scenario_id} seed {episode.seed}, agent "
                                    f"{shown_cell(row['agent'])}) differs from its replay: field {found}")
        if episode.key in thumbs:
            k, drawn = thumbs[episode.key]
            found = first_difference(drawn, _finite(thumbnail(record)), THUMBNAIL_TOLERANCE_M, absolute=True)
            if found:
                problems.append(f"{where}: thumbnails[{k}] ({episode.key}) differs from its replay: field {found}")
    if row_problems > MAX_ROW_PROBLEMS:
        problems.append(f"{where}: ... and {row_problems - MAX_ROW_PROBLEMS} more rows differ from their replay")
    if not problems and policy_replays > 0:
        problems.extend(policy_replay_problems(path, result, records, scenario_of, policy_replays, replay_seed,
                                               notes))
    return problems


# ---- the package's own policies ------------------------------------------------------------------------------------

def package_policies() -> dict[str, str]:
    """Registered policy names whose factory is marinetraffic's own (another installed package may register names
    too: those are not vouched for)."""
    from ..policies import available

    return {name: target for name, target in available().items() if target.startswith("marinetraffic.")}


_BUILT: dict = {}


def _built(spec: str, options: dict):
    """The package's policy built from the registry (cached), or the reason it cannot be."""
    from ..extras import MissingExtra
    from ..policies import PolicyError, load_policy

    key = (spec, tuple(sorted(options.items())))
    if key not in _BUILT:
        try:
            _BUILT[key] = load_policy(spec, **options)
        except (PolicyError, MissingExtra, ImportError, ValueError, TypeError, OSError) as exc:
            _BUILT[key] = f"{type(exc).__name__}: {str(exc)[:80]}"
    return _BUILT[key]


def policy_replay_problems(path: Path, result, records, scenario_of, count: int, seed: int | None,
                           notes: list | None) -> list[str]:
    """Play ``count`` episodes, drawn at random (from ``seed`` when given), with the package's policy again: its
    commands and trajectory must be the recorded ones.  A submitted policy is never run (a note says so)."""
    from .compact import episode_of
    from .faults import EpisodeFailure, guarded_episode
    from .record import run_episode

    where = path.name
    spec = result.policy.spec
    if spec not in package_policies():
        if notes is not None:
            notes.append(f"{where}: policy {shown_cell(spec)} is not one of the package's: its episodes were "
                         "replayed from their commands, the policy itself was not run")
        return []
    policy = _built(spec, dict(result.policy.options))
    if isinstance(policy, str):
        if notes is not None:
            notes.append(f"{where}: policy {spec} could not be built to replay episodes ({policy})")
        return []
    rng = random.Random(seed) if seed is not None else random.SystemRandom()
    chosen = rng.sample(list(records.episodes), min(count, len(records.episodes)))
    problems = []
    for episode in sorted(chosen, key=lambda e: e.key):
        scenario = scenario_of(episode.scenario_id)
        if scenario is None:
            continue
        try:
            record = guarded_episode(lambda watched: run_episode(scenario, watched, episode.seed), policy, spec,
                                     episode.scenario_id, episode.seed, None)
        except EpisodeFailure as exc:
            problems.append(f"{where}: episode {episode.key} cannot be played again: {exc}")
            continue
        played = episode_of(record)
        if not _same_commands(played.commands_rad, episode.commands_rad) or not _same_commands(
                played.rpm_command, episode.rpm_command):
            problems.append(f"{where}: episode {episode.key} played again by {spec} does not give the recorded "
                            "commands: the records are not this policy's")
        elif played.trajectory_sha256 != episode.trajectory_sha256:
            problems.append(f"{where}: episode {episode.key} played again by {spec} does not give the recorded "
                            "trajectory")
    if notes is not None and not problems:
        notes.append(f"{where}: {len(chosen)} episode(s) played again by {spec}: "
                     + ", ".join(sorted(e.key for e in chosen)))
    return problems


def _same_commands(played, recorded) -> bool:
    """Whether two command arrays (either may be None: no rpm commands) are the same, bit for bit."""
    if played is None or recorded is None:
        return played is None and recorded is None
    return played.shape == recorded.shape and np.array_equal(played, recorded, equal_nan=True)


def normalised_name(name: str) -> str:
    """A policy name as a reader sees it: compatibility forms folded (NFKC), case folded, separators and anything
    but letters and digits dropped ("LOS_PID", "los‐pid" and "los pid" all read "lospid")."""
    folded = unicodedata.normalize("NFKC", name).casefold()
    return "".join(ch for ch in folded if ch.isalnum())


def identity_problems(loaded, notes: list | None = None) -> list[str]:
    """Problems of the policies the results declare, across every file (module docstring)."""
    problems = []
    ours = package_policies()
    our_names = {normalised_name(n): n for n in ours}
    spelled: dict[str, tuple[str, str]] = {}   # normalised name -> (name, first file)
    versions: dict[str, tuple[str, str]] = {}  # name -> (version, first file)
    for path, r in loaded:
        where, p = path.name, r.policy
        key = normalised_name(p.name)
        first = spelled.setdefault(key, (p.name, where))
        if first[0] != p.name:
            problems.append(f"{where}: policy name {shown_cell(p.name)} reads as {shown_cell(first[0])} of "
                            f"{first[1]}: one policy, one spelling")
        if r.suite.split != "adhoc":
            version = versions.setdefault(p.name, (p.version, where))
            if version[0] != p.version:
                problems.append(f"{where}: policy {shown_cell(p.name)} version {shown_cell(p.version)}, but "
                                f"{version[1]} shows version {shown_cell(version[0])}: one version per policy on "
                                "the board")
        if p.spec in ours:
            built = _built(p.spec, dict(p.options))
            if isinstance(built, str):
                if notes is not None:
                    notes.append(f"{where}: the package's policy {p.spec} could not be built to verify its flags "
                                 f"({built})")
                continue
            from ..policies import observation_options

            declared = observation_options(built) or None  # load_policy has refused bad ones (_built's reason)
            for field, theirs in (("name", built.name), ("version", str(built.version)),
                                  ("privileged", bool(built.privileged)), ("observation", built.observation),
                                  ("action", built.action), ("observation_options", declared)):
                if getattr(p, field) != theirs:
                    problems.append(f"{where}: policy.{field} is {_shown(getattr(p, field))}, but the package's "
                                    f"policy {p.spec} has {_shown(theirs)}")
        else:
            if key in our_names:
                problems.append(f"{where}: policy name {shown_cell(p.name)} is that of the package's policy "
                                f"{our_names[key]}, but the result was computed with {shown_cell(p.spec)}")
            elif notes is not None:
                notes.append(f"{where}: policy {shown_cell(p.name)} is not one of the package's: privileged = "
                             f"{str(p.privileged).lower()} is declared, not verified")
    return problems


# ---- commits -------------------------------------------------------------------------------------------------------

def _git(folder: Path, *args: str) -> subprocess.CompletedProcess | None:
    try:
        return subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None


def checkout_of(folder: Path) -> Path | None:
    """The root of the git work tree ``folder`` lies in, or None (no git, or not in a checkout)."""
    done = _git(folder, "rev-parse", "--show-toplevel")
    if done is None or done.returncode != 0 or not done.stdout.strip():
        return None
    return Path(done.stdout.strip())


_VERSION = re.compile(r'^version\s*=\s*"([^"]+)"', re.MULTILINE)


def commit_problems(path: Path, result, checkout: Path) -> list[str]:
    """A result's commit against the checkout its board lies in (module docstring)."""
    where = path.name
    commit = result.git_commit
    if commit is None:
        return [f"{where}: names no git commit: a result on a board in a checkout must say what code computed it"]
    if result.git_dirty:
        return [f"{where}: computed from a checkout with uncommitted changes: its commit does not say what ran"]
    known = _git(checkout, "cat-file", "-e", f"{commit}^{{commit}}")
    if known is None or known.returncode != 0:
        return [f"{where}: git commit {commit[:12]} is not a commit of this repository"]
    ancestor = _git(checkout, "merge-base", "--is-ancestor", commit, "HEAD")
    if ancestor is None or ancestor.returncode != 0:
        return [f"{where}: git commit {commit[:12]} is not in the history of HEAD"]
    shown = _git(checkout, "show", f"{commit}:pyproject.toml")
    match = _VERSION.search(shown.stdout) if shown is not None and shown.returncode == 0 else None
    if match is not None and match.group(1) != result.package_version:
        return [f"{where}: package_version {shown_cell(result.package_version)}, but commit {commit[:12]} is "
                f"version {match.group(1)}"]
    return []
