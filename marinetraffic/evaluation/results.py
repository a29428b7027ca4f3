"""Result files: one JSON file per (policy, suite), validated by a closed pydantic model.

A result carries everything the leaderboard shows and everything needed to audit it: the package version and git
commit that computed it, the behaviour fingerprint of that code (:func:`marinetraffic.evaluation.golden.fingerprint`,
the golden-rollout digest: ``leaderboard check`` recomputes it and refuses a result whose simulation has changed
since), the score and metrics versions, the suite (name, version, split, its hash, and for a
held-out suite only sha256 of the salt), every scenario's content hash and family, the episodes (scenario, seed),
the policy (name, version, whether it is privileged, its modes and any observation options), one row per agent
ship and episode (:meth:`marinetraffic.evaluation.metrics.AgentResult.to_dict`), the aggregate
(:func:`marinetraffic.evaluation.metrics.aggregate`) and small downsampled trajectories of a few scenarios, so that
the page builder needs JSON only and never runs anything.

Format 2 (0.2).  ``behaviour_fingerprint`` is required.  A held-out result (``suite.split == "heldout"``) carries
aggregates only: no ``episodes`` (seeds), no ``rows``, no ``thumbnails``; its ``aggregate`` is computed from the
rows in memory, and ``aggregate.counts`` says how many episodes and rows it summarises.  A public result carries
all three as in format 1, and names its compact records (``compact_records``: the file beside it and its sha256,
:mod:`.compact`), from which ``leaderboard check`` replays every episode; a held-out result may not.  An adhoc result (``suite.split == "adhoc"``, :mod:`.adhoc`) is a public one that the
leaderboard never shows: a scenario author's own suite or ``evaluate --scenario``; its scenarios may be files
(``scenarios.<id>.file``, relative to the result's folder), each with its content hash.  Format 1 files (no fingerprint; held-out results that publish their seeds) are refused
with the advice to re-evaluate.

The JSON schema exported from :class:`ResultFile` is committed as ``leaderboard/result.schema.json``
(:func:`json_schema`; a test regenerates and compares it).  :func:`load_result` refuses a malformed file with the
reason (:class:`ResultError`): JSON syntax, NaN/Infinity (not JSON), a schema violation with its field path, or an
inconsistency across fields (rows that do not cover exactly the listed episodes, a row whose family disagrees with
its scenario, a held-out result without a salt digest...).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..files import atomic_write_text
from ..policies import OBSERVATION_OPTIONS

ObservationOption = Literal[OBSERVATION_OPTIONS]  # type: ignore[valid-type]

RESULT_FORMAT = "marinetraffic-result"
RESULT_FORMAT_VERSION = 2
MAX_RESULT_BYTES = 50_000_000
THUMBNAIL_POINTS = 48
"""Samples kept per ship trajectory in a thumbnail (enough for a 200 px drawing)."""
THUMBNAIL_REACH_M = 1.0e7
"""|coordinate| of anything a thumbnail may draw: ten times the scenario bound (:data:`marinetraffic.scenario.bounds.
MAX_COORDINATE_M`), room for a ship that sails on from the edge; 1e308 m would overflow the page's arithmetic."""
MAX_HULL_M = 1.0e4
"""A hull or obstacle size a thumbnail may draw (10 km)."""

_SHA256 = r"^[0-9a-f]{64}$"


class ResultError(ValueError):
    """A result file is malformed or inconsistent; the message says where and why."""


