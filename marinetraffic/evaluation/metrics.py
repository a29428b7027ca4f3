"""Metrics of every agent ship from an episode record, the versioned score, and aggregates with bootstrap intervals.

:func:`evaluate_record` turns an :class:`~marinetraffic.evaluation.record.EpisodeRecord` into one
:class:`AgentResult` per agent ship (in multi-agent scenarios each agent is scored; the scenario's score is their
mean).  Every length is in the agent's own ship lengths L, every time in seconds and in its L/U, so ships of any
size compare.  Definitions (``reference/scoring.md``; COLREG checks in :mod:`.compliance`; the score in
:mod:`.score` and ``docs/scoring.md``):

* success: the agent reached its destination (ending ``goal``); collision: it touched a ship or an obstacle;
  grounding: it touched land or the area boundary; ``collided_with``: the names the env reported.
* ``min_clearance_L``: the closest hull-to-body clearance over the episode (:mod:`.clearance`: exact distance
  between the hull outlines, hull to static circle and polygon, hull to circular ship), 0 on contact;
  ``min_clearance_by_body_L`` per body (static bodies named as the env names them: the scenario's name, else
  ``circle[i]``, ``polygon[i]``, ``land[i]``; records without names: ``circle[i]``, ``polygon[j]`` with land
  among the polygons).
* ``min_dcpa_L``: the smallest predicted passing distance (straight-line DCPA, centre to centre; minus the radius
  of a circular body) against every other ship and static circle while closing, 0 < TCPA <= the COLREG window
  (64 L/U, :class:`~marinetraffic.gnc.colregs.ColregParams`): what the situation looked like at its worst, whatever
  was done about it.  Polygons and land have no meaningful centre and are left to ``min_clearance_L``.
* ``time_to_goal_s`` (None unless reached); ``path_length_ratio`` = length sailed / route length (start through
  the waypoints); ``route_completion`` = completed legs plus the current leg's length less the distance still to
  its waypoint, over the route length (1 on success; a ship that sails past a waypoint far off gets no credit for
  the miss).
* Encounter windows: the samples [start_step, end_step] of each of the agent's COLREG encounters
  (:func:`.compliance.encounters`; an unfinished one runs to the agent's last sample).  ``path_efficiency``,
  ``time_efficiency`` and ``cross_track_rms_L`` are measured *outside* them, so that early, substantial
  avoiding action (Rules 8 and 16) is not charged as poor tracking or a detour; ``encounter_share`` is the share
  of the agent's samples inside a window.  Progress along the route at a sample is the same measure as
  ``route_completion``'s (completed legs plus the current leg less the distance to its waypoint); a step counts
  outside when both its samples are outside every window.  ``path_efficiency`` = min(1, progress made on outside
  steps / length sailed on them); ``time_efficiency`` = min(1, (that progress / design speed) / their duration);
  both are 1 when no step is outside (nothing to measure) and 0 for a ship that does not move outside.
* ``cross_track_rms_L``: RMS of the distance to the leg the env had the ship on (the recorded ``leg``), every
  sample outside the encounter windows while the ship is in the water (0 if there is none).
* ``rudder_effort``: mean |d delta / dt| of the actual rudder angle over the max rudder rate of the hull (so 1 =
  the steering gear never rests); ``rudder_reversals``: sign changes of the rudder rate, ignoring rates below
  ``rudder_dead_band`` of the max rate (a rudder that holds still in between does not reset the count).
* ``near_misses``: closest approaches below the near-miss edge of the passing bands (:class:`.clearance.
  PassingBands` ``near_miss_L``, the one owner of that threshold) of hull clearance, counted per body and per
  approach (encounters, not steps): once counted, a body must be farther than ``near_miss_rearm`` times the
  threshold before it can count again.
* ``traffic_contacts``: the episode's traffic-contact events (two scripted ships started touching,
  :mod:`marinetraffic.sim.traffic`), the same count in every agent's row; ``scenario_fault``: one of them involved a
  ship that was meant to avoid, so the episode measures the scenario rather than the policy.  Neither enters the
  score.
* ``colreg_encounters``, ``colreg_violations`` (violating encounters), ``violation_severities`` (the severity of
  each violating encounter: its worst violation, in (0, 1]), ``colreg`` (each encounter's dict, with
  ``min_clearance_L``: the hull clearance to that target over its window): from :func:`.compliance.encounters`.

:func:`aggregate` and :func:`paired_difference` work on result rows (:meth:`AgentResult.to_dict`), so the runner
and the leaderboard can recompute them from JSON.  Intervals are percentile bootstraps over episodes (scenario x
seed, each the mean of its agents), resampled within each family (the suite's composition is fixed by design, so
the resampling keeps the number of episodes of every family: a stratified bootstrap), from
``numpy.random.Generator(PCG64(seed))``: deterministic.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any, Iterable

import numpy as np

from .. import geometry
from ..gnc import route
from ..gnc.risk import cpa_relative
from ..sim import vessels
from .clearance import PassingBands, clearances
from .compliance import (COMPLIANCE_VERSION, DEFAULT_COMPLIANCE, VERDICT_COMPLIANT, VERDICT_VIOLATION,
                         ComplianceParams, encounters)
from .record import EpisodeRecord
from .score import DEFAULT_SCORE, SCORE_VERSION, ScoreParams, episode_score
from .tracks import record_tracks as tracks

METRICS_VERSION = "3"

__all__ = ["METRICS_VERSION", "SCORE_VERSION", "COMPLIANCE_VERSION", "EvaluationParams", "DEFAULT_PARAMS",
           "AgentResult", "evaluate_record", "aggregate", "paired_difference", "episode_scores",
           "record_from_tracks"]


@dataclass(frozen=True)
class EvaluationParams:
    """Everything an evaluation depends on, versioned: the metrics' thresholds (version ``version``), the COLREG
    checks (``compliance``, with its classifier) and the score (``score``).

    Version "2": the near-miss threshold is the passing bands' ``near_miss_L`` (:attr:`bands`, the bands the
    score grades with: one owner), ``near_miss_rearm`` 1.5, ``rudder_dead_band`` 0.1 of the max rudder rate
    (0.5 deg/s for KCS); path, time and tracking measured outside the encounter windows; severities of
    violations passed to the score.  Version "3": ``traffic_contacts`` and ``scenario_fault`` in every row (the
    other metrics and the score unchanged).
    """

    version: str = METRICS_VERSION
    near_miss_rearm: float = 1.5
    rudder_dead_band: float = 0.1
    compliance: ComplianceParams = DEFAULT_COMPLIANCE
    score: ScoreParams = DEFAULT_SCORE

    def __post_init__(self):
        if not self.near_miss_rearm >= 1.0:
            raise ValueError("near_miss_rearm must be >= 1")
        if not 0.0 <= self.rudder_dead_band < 1.0:
            raise ValueError("rudder_dead_band must be in [0, 1)")

    @property
    def bands(self) -> PassingBands:
        """The passing-distance bands of near misses and of the score's clearance credit (the score's own)."""
        return self.score.bands

    @property
    def near_miss_L(self) -> float:
        return self.bands.near_miss_L

    def as_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("compliance", "score")}
        out["compliance"] = self.compliance.as_dict()
        out["score"] = self.score.as_dict()
        return out


DEFAULT_PARAMS = EvaluationParams()


@dataclass(frozen=True)
class AgentResult:
    """The metrics and the score of one agent ship in one episode.  :meth:`to_dict` is the JSON row."""

    agent: str
    scenario_id: str
    family: str
    seed: int
    scenario_hash: str
    policy: str
    end: str
    end_step: int | None
    success: bool
    collision: bool
    grounding: bool
    collided_with: list[str]
    min_clearance_L: float | None
    min_clearance_by_body_L: dict[str, float | None]
    min_dcpa_L: float | None
    time_to_goal_s: float | None
    time_to_goal_nd: float | None
    route_length_L: float
    sailed_length_L: float
    route_completion: float
    path_length_ratio: float | None
    path_efficiency: float
    time_efficiency: float
    cross_track_rms_L: float
    encounter_share: float
    rudder_effort: float
    rudder_reversals: int
    near_misses: int
    colreg_encounters: int
    colreg_violations: int
    violation_severities: list[float]
    colreg: list[dict]
    traffic_contacts: int
    scenario_fault: bool
    score: float
    score_terms: dict[str, float]
    metrics_version: str = METRICS_VERSION
    score_version: str = SCORE_VERSION
    compliance_version: str = COMPLIANCE_VERSION
    colreg_version: str = DEFAULT_COMPLIANCE.colregs.version

    def to_dict(self) -> dict:
        """A JSON-able dict: plain Python types, None instead of NaN or inf."""
        return _jsonable(asdict(self))


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def _finite_or_none(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


# ---- geometry over the episode --------------------------------------------------------------------------------

def _count_approaches(d: np.ndarray, threshold: float, rearm: float) -> int:
    """Approaches below ``threshold`` in a clearance series (NaN = absent), re-armed above ``rearm`` x threshold."""
    count, armed = 0, True
    for x in d:
        if not math.isfinite(x):
            continue
        if armed and x < threshold:
            count += 1
            armed = False
        elif not armed and x > rearm * threshold:
            armed = True
    return count


def _route_geometry(route: np.ndarray):
    seg = np.diff(route, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    return seg, seg_len, np.concatenate([[0.0], np.cumsum(seg_len)])


def _cross_track(pos: np.ndarray, legs: np.ndarray, route: np.ndarray) -> np.ndarray:
    """Distance of each position to the segment route[leg] -> route[leg + 1] taken as a line (the env's
    cross-track error, Fossen's y_e: :func:`marinetraffic.geometry.track_errors`)."""
    g = np.clip(legs, 0, len(route) - 2)
    return np.abs(geometry.track_errors(route[g], route[g + 1], pos[:, 0], pos[:, 1])[1])


def _rudder_rate_max(type_name: str) -> float:
    return float(vessels.get_vessel(type_name).rudder_rate_max_radps)


# ---- evaluation ----------------------------------------------------------------------------------------------------

def evaluate_record(record: EpisodeRecord, params: EvaluationParams = DEFAULT_PARAMS) -> list[AgentResult]:
    """One :class:`AgentResult` per agent of the episode, in the record's agent order."""
    return [_evaluate_agent(record, a, params) for a in record.agents]


def _evaluate_agent(record: EpisodeRecord, agent: str, params: EvaluationParams) -> AgentResult:
    meta = record.meta
    sc = meta["scenario"]
    v = meta["vessels"]
    tr = tracks(record)
    i = record.vessel_index(agent)
    a = record.agent_index(agent)
    own = tr[i]
    L, U = own.length_m, own.speed_mps
    T_nd = L / U
    ending = record.ending(agent)
    end = ending.get("end") or "unfinished"
    events = ending.get("collisions", [])
    kinds = [e.get("kind") for e in events]
    grounding = any(k in ("land", "boundary") for k in kinds)
    collided = any(k not in ("land", "boundary") for k in kinds)
    collided_with = [str(e.get("with")) for e in events]
    success = end == "goal"

    last = own.pos_end - 1  # last sample with the ship's pose
    t = record.t_s
    pos = own.pos[:last + 1]

    # COLREG encounters first: their windows bound where tracking and efficiency are measured.
    enc = encounters(record, agent, params.compliance)
    severities = [_severity(e) for e in enc if e.verdict == VERDICT_VIOLATION]
    inside = _in_windows(enc, last)

    # route and progress
    route = record.route(agent)
    seg, seg_len, cum = _route_geometry(route)
    route_length = float(cum[-1])
    legs = record.leg[:last + 1, a]
    along = _progress(pos, legs, route, seg_len, cum)
    if success:
        along[-1] = route_length
    progress = float(along[-1])
    completion = progress / route_length if route_length > 0.0 else 1.0
    step = np.diff(pos, axis=0)
    step_len = np.hypot(step[:, 0], step[:, 1])
    sailed = float(step_len.sum())
    outside = ~(inside[:-1] | inside[1:])  # steps with both samples outside every window
    path_eff, time_eff = _efficiencies(np.diff(along)[outside], step_len[outside], np.diff(t[:last + 1])[outside], U)
    xte = _cross_track(pos, legs, route)[~inside]
    xte_rms = float(np.sqrt(np.mean(xte ** 2))) if xte.size else 0.0

    # rudder
    delta = record.rudder_rad[:last + 1, i]
    rate = np.diff(delta) / np.diff(t[:last + 1]) if last > 0 else np.zeros(0)
    rate = rate[np.isfinite(rate)]
    rate_max = _rudder_rate_max(v["types"][i])
    effort = float(np.mean(np.abs(rate)) / rate_max) if rate.size else 0.0
    moving = np.sign(rate[np.abs(rate) > params.rudder_dead_band * rate_max])
    reversals = int(np.count_nonzero(moving[1:] != moving[:-1])) if moving.size > 1 else 0

    # clearances
    bodies = clearances(record)
    d = bodies.dist_m[:, i, :] / L
    by_body = {}
    near = 0
    for b, name in enumerate(bodies.names):
        if b == i:
            continue
        col = d[:last + 1, b]
        fin = col[np.isfinite(col)]
        if fin.size == 0:
            continue
        by_body[name] = float(fin.min())
        near += _count_approaches(col, params.near_miss_L, params.near_miss_rearm)
    min_clearance = min(by_body.values()) if by_body else None
    min_dcpa = _min_dcpa(record, own, params)
    colreg = [_encounter_row(e, d, bodies.names, last) for e in enc]

    time_to_goal = float(t[ending["step"]] - t[0]) if success and ending.get("step") is not None else None
    score, terms = episode_score(success=success, collision=collided, grounding=grounding,
                                 route_completion=completion, near_misses=near, violation_severities=severities,
                                 min_clearance_L=min_clearance, path_efficiency=path_eff, time_efficiency=time_eff,
                                 cross_track_rms_L=xte_rms / L, rudder_effort=effort, params=params.score)
    return AgentResult(
        agent=agent, scenario_id=str(sc.get("id")), family=str(sc.get("family")), seed=int(sc.get("seed", 0)),
        scenario_hash=str(sc.get("content_hash", "")), policy=str(meta.get("policy", {}).get("name", "")),
        end=end, end_step=ending.get("step"), success=success, collision=collided, grounding=grounding,
        collided_with=collided_with, min_clearance_L=min_clearance, min_clearance_by_body_L=by_body,
        min_dcpa_L=min_dcpa, time_to_goal_s=time_to_goal,
        time_to_goal_nd=None if time_to_goal is None else time_to_goal / T_nd,
        route_length_L=route_length / L, sailed_length_L=sailed / L, route_completion=completion,
        path_length_ratio=sailed / route_length if route_length > 0.0 else None, path_efficiency=path_eff,
        time_efficiency=time_eff, cross_track_rms_L=xte_rms / L, encounter_share=float(inside.mean()),
        rudder_effort=effort, rudder_reversals=reversals, near_misses=near, colreg_encounters=len(enc),
        colreg_violations=len(severities), violation_severities=severities, colreg=colreg,
        traffic_contacts=len(record.traffic_contacts), scenario_fault=record.scenario_fault, score=score,
        score_terms=terms, metrics_version=params.version, score_version=params.score.version,
        compliance_version=params.compliance.version, colreg_version=params.compliance.colregs.version)


def _severity(e) -> float:
    """The severity of a violating encounter: its worst violation (compliance v2's ``severity``).  A violation
    without a graded severity (compliance version 1 grades nothing; a failed check with no Violation) counts as
    severity 1."""
    s = getattr(e, "severity", None)
    return float(s) if s else 1.0


def _in_windows(enc, last: int) -> np.ndarray:
    """(last + 1,) bool: the samples inside any encounter window [start_step, end_step] (None: to ``last``)."""
    inside = np.zeros(last + 1, dtype=bool)
    for e in enc:
        stop = last if e.end_step is None else min(int(e.end_step), last)
        inside[max(int(e.start_step), 0):stop + 1] = True
    return inside


def _progress(pos: np.ndarray, legs: np.ndarray, route: np.ndarray, seg_len: np.ndarray,
              cum: np.ndarray) -> np.ndarray:
    """Progress along the route at every sample: completed legs plus the current leg's length less the distance
    still to its waypoint (never below the completed legs)."""
    g = np.clip(legs, 0, len(seg_len) - 1)
    left = np.hypot(*(route[g + 1] - pos).T)
    return cum[g] + np.maximum(0.0, seg_len[g] - left)


def _efficiencies(progress: np.ndarray, sailed: np.ndarray, dt: np.ndarray, speed: float) -> tuple[float, float]:
    """(path, time) efficiency of the given steps: min(1, progress / length sailed), min(1, progress / U / time);
    1 for no steps (nothing to measure), 0 for steps without motion or time."""
    if progress.size == 0:
        return 1.0, 1.0
    gained, length, duration = float(progress.sum()), float(sailed.sum()), float(dt.sum())
    path = min(1.0, max(0.0, gained / length)) if length > 0.0 else 0.0
    time = min(1.0, max(0.0, (gained / speed) / duration)) if duration > 0.0 else 0.0
    return path, time


def _encounter_row(e, d_L: np.ndarray, names: list[str], last: int) -> dict:
    """The encounter's dict with its ``min_clearance_L`` (the compliance's own when it reports one, compliance v2;
    otherwise measured here over the window), which grades it safe or not in :func:`aggregate`."""
    row = e.to_dict()
    if "min_clearance_L" not in row:
        row["min_clearance_L"] = _window_clearance(d_L, names, e, last)
    return row


def _window_clearance(d_L: np.ndarray, names: list[str], e, last: int) -> float | None:
    """Own ship's minimum hull clearance (L) to the encounter's target over the encounter window."""
    if e.target not in names:
        return None
    stop = last if e.end_step is None else min(int(e.end_step), last)
    col = d_L[max(int(e.start_step), 0):stop + 1, names.index(e.target)]
    col = col[np.isfinite(col)]
    return float(col.min()) if col.size else None


def _min_dcpa(record: EpisodeRecord, own, params: EvaluationParams) -> float | None:
    """Smallest DCPA (in own L) against every other ship and static circle while closing within the window."""
    tr = tracks(record)
    v = record.meta["vessels"]
    L, U = own.length_m, own.speed_mps
    window_s = params.compliance.colregs.tcpa_window_nd * L / U
    best = math.inf
    k_own = np.arange(own.vel_end)
    if k_own.size == 0:
        return None
    p0, v0 = own.pos[k_own], own.vel[k_own]
    others = []
    for tg in tr:
        if tg.index == own.index:
            continue
        end = min(own.vel_end, tg.vel_end)
        r = float(v["size_m"][tg.index]) if tg.is_circle else 0.0
        others.append((tg.pos[:end], tg.vel[:end], r, end))
    for c in record.circles:
        end = own.vel_end
        others.append((np.broadcast_to(c[:2], (end, 2)), np.zeros((end, 2)), float(c[2]), end))
    for pt, vt, r, end in others:
        if end <= 0:
            continue
        dcpa, tcpa = cpa_relative(pt - p0[:end], vt - v0[:end])
        closing = (tcpa > 0.0) & (tcpa <= window_s)
        if closing.any():
            best = min(best, float(np.maximum(dcpa[closing] - r, 0.0).min()))
    return best / L if math.isfinite(best) else None


# ---- aggregation ---------------------------------------------------------------------------------------------------

def episode_scores(rows: Iterable[dict]) -> dict[tuple[str, int], dict]:
    """``{(scenario_id, seed): {"family", "score", "agents"}}``: each episode's score is the mean over its agents."""
    acc: dict[tuple[str, int], dict] = {}
    for r in rows:
        key = (str(r["scenario_id"]), int(r["seed"]))
        e = acc.setdefault(key, {"family": str(r["family"]), "scores": []})
        e["scores"].append(float(r["score"]))
    return {k: {"family": e["family"], "score": float(np.mean(e["scores"])), "agents": len(e["scores"])}
            for k, e in sorted(acc.items())}


def _stratified_bootstrap(values_by_family: dict[str, np.ndarray], n_boot: int, seed: int):
    """Bootstrap means per family and overall (episodes weighted equally), resampling within each family.
    Families in sorted order, so the draws are reproducible."""
    rng = np.random.Generator(np.random.PCG64(seed))
    total = sum(len(v) for v in values_by_family.values())
    overall = np.zeros(n_boot)
    per_family = {}
    for fam in sorted(values_by_family):
        x = values_by_family[fam]
        idx = rng.integers(0, len(x), size=(n_boot, len(x)))
        means = x[idx].mean(axis=1)
        per_family[fam] = means
        overall += means * len(x) / total
    return overall, per_family


def _interval(draws: np.ndarray) -> list[float]:
    lo, hi = np.percentile(draws, [2.5, 97.5])
    return [float(lo), float(hi)]


def _summary(values: dict[str, np.ndarray], n_boot: int, seed: int) -> dict:
    """Mean and 95 % interval overall and per family."""
    if not values:
        return {"mean": None, "ci95": None, "n": 0, "per_family": {}}
    overall, per_family = _stratified_bootstrap(values, n_boot, seed)
    allv = np.concatenate([values[f] for f in sorted(values)])
    return {"mean": float(allv.mean()), "ci95": _interval(overall), "n": int(allv.size),
            "per_family": {f: {"mean": float(values[f].mean()), "ci95": _interval(per_family[f]),
                               "n": int(values[f].size)} for f in sorted(values)}}


def _rates(rows: list[dict]) -> dict:
    n = len(rows)
    if n == 0:
        return {"agents": 0}

    def share(pred):
        return sum(1 for r in rows if pred(r)) / n

    return {"agents": n, "success_rate": share(lambda r: r["success"]),
            "collision_rate": share(lambda r: r["collision"] or r["grounding"]),
            "ship_or_obstacle_collision_rate": share(lambda r: r["collision"]),
            "grounding_rate": share(lambda r: r["grounding"]),
            "near_miss_rate": share(lambda r: int(r.get("near_misses", 0)) > 0),
            "timeout_rate": share(lambda r: r["end"] == "time_limit")}


def _distance_stats(rows: list[dict], key: str) -> dict:
    x = np.array([r[key] for r in rows if r.get(key) is not None], dtype=np.float64)
    if x.size == 0:
        return {"n": 0, "mean": None, "median": None, "p5": None, "min": None}
    return {"n": int(x.size), "mean": float(x.mean()), "median": float(np.median(x)),
            "p5": float(np.percentile(x, 5)), "min": float(x.min())}


def _clearance_summary(rows: list[dict]) -> dict:
    """The leaderboard's clearance columns: median and 5th percentile of the achieved minimum hull clearance."""
    stats = _distance_stats(rows, "min_clearance_L")
    return {"median_L": stats["median"], "p05_L": stats["p5"], "n": stats["n"]}


UNDECIDED_SITUATION = "undecided"
"""The situation name of a risky pair the rules do not settle (counted and published, never judged)."""


def _safe(e: dict, bands: PassingBands) -> bool:
    """An encounter that ended with no near miss or collision (its window's hull clearance at or above the
    near-miss edge of the passing bands)."""
    d = e.get("min_clearance_L")
    return d is not None and bands.band(float(d)) not in ("near-miss", "collision")


def _colreg_stats(rows: list[dict], bands: PassingBands) -> dict:
    """Encounters, judged (verdict compliant or violation), compliant, violations and undecided (situation
    ``undecided``) overall; compliance_rate = compliant / judged; undecided_rate = undecided / encounters;
    safe_compliance_rate = compliant / judged among the safe encounters (:func:`_safe`); per situation
    encounters, judged, compliant and compliance_rate."""
    by: dict[str, dict[str, int]] = {}
    total = {"encounters": 0, "judged": 0, "compliant": 0, "violations": 0, "undecided": 0}
    safe = {"judged": 0, "compliant": 0}
    for r in rows:
        for e in r.get("colreg", []):
            situation = str(e["situation"])
            s = by.setdefault(situation, {"encounters": 0, "judged": 0, "compliant": 0})
            judged = e["verdict"] in (VERDICT_COMPLIANT, VERDICT_VIOLATION)
            compliant = e["verdict"] == VERDICT_COMPLIANT
            for d in (s, total):
                d["encounters"] += 1
                d["judged"] += judged
                d["compliant"] += compliant
            total["violations"] += e["verdict"] == VERDICT_VIOLATION
            total["undecided"] += situation == UNDECIDED_SITUATION
            if judged and _safe(e, bands):
                safe["judged"] += 1
                safe["compliant"] += compliant

    def ratio(a, b):
        return None if b == 0 else a / b

    out = dict(total, compliance_rate=ratio(total["compliant"], total["judged"]),
               undecided_rate=ratio(total["undecided"], total["encounters"]),
               safe_compliance_rate=ratio(safe["compliant"], safe["judged"]), safe_judged=safe["judged"])
    out["by_situation"] = {k: dict(v, compliance_rate=ratio(v["compliant"], v["judged"]))
                           for k, v in sorted(by.items())}
    return out


def aggregate(rows: list[dict], *, n_boot: int = 2000, seed: int = 0,
              bands: PassingBands | None = None) -> dict:
    """Summary of result rows (:meth:`AgentResult.to_dict`): mean score with a 95 % stratified bootstrap interval
    over episodes, overall and per family (an episode's score is the mean of its agents'); success, collision,
    grounding, near-miss and time-out rates over agents, overall and per family; the achieved minimum hull
    clearance (median and 5th percentile, and its full statistics) and minimum-DCPA statistics; COLREG
    compliance overall, per situation and among safe encounters (graded by ``bands``, default the score's),
    and the undecided rate; counts.  Deterministic."""
    bands = DEFAULT_PARAMS.bands if bands is None else bands
    rows = list(rows)
    eps = episode_scores(rows)
    by_family: dict[str, list[float]] = {}
    for e in eps.values():
        by_family.setdefault(e["family"], []).append(e["score"])
    values = {f: np.array(v) for f, v in by_family.items()}
    score = _summary(values, n_boot, seed)
    families = sorted(values)
    out = {
        "score_version": _single(rows, "score_version"), "metrics_version": _single(rows, "metrics_version"),
        "compliance_version": _single(rows, "compliance_version"), "colreg_version": _single(rows, "colreg_version"),
        "bootstrap": {"n_boot": int(n_boot), "seed": int(seed), "method": "percentile, stratified by family"},
        "score": score,
        "counts": {"rows": len(rows), "episodes": len(eps), "scenarios": len({k[0] for k in eps}),
                   "families": len(families)},
        "clearance": _clearance_summary(rows),
        "min_clearance_L": _distance_stats(rows, "min_clearance_L"),
        "min_dcpa_L": _distance_stats(rows, "min_dcpa_L"),
        "near_misses": int(sum(int(r.get("near_misses", 0)) for r in rows)),
        **_traffic_summary(rows),
        "colreg": _colreg_stats(rows, bands),
    }
    out.update(_rates(rows))
    out["per_family"] = {}
    for f in families:
        fr = [r for r in rows if r["family"] == f]
        out["per_family"][f] = dict(score=score["per_family"][f], **_rates(fr), clearance=_clearance_summary(fr),
                                    min_clearance_L=_distance_stats(fr, "min_clearance_L"),
                                    colreg=_colreg_stats(fr, bands))
    return out


def _traffic_summary(rows: list[dict]) -> dict:
    """``traffic_contacts`` (events) and ``scenario_faults`` (flagged episodes) over the episodes of ``rows``:
    every agent's row of an episode carries the episode's count and flag, so each episode counts once (rows
    written before metrics version 3 count as none)."""
    first: dict[tuple[str, int], dict] = {}
    for r in rows:
        first.setdefault((str(r["scenario_id"]), int(r["seed"])), r)
    return {"traffic_contacts": int(sum(int(r.get("traffic_contacts") or 0) for r in first.values())),
            "scenario_faults": int(sum(bool(r.get("scenario_fault")) for r in first.values()))}


def _single(rows: list[dict], key: str):
    """The one value of ``key`` over the rows (None when empty; a list when rows mix versions)."""
    vals = sorted({str(r.get(key)) for r in rows})
    if not vals:
        return None
    return vals[0] if len(vals) == 1 else vals


def paired_difference(rows: list[dict], baseline_rows: list[dict], *, n_boot: int = 2000, seed: int = 0) -> dict:
    """Mean score difference (rows - baseline) over the (scenario, seed) episodes both have, with a 95 %
    stratified bootstrap interval of the paired differences, overall and per family, and how many episodes
    matched or did not.  A policy against itself gives exactly 0."""
    mine = episode_scores(rows)
    base = episode_scores(baseline_rows)
    common = sorted(set(mine) & set(base))
    diffs: dict[str, list[float]] = {}
    for k in common:
        diffs.setdefault(mine[k]["family"], []).append(mine[k]["score"] - base[k]["score"])
    values = {f: np.array(v) for f, v in diffs.items()}
    out = _summary(values, n_boot, seed)
    out.update({"matched": len(common), "only_in_rows": len(set(mine) - set(base)),
                "only_in_baseline": len(set(base) - set(mine)),
                "bootstrap": {"n_boot": int(n_boot), "seed": int(seed), "method": "percentile, stratified by family"}})
    return out


# ---- records from given trajectories --------------------------------------------------------------------------------

def record_from_tracks(*, t_s, position_m, heading_rad, names: list[str], agents: list[str],
                       routes_m: dict[str, Any], velocity_mps=None, rudder_rad=None, endings: dict | None = None,
                       types: list[str] | None = None, controls: list[str] | None = None,
                       radius_m: list[float | None] | None = None, legs=None, waypoint_radius_m: float | None = None,
                       circles=(), polygons=(), scenario_id: str = "constructed", family: str = "constructed",
                       seed: int = 0, policy: str = "constructed") -> EpisodeRecord:
    """An :class:`EpisodeRecord` from trajectories given as arrays (hand-built test cases, replayed AIS tracks).

    ``position_m`` (T+1, N, 2), ``heading_rad`` (T+1, N); ``velocity_mps`` defaults to the time derivative of
    the positions; ``rudder_rad`` (T+1, N) to 0 for agents and autopilot ships; ``routes_m[agent]`` is the agent's
    route *including its start*; ``legs`` (T+1, A) defaults to the env's rule (next leg inside
    ``waypoint_radius_m``, default 0.5 L); ``endings[agent]`` = ``{"end", "step", "collisions"}`` (default: a
    time limit at the last sample).  As in the env, an agent that ended at step s leaves the water there
    (inactive, velocity 0 from sample s).  Vessel types come from the catalogue (default ``kcs``); ``radius_m``
    marks circular ships."""
    t = np.asarray(t_s, dtype=np.float64)
    pos = np.array(position_m, dtype=np.float64)
    psi = np.array(heading_rad, dtype=np.float64)
    t1, n = psi.shape
    vel = np.gradient(pos, t, axis=0) if velocity_mps is None else np.array(velocity_mps, dtype=np.float64)
    types = list(types or ["kcs"] * n)
    hulls = [vessels.get_vessel(ty) for ty in types]
    controls = list(controls or ["agent" if nm in agents else "constant" for nm in names])
    radius = list(radius_m or [None] * n)
    is_circle = [r is not None for r in radius]
    length = [h.length_m for h in hulls]
    size = [r if r is not None else 0.5 * h.length_m for r, h in zip(radius, hulls)]
    if rudder_rad is None:
        rudder = np.where(np.isin(controls, ["agent", "autopilot"])[None, :], 0.0, np.nan) * np.ones((t1, n))
    else:
        rudder = np.array(rudder_rad, dtype=np.float64)
    endings = {a: dict((endings or {}).get(a, {"end": "time_limit", "step": t1 - 1, "collisions": []}))
               for a in agents}
    for e in endings.values():
        e.setdefault("collisions", [])
    active = np.ones((t1, n), dtype=bool)
    for a, e in endings.items():
        s = e.get("step")
        if s is not None and s < t1:
            j = names.index(a)
            active[s:, j] = False
            vel[s:, j] = 0.0
    k_max = max(len(np.asarray(routes_m[a]).reshape(-1, 2)) for a in agents)
    routes = np.zeros((len(agents), k_max, 2))
    route_len = np.zeros(len(agents), dtype=np.int64)
    for q, a in enumerate(agents):
        r = np.asarray(routes_m[a], dtype=np.float64).reshape(-1, 2)
        routes[q, :len(r)] = r
        routes[q, len(r):] = r[-1]
        route_len[q] = len(r)
    if legs is None:
        # The env's agent rule (the route module's circle rule); the destination never ends a constructed track.
        agent_rows = [names.index(a) for a in agents]
        radius_switch = [0.5 * length[j] if waypoint_radius_m is None else waypoint_radius_m for j in agent_rows]
        agent_routes = route.Routes(routes, route_len)
        leg = np.zeros((t1, len(agents)), dtype=np.int64)
        g, finished = np.zeros(len(agents), dtype=np.int64), np.zeros(len(agents), dtype=bool)
        for k in range(t1):
            g, finished = route.advance(route.RULE_CIRCLE, agent_routes, g, finished, pos[k, agent_rows, 0],
                                        pos[k, agent_rows, 1], radius_switch, -1.0)
            leg[k] = g
    else:
        leg = np.array(legs, dtype=np.int64)
    polys = [np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in polygons]
    offsets = np.zeros(len(polys) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(p) for p in polys]) if polys else []
    dt = float(t[1] - t[0]) if t1 > 1 else 1.0
    meta = {
        "scenario": {"id": scenario_id, "family": family, "content_hash": "", "seed": int(seed),
                     "instance_seed": None, "dt_s": dt, "max_steps": t1 - 1,
                     "reference_length_m": length[0], "reference_speed_mps": hulls[0].design_speed_mps,
                     "success_radius_m": 0.5 * length[0]},
        "policy": {"name": policy, "version": "0", "privileged": False, "observation": "", "action": ""},
        "vessels": {"names": list(names), "controls": controls, "types": types, "length_m": length,
                    "beam_m": [h.beam_m for h in hulls], "size_m": size,
                    "design_speed_mps": [h.design_speed_mps for h in hulls], "is_circle": is_circle},
        "agents": list(agents), "endings": endings, "returns": {a: 0.0 for a in agents},
    }
    rec = EpisodeRecord(
        meta=meta, t_s=t, position_m=pos, velocity_mps=vel, heading_rad=psi, rudder_rad=rudder,
        rudder_command_rad=np.zeros((t1 - 1, len(agents))), active=active, leg=leg, routes_m=routes,
        route_len=route_len, reward=np.zeros((t1 - 1, len(agents))),
        circles=np.asarray(circles, dtype=np.float64).reshape(-1, 3),
        polygon_vertices_m=np.concatenate(polys) if polys else np.zeros((0, 2)), polygon_offsets=offsets)
    rec.validate("record_from_tracks")
    return rec
