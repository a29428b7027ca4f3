"""Evaluation suites: which scenarios, on which seeds, a leaderboard entry is computed on.

A suite is a YAML file (``leaderboard/suites/NAME.yaml``) with a closed schema::

    name: public-v1                  # name-vN, the same as the file's stem
    split: public                    # public (anyone evaluates) or heldout (maintainers only, seeds from a salt)
    description: ...
    thumbnails: [head-on-v1, ...]    # scenarios whose trajectories the result file keeps for the page (optional)
    entries:
      - {scenario: head-on-v1, seeds: [0]}          # explicit seeds
      - {scenario: paper-static-v1, count: 10}      # a random scenario: `count` seeds
      - {scenario: imazu-13-v1, variants: 2}        # held-out only: 2 salted variants of a fixed scenario

A third split, ``adhoc``, is for scenario authors (:mod:`.adhoc`): its entries may also be scenario files (a path
ending in ``.yaml``/``.yml``, relative to the suite file), its name need not be its file's stem, and its results
never go on the leaderboard (``leaderboard check`` validates them, ``build`` leaves them out).  Seeds are drawn as
on the public split.  Library suites (``leaderboard/suites``) are public or held out, and named as their file.

The suite's seeds take precedence over a scenario file's own ``eval_seeds`` (issue 6).  Seeds of ``count``
entries are, on the public split, ``first_seed + i`` (default ``first_seed`` :data:`PUBLIC_SEED_BASE` =
1 000 000, the DQN baseline's held-out evaluation range, disjoint from its training seeds >= 2**62); on the held-out
split they are derived from a secret salt that only the leaderboard maintainers hold (:func:`heldout_seed`, a
sha256 of ``salt | suite | scenario | i`` mapped into [10**12, 2 * 10**12), disjoint from both), and a result
records only :func:`salt_digest`.  A held-out ``variants: N`` entry plays N salted variants of a fixed scenario
(:mod:`marinetraffic.scenario.variants`: the whole scene rotated, starts and speeds perturbed within small bounds,
every pair's COLREG situation kept), each keyed by its held-out seed, so a variant follows from (salt, suite,
scenario, index); a fixed scenario would otherwise be the same episode as on the public split.  A held-out suite
shows no thumbnails (its results carry aggregates only).  This follows the hidden-test-set practice of CARLA and nuPlan and MetaDrive's
disjoint train/test seed ranges (see ``reference/scoring.md``).

Every error names the file, line and column, through the scenario loader's marked YAML reader
(:mod:`marinetraffic.scenario.yamlio`).
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .. import resources
from ..scenario.errors import Problem, ScenarioError, format_field

SUITE_FORMAT_VERSION = 1
SUITE_ID_PATTERN = re.compile(r"^[a-z0-9]+(?:-[a-z0-9]+)*-v[1-9][0-9]*$")
PUBLIC_SEED_BASE = 1_000_000
"""First seed of a public ``count`` entry: the DQN baseline's held-out evaluation seeds start here too."""
TRAINING_SEED_FLOOR = 2 ** 62
"""Training episode seeds (``marinetraffic.baselines.dqn.train.episode_seed``) are all at or above this; suites
stay below."""
HELDOUT_SEED_BASE = 10 ** 12
HELDOUT_SEED_SPAN = 10 ** 12
_SALT_DIGEST_PREFIX = b"marinetraffic-heldout-salt-v1\n"
_SUITE_HASH_SALT = b"marinetraffic-suite-hash-v1\n"


class SuiteError(ValueError):
    """A suite file is invalid, unknown, or needs a salt it was not given.  ``problems`` lists every finding."""

    def __init__(self, message: str | None = None, *, path: Path | None = None, problems=()):
        problems = tuple(sorted(problems, key=lambda p: (p.line or 0, p.column or 0)))
        if message is not None:
            problems = (Problem(message, path),) + problems
        self.problems = problems or (Problem("invalid suite", path),)
        super().__init__("\n".join(str(p) for p in self.problems))


# ---- the schema ---------------------------------------------------------------------------------------------------

