"""Scenario files -> :class:`Scenario` (validated, immutable) -> ``sample(seed)`` -> ScenarioInstance.

Loading runs every check that can be made before a simulation: YAML syntax (safe loader, positions recorded),
the closed schema (:mod:`.schema`), then the checks across fields (ids, names, controls, tracks, agents), and
finally a compile of the file (of each default evaluation seed, or seed 0, when it is random) for the checks that
need numbers (:mod:`.compile`).  Any problem raises :class:`~marinetraffic.scenario.errors.ScenarioError`.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ValidationError

from ..resources import scenario_library
from . import compiled as c
from . import generate
from .compile import compile_instance
from .errors import Problem, ScenarioError, format_field
from .quantities import Expr
from .schema import (GENERATOR_NAMES, SUPPORTED_FORMATS, HeadingExpr, PointExpr, ScenarioFile, UnitsSpec, allowed_keys,
                     model_at)
from ..confined import shown_cell
from .tracks import RawTrack, TrackError, read_track

ID_PATTERN = re.compile(r"^[a-z0-9]+(?:-[a-z0-9]+)*-v[1-9][0-9]*$")
SUFFIXES = (".yaml", ".yml")
_HASH_SALT = b"marinetraffic-scenario-hash-v1\n"


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario file.  ``sample(seed)`` draws one compiled episode definition."""

    id: str
    family: str
    description: str
    tags: tuple[str, ...]
    path: Path | None
    content_hash: str
    eval_seeds: tuple[int, ...]
    agents: tuple[str, ...]
    is_random: bool
    reference_ship: str
    spec: ScenarioFile = field(repr=False)
    _marks: dict = field(repr=False, default_factory=dict)
    _tracks: dict = field(repr=False, default_factory=dict)
    _fixed: dict = field(repr=False, default_factory=dict)  # a fixed file's one (immutable) instance, compiled once

    @property
    def vessel_count(self) -> str:
        """Number of vessels as shown by ``scenario list`` (a range for generators)."""
        fixed = len(self.spec.vessels)
        chosen = self.spec.generator.chosen() if self.spec.generator is not None else None
        if chosen is None:
            return str(fixed)
        key, params = chosen
        if key == "paper-dynamic":
            return f"{fixed + 1 + params.count[0]}-{fixed + 1 + params.count[1]}"
        return str(fixed + len(generate.vessel_names(key, params)))

    def locate(self, loc) -> tuple[int | None, int | None]:
        return _locate(self._marks, loc)

    def sample(self, seed: int | None = None) -> c.ScenarioInstance:
        """One episode definition.  Same seed -> identical instance; a file without randomness ignores the seed.
        ``seed=None`` on a random file draws fresh entropy and records it as the instance's seed."""
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
            raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
        if seed is not None:
            seed = int(seed)
        if not self.is_random:
            seed = None  # nothing to draw: every seed gives the same instance
            if "instance" in self._fixed:  # instances are frozen: a reset need not compile (and check) again
                return self._fixed["instance"]
        elif seed is None:
            seed = int(np.random.SeedSequence().entropy)
        instance = compile_instance(self.spec, scenario_id=self.id, family=self.family,
                                    content_hash=self.content_hash, reference_ship=self.reference_ship,
                                    tracks=self._tracks, seed=seed, random=self.is_random, locate=self.locate,
                                    path=self.path)
        if not self.is_random:
            self._fixed["instance"] = instance
        return instance


def _locate(marks: dict, loc) -> tuple[int | None, int | None]:
    loc = tuple(loc)
    while loc not in marks and loc:
        loc = loc[:-1]
    return marks.get(loc, (None, None))