class _Closed(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SuiteInfo(_Closed):
    name: str = Field(pattern=r"^(?:adhoc|[a-z0-9]+(?:-[a-z0-9]+)*-v[1-9][0-9]*)$",
                      description="the suite's name; 'adhoc' for `evaluate --scenario` (no suite file)")
    version: int = Field(ge=1)
    split: Literal["public", "heldout", "adhoc"] = Field(
        description="adhoc: a scenario author's own evaluation (never on the leaderboard)")
    content_hash: str = Field(pattern=_SHA256, description="sha256 of the suite file's canonical content")
    salt_sha256: str | None = Field(default=None, pattern=_SHA256,
                                    description="held-out suites: sha256 identifying the maintainers' salt")


class PolicyInfo(_Closed):
    spec: str = Field(description="what was given to --policy: a registered name or module:factory")
    name: str = Field(min_length=1, max_length=80)
    version: str = Field(min_length=1, max_length=80)
    privileged: bool = Field(description="reads ground truth (infos['nav']) beyond its observation")
    observation: str
    action: str
    options: dict[str, str | int | float | bool | None] = Field(
        default_factory=dict, description="keyword options given to the policy factory (--policy-option KEY=VALUE)")
    # left out when absent, so that the results of policies that declare none keep their bytes
    observation_options: dict[ObservationOption, str | int | float | bool] | None = Field(
        default=None, exclude_if=lambda v: v is None,
        description="env options the policy declares that change only its observations (e.g. rays); the env "
                    "was built with them, and replays build it so")

    @model_validator(mode="after")
    def _declared_options_not_empty(self):
        if self.observation_options == {}:
            raise ValueError("observation_options is empty: leave it out when the policy declares none")
        return self


class ScenarioInfo(_Closed):
    family: str
    content_hash: str = Field(pattern=_SHA256)
    # left out when absent, so that a public result's bytes are those of a reader without the field
    file: str | None = Field(default=None, max_length=1000, exclude_if=lambda v: v is None,
                             description="adhoc results: the scenario file played, relative to the result file's "
                                         "folder (absent: the library scenario of that id)")


class EpisodeInfo(_Closed):
    scenario_id: str
    seed: int = Field(ge=0)


class ResultRow(BaseModel):
    """One agent ship in one episode: ``AgentResult.to_dict()``.  The fields the leaderboard reads are required
    and typed; the metrics module may add more (they are kept as they are)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    agent: str
    scenario_id: str
    family: str
    seed: int = Field(ge=0)
    end: str
    success: bool
    collision: bool
    score: float = Field(ge=0.0, le=100.0)


class ShipTrack(_Closed):
    name: str
    control: str
    length_m: float = Field(ge=0.0)
    beam_m: float = Field(ge=0.0)
    radius_m: float | None = Field(default=None, ge=0.0, description="circular obstacles: their radius")
    end: str | None = Field(default=None, description="agents: how they ended")
    xy_m: list[tuple[float, float]] = Field(min_length=1, max_length=4 * THUMBNAIL_POINTS)
    t_s: list[float] | None = Field(default=None, max_length=4 * THUMBNAIL_POINTS,
                                    description="the time of each xy_m sample (0.1 s), for the page's replay; "
                                                "absent in results written before it was kept")
    heading_rad: float = Field(description="the last heading, to draw the hull")

    @model_validator(mode="after")
    def _one_time_per_sample(self):
        if self.t_s is not None:
            if len(self.t_s) != len(self.xy_m):
                raise ValueError(f"ship '{self.name}': t_s has {len(self.t_s)} values for {len(self.xy_m)} xy_m "
                                 "samples")
            if any(b < a for a, b in zip(self.t_s, self.t_s[1:])):
                raise ValueError(f"ship '{self.name}': t_s goes back in time")
        return self


class Thumbnail(_Closed):
    scenario_id: str
    seed: int = Field(ge=0)
    extent_m: tuple[float, float, float, float] = Field(description="x_min, x_max, y_min, y_max")
    ships: list[ShipTrack]
    routes_m: dict[str, list[tuple[float, float]]]
    circles_m: list[tuple[float, float, float]]
    polygons_m: list[list[tuple[float, float]]]

    @model_validator(mode="after")
    def _sane_extent(self):
        x0, x1, y0, y1 = self.extent_m
        if not all(math.isfinite(v) and abs(v) <= THUMBNAIL_REACH_M for v in self.extent_m):
            raise ValueError(f"thumbnail {self.scenario_id}: extent_m beyond {THUMBNAIL_REACH_M:g} m (no scenario "
                             "within bounds reaches there)")
        if x0 > x1 or y0 > y1:
            raise ValueError(f"thumbnail {self.scenario_id}: extent_m has a minimum above its maximum")
        slack = 0.2  # every value is rounded to 0.1 m, the extent from the unrounded points
        points = [p for ship in self.ships for p in ship.xy_m] + [p for r in self.routes_m.values() for p in r] \
            + [p for poly in self.polygons_m for p in poly]
        points += [(x + sx * r, y + sy * r) for x, y, r in self.circles_m for sx, sy in ((-1, -1), (1, 1))]
        for x, y in points:
            if not (x0 - slack <= x <= x1 + slack and y0 - slack <= y <= y1 + slack):
                raise ValueError(f"thumbnail {self.scenario_id}: a point lies outside extent_m")
        for ship in self.ships:
            sizes = [ship.length_m, ship.beam_m] + ([ship.radius_m] if ship.radius_m is not None else [])
            if any(v > MAX_HULL_M for v in sizes) or not math.isfinite(ship.heading_rad) \
                    or abs(ship.heading_rad) > math.pi + 1e-3:  # written wrapped, rounded to 1e-4
                raise ValueError(f"thumbnail {self.scenario_id}: ship '{ship.name}' has an absurd size or heading")
        return self


class CompactInfo(_Closed):
    """The compact records of a public result (:mod:`.compact`): the file beside it and its sha256."""

    file: str = Field(pattern=r"^[^/\\]+\.compact$", max_length=300,
                      description="the file name, in the result's folder (<policy>.<suite>.compact)")
    sha256: str = Field(pattern=_SHA256)


class RunInfo(_Closed):
    backend: Literal["serial", "process", "ray"]
    workers: int = Field(ge=1)
    wall_time_s: float = Field(ge=0.0)
    python: str
    platform: str


class ResultFile(_Closed):
    """One policy evaluated on one suite."""

    format: Literal["marinetraffic-result"] = RESULT_FORMAT
    format_version: Literal[2] = RESULT_FORMAT_VERSION
    package_version: str
    git_commit: str | None = Field(default=None, pattern=r"^[0-9a-f]{40}$")
    git_dirty: bool | None = None
    behaviour_fingerprint: str = Field(pattern=_SHA256, description="the golden-rollout digest of the code that "
                                                                     "computed the result")
    score_version: str
    metrics_version: str
    suite: SuiteInfo
    policy: PolicyInfo
    scenarios: dict[str, ScenarioInfo] = Field(min_length=1)
    episodes: list[EpisodeInfo] | None = Field(default=None, min_length=1,
                                               description="public results only: every (scenario, seed)")
    rows: list[ResultRow] | None = Field(default=None, min_length=1,
                                         description="public results only: one row per agent ship and episode")
    aggregate: dict[str, Any]
    thumbnails: list[Thumbnail] = Field(default_factory=list, max_length=16)
    # left out when absent (held-out and adhoc results, and public ones written before compact records)
    compact_records: CompactInfo | None = Field(
        default=None, exclude_if=lambda v: v is None,
        description="public results: the compact records beside the file, from which `leaderboard check` "
                    "replays every episode and recomputes every row")
    run: RunInfo

    @model_validator(mode="after")
    def _consistent(self):
        if self.suite.split != "adhoc" and (self.suite.name == "adhoc"
                                            or any(s.file is not None for s in self.scenarios.values())):
            raise ValueError("only an adhoc result is named 'adhoc' or plays scenario files")
        if (self.suite.split == "heldout") != (self.suite.salt_sha256 is not None):
            raise ValueError("suite.salt_sha256 is required for a held-out suite and forbidden for a public one")
        if self.suite.split == "heldout":
            published = [k for k, v in (("episodes", self.episodes), ("rows", self.rows),
                                        ("thumbnails", self.thumbnails),
                                        ("compact_records", self.compact_records)) if v]
            if published:
                raise ValueError(f"a held-out result carries aggregates only: remove {', '.join(published)}")
            return self
        if self.episodes is None or self.rows is None:
            raise ValueError("a public result lists its episodes and rows")
        episodes = [(e.scenario_id, e.seed) for e in self.episodes]
        if len(set(episodes)) != len(episodes):
            raise ValueError("episodes lists a (scenario, seed) pair twice")
        for scenario_id, _ in episodes:
            if scenario_id not in self.scenarios:
                raise ValueError(f"episode scenario '{scenario_id}' is missing from scenarios")
        seen: set[tuple] = set()
        for i, row in enumerate(self.rows):
            key = (row.scenario_id, row.seed, row.agent)
            if key in seen:
                raise ValueError(f"rows[{i}]: agent '{row.agent}' of {row.scenario_id} seed {row.seed} appears twice")
            seen.add(key)
            info = self.scenarios.get(row.scenario_id)
            if info is None or (row.scenario_id, row.seed) not in set(episodes):
                raise ValueError(f"rows[{i}]: {row.scenario_id} seed {row.seed} is not one of the episodes")
            row_hash = (row.model_extra or {}).get("scenario_hash")
            if row_hash is not None and row_hash != info.content_hash:
                raise ValueError(f"rows[{i}]: scenario_hash differs from scenarios.{row.scenario_id}.content_hash")
            if row.family != info.family:
                raise ValueError(f"rows[{i}]: family '{row.family}' but scenario {row.scenario_id} is in "
                                 f"'{info.family}'")
        covered = {(r.scenario_id, r.seed) for r in self.rows}
        missing = [f"{s}@{seed}" for s, seed in episodes if (s, seed) not in covered]
        if missing:
            raise ValueError(f"no rows for {len(missing)} episode(s): {', '.join(missing[:5])}")
        return self

    def row_dicts(self) -> list[dict]:
        """The rows as dicts; none for a held-out result."""
        return [row.model_dump(mode="json") for row in self.rows or ()]

    @property
    def is_heldout(self) -> bool:
        return self.suite.split == "heldout"

    @property
    def episode_count(self) -> int:
        """Episodes the result summarises (a held-out result's from its aggregate's counts)."""
        if self.episodes is not None:
            return len(self.episodes)
        count = (self.aggregate.get("counts") or {}).get("episodes")
        return count if isinstance(count, int) and not isinstance(count, bool) else 0


# ---- reading and writing ------------------------------------------------------------------------------------------

def _reject_constant(name: str):
    raise ValueError(f"{name} is not valid JSON (write null for a missing number)")


def _finite(value, where: str = "") -> Any:
    """Replace NaN/inf by None everywhere (JSON has neither), and numpy scalars by Python numbers."""
    if isinstance(value, dict):
        return {str(k): _finite(v, where) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v, where) for v in value]
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    return value


def dumps(model: BaseModel | dict) -> str:
    """Canonical JSON text of a result (sorted keys, one space indentation, newline at the end): the same content
    always gives the same bytes."""
    data = model.model_dump(mode="json") if isinstance(model, BaseModel) else model
    return json.dumps(_finite(data), sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def _describe(exc: ValidationError) -> str:
    lines = []
    for error in exc.errors()[:10]:
        loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in error["loc"]).lstrip(".")
        msg = error["msg"].removeprefix("Value error, ")
        lines.append(f"{loc or '(top level)'}: {msg}")
    more = len(exc.errors()) - 10
    if more > 0:
        lines.append(f"... and {more} more")
    return "; ".join(lines)


def parse_result(text: str | bytes, source: str = "<result>") -> ResultFile:
    """Validate result JSON text; raise :class:`ResultError` naming the source and the reason."""
    if isinstance(text, bytes):
        if len(text) > MAX_RESULT_BYTES:
            raise ResultError(f"{source}: too large ({len(text)} bytes; at most {MAX_RESULT_BYTES})")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ResultError(f"{source}: not UTF-8 text ({exc.reason})") from None
    if len(text) > MAX_RESULT_BYTES:
        raise ResultError(f"{source}: too large")
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise ResultError(f"{source}:{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}") from None
    except ValueError as exc:
        raise ResultError(f"{source}: {exc}") from None
    if not isinstance(data, dict):
        raise ResultError(f"{source}: expected a JSON object, got {type(data).__name__}")
    if data.get("format") != RESULT_FORMAT:
        raise ResultError(f"{source}: not a marinetraffic result (format {data.get('format')!r})")
    if data.get("format_version") != RESULT_FORMAT_VERSION:
        if data.get("format_version") == 1:
            raise ResultError(f"{source}: result format version 1 (no behaviour fingerprint; held-out results "
                              f"published their seeds); this marinetraffic reads version {RESULT_FORMAT_VERSION}: "
                              "re-evaluate the policy")
        raise ResultError(f"{source}: result format version {data.get('format_version')!r}; this marinetraffic "
                          f"reads version {RESULT_FORMAT_VERSION}")
    try:
        # strict: no coercion of submitted data ("no" is not a bool, "3" not a number); JSON mode, so arrays
        # stand for tuples
        return ResultFile.model_validate_json(text, strict=True)
    except ValidationError as exc:
        raise ResultError(f"{source}: {_describe(exc)}") from None


def load_result(path: str | os.PathLike) -> ResultFile:
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ResultError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return parse_result(data, str(path))




def save_result(result: ResultFile, path: str | os.PathLike) -> Path:
    """Write atomically: readers see the old file or the new one, never half of one."""
    return atomic_write_text(path, dumps(result))


def json_schema() -> dict:
    """The JSON schema of a result file (committed as ``leaderboard/result.schema.json``)."""
    schema = ResultFile.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = "https://marinetraffic.invalid/leaderboard/result.schema.json"
    return schema


def json_schema_text() -> str:
    return json.dumps(json_schema(), sort_keys=True, indent=1) + "\n"


# ---- thumbnails ---------------------------------------------------------------------------------------------------

def _round(points: np.ndarray, digits: int = 1) -> list[tuple[float, float]]:
    return [(round(float(x), digits), round(float(y), digits)) for x, y in points]


def thumbnail(record, max_points: int = THUMBNAIL_POINTS) -> dict:
    """A small drawing of an episode: every ship's track downsampled to ``max_points`` samples (0.1 m precision)
    with the time of each sample (0.1 s, so that the page can replay the episode), the agents' routes, static
    circles and polygons, and the extent of it all."""
    meta = record.meta
    vessels = meta["vessels"]
    t1 = record.position_m.shape[0]
    ships = []
    for i, name in enumerate(vessels["names"]):
        alive = np.flatnonzero(record.active[:, i])
        last = int(alive[-1]) + 1 if alive.size else 1
        # evenly spaced samples up to the last active one; the last sample always kept (where the ship ended)
        picks = np.unique(np.linspace(0, last - 1, min(max_points, last)).round().astype(int))
        xy = record.position_m[picks, i]
        t = record.t_s[picks]
        finite = np.all(np.isfinite(xy), axis=1)
        xy, t = xy[finite], t[finite]
        if xy.shape[0] == 0:
            xy, t = record.position_m[:1, i], record.t_s[:1]
        end = meta["endings"].get(name, {}).get("end") if name in meta["endings"] else None
        # wrapped to [-pi, pi]: the dynamics integrate the heading, so a ship that circled carries many turns
        heading = math.remainder(float(record.heading_rad[min(last, t1) - 1, i]), 2.0 * math.pi)
        ships.append({
            "name": name, "control": vessels["controls"][i], "length_m": float(vessels["length_m"][i]),
            "beam_m": float(vessels["beam_m"][i]),
            "radius_m": float(vessels["size_m"][i]) if vessels["is_circle"][i] else None,
            "end": end, "xy_m": _round(xy), "t_s": [round(float(v), 1) for v in t],
            "heading_rad": round(heading if math.isfinite(heading) else 0.0, 4)})
    routes = {a: _round(record.route(a)) for a in record.agents}
    circles = [(round(float(x), 1), round(float(y), 1), round(float(r), 1)) for x, y, r in record.circles]
    polygons = [_round(p) for p in record.polygons]
    # the extent holds everything drawn, land included: a bank reaches beyond the tracks of the ships between them
    everything = [np.array(s["xy_m"]) for s in ships] + [np.array(r) for r in routes.values() if r] \
        + [np.array(p) for p in polygons if p]
    pts = np.concatenate(everything)
    x0, y0 = pts.min(axis=0)
    x1, y1 = pts.max(axis=0)
    for x, y, r in circles:
        x0, x1, y0, y1 = min(x0, x - r), max(x1, x + r), min(y0, y - r), max(y1, y + r)
    return {"scenario_id": meta["scenario"]["id"], "seed": int(meta["scenario"]["seed"]),
            "extent_m": (round(float(x0), 1), round(float(x1), 1), round(float(y0), 1), round(float(y1), 1)),
            "ships": ships, "routes_m": routes, "circles_m": circles, "polygons_m": polygons}