class _Closed(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class EntrySpec(_Closed):
    scenario: str = Field(description="a library scenario id (name-vN); in an adhoc suite also a scenario file "
                                      "(.yaml/.yml, relative to the suite file)")
    seeds: list[int] | None = Field(default=None, description="explicit episode seeds")
    count: int | None = Field(default=None, ge=1, le=100_000, description="number of seeds (random scenarios)")
    variants: int | None = Field(default=None, ge=1, le=10_000,
                                 description="held-out suites: number of salted variants of a fixed scenario")
    first_seed: int | None = Field(default=None, ge=0, description="first seed of a public count entry")

    @field_validator("seeds")
    @classmethod
    def _seeds(cls, seeds):
        if seeds is not None:
            if not seeds:
                raise ValueError("give at least one seed")
            if any(s < 0 or s >= TRAINING_SEED_FLOOR for s in seeds):
                raise ValueError(f"seeds must be in [0, 2**62) (training seeds are >= 2**62), got {seeds}")
            if len(set(seeds)) != len(seeds):
                raise ValueError(f"duplicate seeds in {seeds}")
        return seeds

    @model_validator(mode="after")
    def _one_source(self):
        if sum(x is not None for x in (self.seeds, self.count, self.variants)) != 1:
            raise ValueError("give one of 'seeds: [...]', 'count: N' or 'variants: N'")
        if self.first_seed is not None and self.count is None:
            raise ValueError("'first_seed' goes with 'count'")
        if self.first_seed is not None and self.first_seed + self.count > TRAINING_SEED_FLOOR:
            # The seeds first_seed .. first_seed + count - 1 must stay below the training range (>= 2**62).
            raise ValueError(f"seeds first_seed .. first_seed + count - 1 must be below 2**62 (training seeds are "
                             f">= 2**62), got first_seed {self.first_seed} with count {self.count}")
        return self


class SuiteFile(_Closed):
    format_version: Literal[1] = SUITE_FORMAT_VERSION
    name: str
    split: Literal["public", "heldout", "adhoc"]
    description: str
    thumbnails: list[str] = Field(default_factory=list, max_length=8)
    entries: list[EntrySpec] = Field(min_length=1)

    @field_validator("name")
    @classmethod
    def _name(cls, name):
        if not SUITE_ID_PATTERN.match(name):
            raise ValueError(f"a suite name is lower-case words and a version, like 'public-v1', got '{name}'")
        return name


# ---- the loaded suite ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Episode:
    """One episode of a suite: a scenario and a seed (the env reset seed and the policy's seed); ``variant``: the
    scenario is played as the salted variant keyed by the seed (:class:`marinetraffic.scenario.variants.VariantScenario`)."""

    scenario_id: str
    seed: int
    variant: bool = False
    scenario_file: str | None = None  # adhoc suites: the scenario file played (absolute), not the library's id

    @property
    def key(self) -> str:
        return f"{self.scenario_id}@{self.seed}"


@dataclass(frozen=True)
class SuiteEntry:
    scenario_id: str
    seeds: tuple[int, ...] | None
    count: int | None
    first_seed: int
    variants: int | None = None
    scenario_file: str | None = None  # adhoc suites: the scenario's file (absolute path), else a library id

    @property
    def episode_count(self) -> int:
        return len(self.seeds) if self.seeds is not None else (self.count or self.variants or 0)


@dataclass(frozen=True)
class Suite:
    """A validated suite.  ``episodes(salt)`` lists its (scenario, seed) pairs in a fixed order."""

    name: str
    split: str
    description: str
    entries: tuple[SuiteEntry, ...]
    thumbnails: tuple[str, ...]
    content_hash: str
    path: Path | None = None

    @property
    def version(self) -> int:
        # the direct form's suite is named `adhoc`, without a version: its results say version 1
        return int(self.name.rsplit("-v", 1)[1]) if "-v" in self.name else 1

    @property
    def scenario_ids(self) -> list[str]:
        return [e.scenario_id for e in self.entries]

    def episode_counts(self) -> dict[str, int]:
        """Episodes per scenario (known without the salt)."""
        return {e.scenario_id: e.episode_count for e in self.entries}

    def episodes(self, salt: str | None = None) -> list[Episode]:
        """Every episode in suite order.  A held-out suite needs the maintainers' ``salt``."""
        if self.split == "heldout" and not salt:
            raise SuiteError(f"suite '{self.name}' is held out: its seeds come from the maintainers' salt "
                             "(set MARINETRAFFIC_SALT); public suites need none", path=self.path)
        if self.split != "heldout" and salt:
            raise SuiteError(f"suite '{self.name}' is {self.split}: it takes no salt", path=self.path)
        episodes = []
        for entry in self.entries:
            if entry.seeds is not None:
                seeds = entry.seeds
            elif self.split == "heldout":
                n = entry.count if entry.count is not None else entry.variants
                seeds = tuple(heldout_seed(salt, self.name, entry.scenario_id, i) for i in range(n))
            else:
                seeds = tuple(entry.first_seed + i for i in range(entry.count))
            episodes.extend(Episode(entry.scenario_id, int(s), entry.variants is not None, entry.scenario_file)
                            for s in seeds)
        return episodes


def salt_digest(salt: str) -> str:
    """What a result records of the salt: a sha256 that identifies it without revealing it."""
    return hashlib.sha256(_SALT_DIGEST_PREFIX + salt.encode("utf-8")).hexdigest()


def heldout_seed(salt: str, suite: str, scenario_id: str, index: int) -> int:
    """The ``index``-th held-out seed of a scenario in a suite: sha256(salt | suite | scenario | index) mapped into
    [10**12, 2 * 10**12), so it is disjoint from public seeds (< 10**12 in practice) and training seeds (>= 2**62)."""
    digest = hashlib.sha256(f"{salt}|{suite}|{scenario_id}|{index}".encode("utf-8")).digest()
    return HELDOUT_SEED_BASE + int.from_bytes(digest[:8], "big") % HELDOUT_SEED_SPAN


# ---- loading ------------------------------------------------------------------------------------------------------

def _translate(error: dict) -> str:
    kind, loc, msg = error["type"], error["loc"], error["msg"]
    if kind == "missing":
        return f"missing required key '{loc[-1]}'"
    if kind == "extra_forbidden":
        model = EntrySpec if "entries" in loc else SuiteFile
        allowed = list(model.model_fields)
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return f"unknown key '{loc[-1]}'{hint} (allowed: {', '.join(allowed)})"
    text = msg.removeprefix("Value error, ").replace("Input should be", "expected")
    if kind != "value_error" and "input" in error:
        text += f", got {error['input']!r}"[:80]
    return text


def _clean_loc(loc) -> tuple:
    # pydantic adds the union branch ('list[int]', 'int') to locations; the document has no such level
    return tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or p in ("int", "str"))))