def _shown(value) -> str:
    text = f"'{value}'" if isinstance(value, (str, int, float)) and not isinstance(value, bool) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _translate(error: dict) -> str:
    kind, loc, msg = error["type"], error["loc"], error["msg"]
    if kind == "missing":
        return f"missing required key '{loc[-1]}'"
    if kind == "extra_forbidden":
        key = str(loc[-1])
        model = model_at(loc)
        if model is None:
            return f"unknown key '{key}'"
        allowed = allowed_keys(model)
        close = difflib.get_close_matches(key, allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return f"unknown key '{key}'{hint} (allowed: {', '.join(allowed)})"
    if kind == "value_error":
        return msg.removeprefix("Value error, ")
    if kind == "model_type" or kind == "dict_type":
        return f"expected a mapping (key: value), got {_shown(error.get('input'))}"
    if kind == "list_type":
        return f"expected a list, got {_shown(error.get('input'))}"
    text = msg.replace("Input should be", "expected").replace("String should", "the text should")
    text = text.replace("List should", "the list should").replace("Value should", "the value should")
    return f"{text[0].lower()}{text[1:]}, got {_shown(error.get('input'))}"


def _walk_random(value) -> bool:
    if isinstance(value, Expr):
        return value.is_random
    if isinstance(value, (PointExpr, HeadingExpr)):
        return value.is_random
    if isinstance(value, BaseModel):
        return any(_walk_random(getattr(value, name)) for name in type(value).model_fields)
    if isinstance(value, (list, tuple)):
        return any(_walk_random(v) for v in value)
    return False


def content_hash(data, tracks: dict[int, RawTrack]) -> str:
    """sha256 of the file's canonical content: the parsed YAML as sorted JSON (comments, layout, key order and
    quoting do not matter) plus the bytes of every replay track it uses."""
    digest = hashlib.sha256(_HASH_SALT)
    digest.update(json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=True, default=str).encode())
    for index in sorted(tracks):
        digest.update(f"\ntrack {index} {tracks[index].sha256}".encode())
    return digest.hexdigest()


def _library_family(path: Path | None) -> str | None:
    if path is None:
        return None
    try:
        relative = path.resolve().relative_to(scenario_library().resolve())
    except (ValueError, FileNotFoundError):
        return None
    return relative.parts[0] if len(relative.parts) > 1 else None


def loads(text: str, path: str | Path | None = None, *, base_dir: str | Path | None = None) -> Scenario:
    """Load a scenario from YAML text.  ``path`` (for messages, the id check and the family) and ``base_dir``
    (where replay track files are found; default: the path's folder, else the working directory) are optional."""
    from .yamlio import parse_yaml

    path = Path(path) if path is not None else None
    base = Path(base_dir) if base_dir is not None else (path.parent if path is not None else Path.cwd())
    data, marks = parse_yaml(text, path)

    def problem(loc, message) -> Problem:
        line, column = _locate(marks, loc)
        return Problem(message, path, line, column, format_field(loc) or None)

    if not isinstance(data, dict):
        raise ScenarioError(problems=[problem((), "expected a mapping with id, description, vessels, ... at the "
                                                   f"top level, got {type(data).__name__}")])
    version = data.get("format_version")
    if version is not None and (type(version) is not int or version not in SUPPORTED_FORMATS):
        raise ScenarioError(problems=[problem(("format_version",), f"unsupported format_version {version!r}; "
                                                                   "this marinetraffic reads "
                                                                   + " and ".join(map(str, SUPPORTED_FORMATS)))])

    defaults: dict[str, str] = {}
    raw_units = data.get("units")
    try:
        if raw_units is not None:
            parsed = UnitsSpec.model_validate(raw_units)
            defaults = {k: v for k, v in parsed.model_dump().items() if v is not None}
        spec = ScenarioFile.model_validate(data, context={"units": defaults})
    except ValidationError as exc:
        prefix = ("units",) if raw_units is not None and not defaults and exc.title == "UnitsSpec" else ()
        problems = [problem(prefix + tuple(e["loc"]), _translate(e)) for e in exc.errors()]
        raise ScenarioError(problems=_dedupe(problems)) from None

    problems: list[Problem] = []
    tracks: dict[int, RawTrack] = {}
    family, reference_ship, agents = _cross_checks(spec, path, base, problem, problems, tracks)
    if problems:
        raise ScenarioError(problems=problems)

    scenario = Scenario(
        id=spec.id, family=family, description=spec.description.strip(), tags=tuple(spec.tags), path=path,
        content_hash=content_hash(data, tracks), eval_seeds=tuple(spec.eval_seeds), agents=agents,
        is_random=(spec.generator is not None or _walk_random(spec)
                   or (spec.environment.wind is not None and spec.environment.wind.gusts)),  # gusts: seeded
        reference_ship=reference_ship, spec=spec,
        _marks=marks, _tracks=tracks)
    # Checks that need numbers: the file itself, or its default evaluation seeds (seed 0 without any).
    for seed in (scenario.eval_seeds or (0,)) if scenario.is_random else (None,):
        scenario.sample(seed)
    return scenario


