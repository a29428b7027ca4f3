"""Ad-hoc evaluations: a scenario author scores a policy on scenarios of their own, off the leaderboard.

Two ways in, both giving a result of split ``adhoc``:

- an adhoc suite file (``split: adhoc``, :mod:`.suites`) whose entries are library ids or scenario files (paths
  relative to the suite file); the result is named ``<policy>.<suite-name>.json``;
- the direct form ``marinetraffic evaluate --policy P --scenario FILE_OR_ID [--seeds 0-99 | 0,3,7]``
  (:func:`direct_suite`): a one-scenario suite named ``adhoc``; the result's default name is
  ``<policy>.<scenario-id>.json`` (:func:`result_file_name`).

An adhoc result is a public result in every other respect (episodes, rows, aggregate).  Each scenario carries its
content hash, and a scenario played from a file also its path relative to the result's folder
(:func:`scenario_files`), so that ``leaderboard check`` can verify the hash of every file it can still reach
(:func:`problems`).  ``leaderboard build`` never publishes an adhoc result: its suite is nobody's but its author's.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from pathlib import Path

from ..scenario.sampling import describe, failing_seeds
from .suites import PUBLIC_SEED_BASE, TRAINING_SEED_FLOOR, Suite, SuiteEntry, SuiteError

ADHOC = "adhoc"
"""The split of every ad-hoc result, and the suite name of the direct form."""
MAX_SEEDS = 100_000
_DIRECT_HASH_SALT = b"marinetraffic-adhoc-suite-v1\n"
_RANGE = re.compile(r"^(\d+)-(\d+)$")


def parse_seeds(text: str) -> tuple[int, ...]:
    """``--seeds``: ``0-99`` (both ends included), ``0,3,7``, or one seed; raises ValueError naming the fault."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        span = _RANGE.match(part)
        if span:
            first, last = int(span.group(1)), int(span.group(2))
            if last < first:
                raise ValueError(f"--seeds: the range {part} ends before it starts")
            if last - first + 1 > MAX_SEEDS:
                raise ValueError(f"--seeds: the range {part} has more than {MAX_SEEDS} seeds")
            seeds.extend(range(first, last + 1))
        elif part.isdigit():
            seeds.append(int(part))
        else:
            raise ValueError(f"--seeds expects a range like 0-99 or a list like 0,3,7 of non-negative integers, "
                             f"got {part!r}")
    if len(seeds) > MAX_SEEDS:
        raise ValueError(f"--seeds: more than {MAX_SEEDS} seeds")
    if len(set(seeds)) != len(seeds):
        raise ValueError("--seeds: a seed is given twice")
    if any(s >= TRAINING_SEED_FLOOR for s in seeds):
        raise ValueError("--seeds must be below 2**62 (training seeds are >= 2**62)")
    return tuple(seeds)


def direct_suite(scenario: str, seeds: tuple[int, ...] | None = None) -> Suite:
    """The one-scenario suite of ``evaluate --scenario``: a library id or a scenario file, played on ``seeds``
    (default: the file's ``eval_seeds``, else seed 0).  Raises :class:`~.suites.SuiteError` for a bad file."""
    from .. import scenario as scenario_module

    try:
        loaded = scenario_module.load(scenario)
    except scenario_module.ScenarioError as exc:
        raise SuiteError(problems=exc.problems) from None
    chosen = tuple(seeds) if seeds else (loaded.eval_seeds or (0,))
    failed = failing_seeds(loaded, chosen)
    if failed:  # refused before the first episode rather than at the reset that raises
        raise SuiteError(describe(loaded, failed, len(chosen)))
    # a file of the library is its scenario id; any other file is recorded, so that `check` can compare its hash
    file = str(loaded.path.resolve()) if loaded.path is not None and not _in_scenario_library(loaded.path) else None
    # The suite's identity: what is played (the scenario's content, not where it lies) on which seeds.
    canonical = json.dumps({"scenario": loaded.id, "content_hash": loaded.content_hash, "seeds": list(chosen)},
                           sort_keys=True, separators=(",", ":"))
    return Suite(name=ADHOC, split=ADHOC, description=f"{loaded.id} on {len(chosen)} seed(s)",
                 entries=(SuiteEntry(loaded.id, chosen, None, PUBLIC_SEED_BASE, None, file),),
                 thumbnails=(loaded.id,),
                 content_hash=hashlib.sha256(_DIRECT_HASH_SALT + canonical.encode()).hexdigest(), path=None)


def _in_scenario_library(path: Path) -> bool:
    from ..resources import scenario_library

    try:
        path.resolve().relative_to(scenario_library().resolve())
    except (ValueError, FileNotFoundError):
        return False
    return True


def result_file_name(policy_name: str, suite: Suite) -> str:
    """``<policy>.<scenario-id>.json`` for the direct form, ``<policy>.<suite-name>.json`` for an adhoc suite."""
    return f"{policy_name}.{expected_stem(suite.name, [e.scenario_id for e in suite.entries])}.json"


def expected_stem(suite_name: str, scenario_ids) -> str:
    ids = sorted(set(scenario_ids))
    return ids[0] if suite_name == ADHOC and len(ids) == 1 else suite_name


def scenario_files(suite: Suite, out: str | os.PathLike) -> dict[str, str]:
    """``{scenario id: file}`` of the file entries, each relative to the result's folder (posix separators), so
    that a result moved with its scenarios still finds them; absolute when no relative path exists (another
    drive)."""
    folder = Path(out).resolve().parent
    found = {}
    for entry in suite.entries:
        if entry.scenario_file is None:
            continue
        try:
            found[entry.scenario_id] = Path(os.path.relpath(entry.scenario_file, folder)).as_posix()
        except ValueError:
            found[entry.scenario_id] = Path(entry.scenario_file).as_posix()
    return found


def problems(path: Path, result) -> list[str]:
    """What ``leaderboard check`` finds wrong with an adhoc result beyond what every result is checked for: its
    file name, and each scenario's content hash (a file's when the file is still reachable from the result's
    folder, the library's otherwise)."""
    from .. import scenario as scenario_module

    where = path.name
    found = []
    expected = f"{result.policy.name}.{expected_stem(result.suite.name, result.scenarios)}.json"
    if path.name != expected:
        form = "policy.scenario.json" if result.suite.name == ADHOC else "policy.suite.json"
        found.append(f"{where}: should be named {expected} (an adhoc result: {form})")
    for scenario_id, info in sorted(result.scenarios.items()):
        if info.file is None:
            try:
                now = scenario_module.load(scenario_id).content_hash
            except scenario_module.ScenarioError:
                found.append(f"{where}: scenario {scenario_id} is not in the library (and no file is recorded)")
                continue
            source = "the library's"
        else:
            file = Path(info.file)
            file = file if file.is_absolute() else path.resolve().parent / file
            if not file.is_file():
                continue  # the author's file is not here to compare: the result is checked on what remains
            try:
                now = scenario_module.load(file).content_hash
            except scenario_module.ScenarioError:
                found.append(f"{where}: scenario file {info.file} no longer loads (`marinetraffic scenario "
                             "validate` says why)")
                continue
            source = f"{info.file}'s"
        if now != info.content_hash:
            found.append(f"{where}: scenario {scenario_id} changed since this result was computed (content hash "
                         f"{info.content_hash[:12]}, {source} now {now[:12]}): re-evaluate")
    return found