def loads_suite(text: str, path: str | Path | None = None, *, check_scenarios: bool = True) -> Suite:
    """Load a suite from YAML text.  With ``check_scenarios`` every entry must name a library scenario, ``count``
    only random ones, and thumbnails only scenarios of the suite."""
    from ..scenario import yamlio

    path = Path(path) if path is not None else None
    if not text.strip():
        raise SuiteError("empty file: expected a mapping with name, split, description, entries", path=path)
    try:
        data, marks = yamlio.parse_yaml(text, path)
    except ScenarioError as exc:
        raise SuiteError(problems=exc.problems) from None

    def problem(loc, message) -> Problem:
        loc = tuple(loc)
        while loc not in marks and loc:
            loc = loc[:-1]
        line, column = marks.get(loc, (None, None))
        return Problem(message, path, line, column, format_field(loc) or None)

    if not isinstance(data, dict):
        raise SuiteError(problems=[problem((), f"expected a mapping at the top level, got {type(data).__name__}")])
    try:
        spec = SuiteFile.model_validate(data)
    except ValidationError as exc:
        found = [problem(_clean_loc(e["loc"]), _translate(e)) for e in exc.errors()]
        unique = list({(p.line, p.column, p.message): p for p in found}.values())
        raise SuiteError(problems=unique) from None

    problems: list[Problem] = []
    # Suites bound for the leaderboard are named as their file; an adhoc suite is its author's (any file name).
    if path is not None and path.stem != spec.name and spec.split != "adhoc":
        problems.append(problem(("name",), f"the name '{spec.name}' must match the file name '{path.stem}'"))
    if spec.split == "adhoc" and path is not None and _in_library(path):
        problems.append(problem(("split",), "a library suite is 'public' or 'heldout'; 'adhoc' is for suites of "
                                            "your own, outside leaderboard/suites"))
    seen: dict[str, int] = {}
    for i, entry in enumerate(spec.entries):
        if is_scenario_file(entry.scenario) and spec.split != "adhoc":
            problems.append(problem(("entries", i, "scenario"),
                                    f"'{entry.scenario}' is a scenario file: a suite of scenario files is ad hoc "
                                    "(its results never go on the leaderboard): write 'split: adhoc'"))
        if entry.scenario in seen:
            problems.append(problem(("entries", i, "scenario"),
                                    f"scenario '{entry.scenario}' is already listed in entries[{seen[entry.scenario]}]"
                                    "; put all its seeds in one entry"))
        seen.setdefault(entry.scenario, i)
        if spec.split == "heldout" and entry.seeds is not None:
            problems.append(problem(("entries", i, "seeds"), "a held-out suite publishes no seeds: use 'count: N' "
                                                             "(seeds are derived from the maintainers' salt)"))
        if spec.split == "heldout" and entry.first_seed is not None:
            problems.append(problem(("entries", i, "first_seed"), "a held-out suite derives its seeds from the salt"))
        if spec.split != "heldout" and entry.variants is not None:
            problems.append(problem(("entries", i, "variants"), f"salted variants are for held-out suites; a "
                                                                f"{spec.split} suite lists the fixed scenario with "
                                                                "'seeds: [0]'"))
    if spec.split == "heldout" and spec.thumbnails:
        problems.append(problem(("thumbnails",), "a held-out suite shows no thumbnails (its results carry "
                                                 "aggregates only)"))
    files: dict[int, tuple[str, str]] = {}  # entry index -> (scenario id, absolute file) of file entries
    if check_scenarios:
        files = _check_scenarios(spec, problem, problems, path)
    ids = {sid for sid, _ in files.values()}
    for j, scenario_id in enumerate(spec.thumbnails):
        if scenario_id not in seen and scenario_id not in ids:
            problems.append(problem(("thumbnails", j), f"thumbnail scenario '{scenario_id}' is not in the suite"))
    if problems:
        raise SuiteError(problems=problems)

    data = spec.model_dump(mode="json")
    for entry in data["entries"]:
        if entry["variants"] is None:
            del entry["variants"]  # suites without variants keep the hash they had before the key existed
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return Suite(
        name=spec.name, split=spec.split, description=spec.description.strip(),
        entries=tuple(SuiteEntry(files[i][0] if i in files else e.scenario,
                                 tuple(e.seeds) if e.seeds is not None else None, e.count,
                                 e.first_seed if e.first_seed is not None else PUBLIC_SEED_BASE, e.variants,
                                 files[i][1] if i in files else None)
                      for i, e in enumerate(spec.entries)),
        thumbnails=tuple(spec.thumbnails),
        content_hash=hashlib.sha256(_SUITE_HASH_SALT + canonical.encode()).hexdigest(),
        path=path)