def _dedupe(problems: list[Problem]) -> list[Problem]:
    seen, result = set(), []
    for p in problems:
        key = (p.line, p.column, p.field, p.message)
        if key not in seen:
            seen.add(key)
            result.append(p)
    return result


def _cross_checks(spec: ScenarioFile, path, base: Path, problem, problems, tracks):
    def fail(loc, message):
        problems.append(problem(loc, message))

    if not ID_PATTERN.match(spec.id):
        fail(("id",), f"expected an id 'name-vN' (lower-case words joined by '-', then a version, e.g. "
                      f"'head-on-v1'), got '{spec.id}'")
    elif path is not None and path.stem != spec.id:
        fail(("id",), f"the file name must be the id: '{spec.id}.yaml', got '{path.name}'")
    if path is not None and path.suffix not in SUFFIXES:
        fail((), f"a scenario file ends in .yaml or .yml, got '{path.name}'")

    folder = _library_family(path)
    if spec.family is not None and folder is not None and spec.family != folder:
        fail(("family",), f"family '{spec.family}' differs from its library folder '{folder}'")
    family = spec.family or folder or "custom"

    if len(set(spec.eval_seeds)) != len(spec.eval_seeds):
        fail(("eval_seeds",), "evaluation seeds must be distinct")
    if len(set(spec.tags)) != len(spec.tags):
        fail(("tags",), "tags must be distinct")
    t = spec.termination
    if t.max_steps is not None and t.time_limit is not None:
        fail(("termination", "time_limit"), "give max_steps or time_limit, not both")

    waves = spec.environment.waves
    if waves is not None and (waves.peak_period is None) == (waves.steepness is None):
        fail(("environment", "waves"), "give the waves exactly one of 'peak_period' (e.g. 9 s) or 'steepness' "
                                       "(2 pi Hs / (g Tp^2), e.g. 0.04)")

    for i, ob in enumerate(spec.obstacles):
        if (ob.circle is None) == (ob.polygon is None):
            fail(("obstacles", i), "an obstacle is exactly one of 'circle: {centre: [x, y], radius: r}' or "
                                   "'polygon: [[x, y], ...]'")

    names: dict[str, int] = {}
    chosen = spec.generator.chosen() if spec.generator is not None else None
    generated_agents: tuple[str, ...] = ()
    if spec.generator is not None:
        given = [k for k in GENERATOR_NAMES if getattr(spec.generator, k.replace("-", "_"))]
        if len(given) != 1:
            fail(("generator",), f"name exactly one generator: {', '.join(GENERATOR_NAMES)}")
        if chosen is not None:
            key, params = chosen
            generated_agents = generate.agent_names(key, params)
            for name in generate.vessel_names(key, params):
                names[name] = -1

    for i, v in enumerate(spec.vessels):
        loc = ("vessels", i)
        if v.name in names:
            where = "the generator" if names[v.name] < 0 else f"vessels[{names[v.name]}]"
            fail(loc + ("name",), f"duplicate vessel name '{v.name}' (also {where})")
        else:
            names[v.name] = i
        _control_checks(v, loc, fail)
        if v.control == c.CONTROL_REPLAY and v.track is not None:
            _read_track(v, i, loc, base, fail, tracks)

    agents = generated_agents + tuple(v.name for v in spec.vessels if v.control == c.CONTROL_AGENT)
    if not agents:
        fail(("vessels",), "no agent vessel: at least one vessel needs 'control: agent' (the ship the policy "
                           "under test steers)")
    if spec.reference_ship is not None:
        reference = spec.reference_ship
    elif chosen is not None:
        reference = chosen[1].type
    else:
        reference = next((v.type for v in spec.vessels if v.control == c.CONTROL_AGENT), "kcs")
    return family, reference, agents


_NEEDS = {
    c.CONTROL_AGENT: ("position", "heading", "speed", "route"),
    c.CONTROL_AUTOPILOT: ("position", "heading", "speed", "route"),
    c.CONTROL_CONSTANT: ("position", "heading", "speed"),
    c.CONTROL_REPLAY: ("track",),
}
_ALLOWED = {
    c.CONTROL_AGENT: {"position", "heading", "speed", "route"},
    c.CONTROL_AUTOPILOT: {"position", "heading", "speed", "route", "avoid"},
    c.CONTROL_CONSTANT: {"position", "heading", "speed", "radius"},
    c.CONTROL_REPLAY: {"track", "radius"},
}
_WHY = {
    "route": "it has no route to follow",
    "avoid": "only autopilot ships use the collision avoider",
    "radius": "only constant and replay ships can be circles",
    "track": "only replay ships follow a track",
    "position": "a replay ship starts where its track is at the episode start",
    "heading": "a replay ship's heading comes from its track",
    "speed": "a replay ship's speed comes from its track",
}


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def _control_checks(v, loc, fail) -> None:
    for key in _NEEDS[v.control]:
        value = getattr(v, key)
        if value is None or (key == "route" and not value):
            what = "at least one waypoint" if key == "route" else f"'{key}'"
            fail(loc + ((key,) if key in v.model_fields_set else ()),
                 f"{_article(v.control)} {v.control} vessel needs {what}")
    for key in ("route", "avoid", "radius", "track", "position", "heading", "speed"):
        if key in v.model_fields_set and key not in _ALLOWED[v.control]:
            value = getattr(v, key)
            if key == "route" and not value:
                continue
            fail(loc + (key,), f"'{key}' is not used by {_article(v.control)} {v.control} vessel ({_WHY[key]})")


def _read_track(v, index, loc, base: Path, fail, tracks) -> None:
    spec = v.track
    file = Path(spec.file)
    if file.suffix.lower() != ".csv":
        fail(loc + ("track", "file"), f"a track is a .csv file, got {shown_cell(spec.file)}")
        return
    full = file if file.is_absolute() else base / file
    try:
        # Only inside the scenario's folder or the library (whose files share ../tracks/): see confined.py.
        raw = read_track(full, roots=(base, scenario_library()))
    except TrackError as exc:
        fail(loc + ("track", "file"), str(exc))
        return
    if raw.kind == "latlon" and spec.origin is None:
        fail(loc + ("track",), "a lat/lon track needs 'origin: {lat: .. deg, lon: .. deg}' for the local frame")
    if raw.kind == "xy" and spec.origin is not None:
        fail(loc + ("track", "origin"), "the track is in x_m/y_m (the scenario frame): remove 'origin'")
    tracks[index] = raw


def load(path_or_id: str | Path) -> Scenario:
    """Load a scenario file, or a library scenario by id (``head-on-v1``)."""
    path = _resolve(path_or_id)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", path=path) from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"the file is not UTF-8 text ({exc.reason} at byte {exc.start})", path=path) from None
    return loads(text, path)


def _resolve(path_or_id: str | Path) -> Path:
    if isinstance(path_or_id, Path):
        return path_or_id
    if not isinstance(path_or_id, str):
        raise ScenarioError(f"expected a scenario id or a path, got {type(path_or_id).__name__}")
    candidate = Path(path_or_id)
    if candidate.suffix in SUFFIXES or "/" in path_or_id or "\\" in path_or_id or candidate.exists():
        return candidate
    matches = sorted(p for suffix in SUFFIXES for p in scenario_library().rglob(f"{path_or_id}{suffix}"))
    if len(matches) == 1:
        return matches[0]
    if len(matches) > 1:
        raise ScenarioError(f"scenario id '{path_or_id}' is ambiguous in the library: "
                            + ", ".join(str(m) for m in matches))
    known = library_ids()
    from ..names import did_you_mean

    close = did_you_mean(path_or_id, known)
    hint = f"; {close}" if close else "; `marinetraffic scenario list` shows them"
    raise ScenarioError(f"no scenario '{path_or_id}' in the library{hint}")


def library_files() -> list[Path]:
    root = scenario_library()
    return sorted(p for suffix in SUFFIXES for p in root.rglob(f"*{suffix}"))


def library_ids() -> list[str]:
    return sorted(p.stem for p in library_files())


def library() -> list[Scenario]:
    """Every scenario of the built-in library, sorted by id."""
    return sorted((load(p) for p in library_files()), key=lambda s: s.id)