def is_scenario_file(text: str) -> bool:
    """A suite entry (or ``--scenario``) that names a file rather than a library id."""
    return Path(text).suffix in (".yaml", ".yml") or "/" in text or "\\" in text


def _in_library(path: Path) -> bool:
    try:
        return path.resolve().parent == suite_folder().resolve()
    except FileNotFoundError:
        return False


def _check_file_entry(spec: SuiteFile, i: int, entry: EntrySpec, problem, problems: list[Problem],
                      path: Path | None) -> tuple[str, str] | None:
    """Load a file entry of an adhoc suite (relative to the suite's folder): its (scenario id, absolute path)."""
    from .. import scenario as scenario_module

    file = Path(entry.scenario)
    if not file.is_absolute():
        file = (path.parent if path is not None else Path.cwd()) / file
    try:
        loaded = scenario_module.load(file)
    except ScenarioError as exc:
        problems.append(problem(("entries", i, "scenario"), f"scenario file '{entry.scenario}' is invalid:"))
        problems.extend(exc.problems)  # each names the scenario file, its line and field
        return None
    if entry.count is not None and not loaded.is_random:
        problems.append(problem(("entries", i, "count"), f"scenario '{loaded.id}' ({entry.scenario}) has no "
                                                         "randomness: list the seeds explicitly (e.g. 'seeds: [0]')"))
    elif entry.count is not None or entry.seeds is not None:  # an author's file: every seed it will play, drawn now
        from ..scenario.sampling import describe, failing_seeds

        first = entry.first_seed if entry.first_seed is not None else PUBLIC_SEED_BASE
        seeds = entry.seeds if entry.seeds is not None else range(first, first + entry.count)
        failed = failing_seeds(loaded, seeds)
        if failed:
            problems.append(problem(("entries", i, "scenario"), describe(loaded, failed, len(seeds))))
    return loaded.id, str(file.resolve())


def _check_scenarios(spec: SuiteFile, problem, problems: list[Problem],
                     path: Path | None = None) -> dict[int, tuple[str, str]]:
    from .. import scenario as scenario_module

    known = set(scenario_module.library_ids())
    files: dict[int, tuple[str, str]] = {}
    played: dict[str, int] = {}  # scenario id -> first entry: a file and a library id may not share an id
    for i, entry in enumerate(spec.entries):
        if spec.split == "adhoc" and is_scenario_file(entry.scenario):
            found = _check_file_entry(spec, i, entry, problem, problems, path)
            if found is not None:
                files[i] = found
                if found[0] in played and spec.entries[played[found[0]]].scenario != entry.scenario:
                    problems.append(problem(("entries", i, "scenario"),
                                            f"scenario id '{found[0]}' is also played by entries[{played[found[0]]}]:"
                                            " results name scenarios by id, so each id may appear once"))
                played.setdefault(found[0], i)
            continue
        if is_scenario_file(entry.scenario):
            continue  # a file in a public or held-out suite: reported with the advice to make it adhoc
        if entry.scenario in played and entry.scenario not in {e.scenario for e in spec.entries[:i]}:
            problems.append(problem(("entries", i, "scenario"),
                                    f"scenario id '{entry.scenario}' is also played by entries[{played[entry.scenario]}]"
                                    ": results name scenarios by id, so each id may appear once"))
        played.setdefault(entry.scenario, i)
        if entry.scenario not in known:
            close = difflib.get_close_matches(entry.scenario, sorted(known), n=2)
            hint = f"; did you mean {', '.join(close)}?" if close else "; `marinetraffic scenario list` shows them"
            problems.append(problem(("entries", i, "scenario"), f"no scenario '{entry.scenario}' in the library{hint}"))
            continue
        if entry.count is not None and not _is_random(entry.scenario):
            problems.append(problem(("entries", i, "count"),
                                    f"scenario '{entry.scenario}' has no randomness: every seed gives the same "
                                    "episode; list the seeds explicitly (e.g. 'seeds: [0]')"
                                    + (" or use 'variants: N'" if spec.split == "heldout" else "")))
        if entry.variants is not None and _is_random(entry.scenario):
            problems.append(problem(("entries", i, "variants"),
                                    f"scenario '{entry.scenario}' is random: give 'count: N' salted seeds"))
    return files


@lru_cache(maxsize=None)
def _is_random(scenario_id: str) -> bool:
    from .. import scenario as scenario_module

    return scenario_module.load(scenario_id).is_random


def suite_folder() -> Path:
    """The built-in suites: ``leaderboard/suites`` in a checkout; ``marinetraffic._suites`` in a wheel."""
    return resources.suite_library()


def suite_ids() -> list[str]:
    try:
        folder = suite_folder()
    except FileNotFoundError:
        return []
    return sorted(p.stem for p in folder.glob("*.yaml"))


def newest_suite(family: str) -> str | None:
    """The newest built-in suite of a family (``newest_suite("public")`` -> ``public-v2``), None if there is none."""
    versions = [(int(i.rsplit("-v", 1)[1]), i) for i in suite_ids() if i.rsplit("-v", 1)[0] == family]
    return max(versions)[1] if versions else None


def load_suite(name_or_path: str | Path) -> Suite:
    """A built-in suite by name (``public-v1``) or a suite YAML file."""
    candidate = Path(name_or_path)
    if isinstance(name_or_path, Path) or candidate.suffix in (".yaml", ".yml") or "/" in str(name_or_path):
        path = candidate
    else:
        known = suite_ids()
        if name_or_path not in known:
            close = difflib.get_close_matches(str(name_or_path), known, n=2)
            hint = f"; did you mean {', '.join(close)}?" if close else f"; known suites: {', '.join(known) or 'none'}"
            raise SuiteError(f"no suite '{name_or_path}'{hint}")
        path = suite_folder() / f"{name_or_path}.yaml"
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise SuiteError(f"cannot read the file: {exc.strerror or exc}", path=path) from None
    except UnicodeDecodeError as exc:
        raise SuiteError(f"the file is not UTF-8 text ({exc.reason})", path=path) from None
    return loads_suite(text, path)
