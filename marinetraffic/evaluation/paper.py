"""Reproduce the seed paper's results: its figures and a table of outcomes, from the shipped policies.

Alam, Ramkumar Sudha & Somayajula, "AI on the Water: Applying DRL to Autonomous Vessel Navigation":

* Section 5, Fig. 5 cases I-III: a static obstacle on the line joining start and destination
  (``static-line-1-v1`` ... ``-3-``); Fig. 6 cases I-II: a static obstacle off the line but on the ship's natural
  path, the second one large (``static-path-1-v1``, ``-2-``);
* Section 6, Fig. 7: the square trajectory of side 15 L with an obstacle on every side, steered by the model
  trained on the *static* environment, each step against its critical obstacle by collision risk (``square-v1``);
* Section 5, "Link 1-4": dynamic obstacles crossing the ship's path (``dynamic-1-v1`` ... ``-4-``; the paper's
  videos are not available, the geometry is ours, see the scenario files).

The paper publishes figures, not numbers, so what can be compared is the qualitative outcome (reaches the
destination, avoids the obstacle, regains the track); the table adds what the figures imply: success, collision,
steps and the minimum clearance between the ship's hull and everything else.

:func:`reproduce_paper` plays every case with the static or the dynamic policy (optionally also with comparison
policies, drawn as faint tracks), writes one PNG per case (drawn by :mod:`marinetraffic.viz.paper_figures`), an
overview of all cases, and ``results.md`` / ``results.json`` (atomic writes); it returns a :class:`Reproduction`.
:func:`run_case` plays one case; :func:`min_clearance` (from :mod:`.clearance`) measures a record.  Nothing here
prints; progress goes to an ``on_progress`` callback.  This module keeps the data; matplotlib is imported only by
the figures.

Minimum clearance: the smallest distance between the agent ship's hull outline (to scale, as the collision check
sees it) and any static obstacle, land polygon or other ship (hull or circle) over the samples of the episode in
which the agent is in the water, 0 on contact, the same measurement as the metrics' ``min_clearance_L``
(:mod:`.clearance`).  A ship that leaves the episode at a step is still counted at that step's sample (where it
touched, if it collided).  The area boundary is not part of it (the episode record does not keep it; no paper case
has one).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Sequence

from .. import __version__, provenance
from ..files import atomic_write_bytes
from .clearance import Clearance, min_clearance  # noqa: F401  (part of this module's API since it measured here)
from .tracks import record_tracks as tracks
from .record import EpisodeRecord, run_episode

RESULTS_FORMAT = "marinetraffic-reproduce-paper"
RESULTS_VERSION = 1

STATIC = "static"
DYNAMIC = "dynamic"

DQN_STATIC = "dqn-paper-static"
"""The paper's static configuration exactly as in its Table 1: it is the one that reproduces Figs. 5-7 (the improved
`dqn-static` scores higher on the random training distribution but fails three of these cases)."""
DQN_DYNAMIC = "dqn-dynamic"
FALLBACK_POLICY = "sbmpc"
"""Used for both groups when the DQN policies are not registered (the classical avoider, so that the figures
still show avoidance); every output names the policy that actually steered."""
COMPARE_POLICIES = ("los-pid", "sbmpc")
"""The faint comparison tracks of ``--compare``: the classical path follower and the COLREG-aware avoider."""


@dataclass(frozen=True)
class PaperCase:
    """One of the paper's test cases and the library scenario that stands for it."""

    key: str  # short name, also in the figure's file name: paper_<key>.png
    scenario: str  # library scenario id
    figure: str  # where it is in the paper
    group: str  # STATIC or DYNAMIC: which policy steers it
    claim: str  # what the paper says the agent does there

    @property
    def filename(self) -> str:
        return f"paper_{self.key}.png"


CASES: tuple[PaperCase, ...] = (
    PaperCase("fig5-I", "static-line-1-v1", "Fig. 5 case I", STATIC,
              "holds its heading, avoids the obstacle on the path and regains the heading"),
    PaperCase("fig5-II", "static-line-2-v1", "Fig. 5 case II", STATIC,
              "tracks a destination off the initial heading past an obstacle on the line"),
    PaperCase("fig5-III", "static-line-3-v1", "Fig. 5 case III", STATIC,
              "tracks a destination off the initial heading past an obstacle on the line"),
    PaperCase("fig6-I", "static-path-1-v1", "Fig. 6 case I", STATIC,
              "avoids an obstacle off the line but on its natural path"),
    PaperCase("fig6-II", "static-path-2-v1", "Fig. 6 case II", STATIC,
              "crosses the line to clear a large obstacle, then tracks the goal"),
    PaperCase("fig7-square", "square-v1", "Fig. 7 (Section 6)", STATIC,
              "the static model goes round the 15 L square past an obstacle on every side"),
    PaperCase("dynamic-1", "dynamic-1-v1", "Section 5, link 1", DYNAMIC,
              "passes a dynamic obstacle and reaches the destination"),
    PaperCase("dynamic-2", "dynamic-2-v1", "Section 5, link 2", DYNAMIC,
              "passes a dynamic obstacle and reaches the destination"),
    PaperCase("dynamic-3", "dynamic-3-v1", "Section 5, link 3", DYNAMIC,
              "passes a dynamic obstacle and reaches the destination"),
    PaperCase("dynamic-4", "dynamic-4-v1", "Section 5, link 4", DYNAMIC,
              "passes dynamic obstacles and reaches the destination"),
)
GROUPS = {"all": CASES, STATIC: tuple(c for c in CASES if c.group == STATIC),
          DYNAMIC: tuple(c for c in CASES if c.group == DYNAMIC)}


def select_cases(names: Iterable[str] | None = None) -> tuple[PaperCase, ...]:
    """Cases by key (``fig5-I``), scenario id (``static-line-1-v1``) or group (``static``, ``dynamic``, ``all``),
    in the paper's order without repeats; ``None`` or empty: all.  Unknown names raise ValueError listing the
    valid ones."""
    names = [n.strip() for n in (names or ()) if n.strip()]
    if not names:
        return CASES
    by_name = {c.key.lower(): (c,) for c in CASES}
    by_name.update({c.scenario.lower(): (c,) for c in CASES})
    by_name.update(GROUPS)
    unknown = [n for n in names if n.lower() not in by_name]
    if unknown:
        raise ValueError(f"unknown case(s) {', '.join(map(repr, unknown))}; choose from "
                         f"{', '.join(c.key for c in CASES)}, their scenario ids, or {', '.join(GROUPS)}")
    chosen = {c.key for n in names for c in by_name[n.lower()]}
    return tuple(c for c in CASES if c.key in chosen)


def default_policies(available: Iterable[str] | None = None) -> tuple[str, str, bool]:
    """(static policy, dynamic policy, fell_back): the paper's DQN when both are registered, else
    :data:`FALLBACK_POLICY` for each missing one (``fell_back`` True)."""
    if available is None:
        from ..policies import available as registered

        available = registered()
    names = set(available)
    static = DQN_STATIC if DQN_STATIC in names else FALLBACK_POLICY
    dynamic = DQN_DYNAMIC if DQN_DYNAMIC in names else FALLBACK_POLICY
    return static, dynamic, (static, dynamic) != (DQN_STATIC, DQN_DYNAMIC)


# ---- measuring one episode ---------------------------------------------------------------------------------------

def end_sample(record: EpisodeRecord, agent: str) -> int:
    """The last sample of ``agent``'s episode: the step it ended at (it is still in the water in that sample), else
    the record's last."""
    step = record.ending(agent).get("step")
    return record.steps if step is None else int(step)


def last_sample(record: EpisodeRecord, i: int) -> int:
    """The last sample in which vessel ``i`` is in the water: an agent's :func:`end_sample`; another ship's last
    sample with its pose (it is counted in the sample of the step that retired it, :class:`.tracks.RecordTrack`)."""
    name = record.names[i]
    if name in record.agents:
        return end_sample(record, name)
    return tracks(record)[i].pos_end - 1


@dataclass(frozen=True)
class Outcome:
    """One policy on one case: how every agent ended, and the figures of the results table.

    ``success``: every agent reached its destination; ``collision``: any agent collided; ``steps``: decision steps
    of the episode; ``time_nd``: its duration in L/U; ``min_clearance_m``: the smallest over the agents."""

    policy: str
    policy_version: str
    seed: int
    endings: dict
    success: bool
    collision: bool
    collided_with: tuple[str, ...]
    steps: int
    time_nd: float
    min_clearance_m: float
    nearest: str | None
    record: EpisodeRecord = field(repr=False, compare=False)

    @property
    def end(self) -> str:
        """The agents' endings, e.g. ``goal`` (one agent) or ``goal, collision`` (several, in agent order)."""
        return ", ".join(str(self.endings[a]["end"]) for a in self.record.agents)


def outcome_of(record: EpisodeRecord) -> Outcome:
    """The table figures of one episode record."""
    endings = record.meta["endings"]
    agents = record.agents
    scenario = record.meta["scenario"]
    clearances = [min_clearance(record, a) for a in agents]
    nearest = min(clearances, key=lambda c: c.distance_m)
    collided = sorted({e["with"] for a in agents for e in endings[a]["collisions"]})
    time_unit_s = scenario["reference_length_m"] / scenario["reference_speed_mps"]
    return Outcome(
        policy=record.meta["policy"]["name"], policy_version=record.meta["policy"]["version"],
        seed=int(scenario["seed"]), endings={a: dict(endings[a]) for a in agents},
        success=all(endings[a]["end"] == "goal" for a in agents),
        collision=any(endings[a]["end"] == "collision" for a in agents),
        collided_with=tuple(collided), steps=record.steps,
        time_nd=float(record.t_s[-1] - record.t_s[0]) / time_unit_s,
        min_clearance_m=nearest.distance_m, nearest=nearest.body, record=record)


@dataclass(frozen=True)
class CaseResult:
    """A case, the instance it was played on, the main policy's outcome and the comparison outcomes."""

    case: PaperCase
    instance: object  # marinetraffic.scenario.compiled.ScenarioInstance
    main: Outcome
    comparisons: tuple[Outcome, ...] = ()

    @property
    def length_m(self) -> float:
        return float(self.instance.reference_length_m)


def run_case(case: PaperCase, policy, *, seed: int = 0, compare: Sequence = (),
             on_episode: Callable[[str], None] | None = None) -> CaseResult:
    """Play ``case`` with ``policy`` (a Policy object) and each of the ``compare`` policies, from ``seed``;
    ``on_episode(policy name)`` is called after each episode."""
    from ..scenario import load

    scenario = load(case.scenario)
    instance = scenario.sample(int(seed))
    outcomes = []
    for p in (policy, *compare):
        outcomes.append(outcome_of(run_episode(scenario, p, int(seed))))
        if on_episode is not None:
            on_episode(outcomes[-1].policy)
    return CaseResult(case, instance, outcomes[0], tuple(outcomes[1:]))


# ---- the table ---------------------------------------------------------------------------------------------------

def _row(result: CaseResult, outcome: Outcome) -> dict:
    L = result.length_m
    clearance = outcome.min_clearance_m
    return {
        "case": result.case.key, "figure": result.case.figure, "group": result.case.group,
        "scenario": result.case.scenario, "scenario_hash": result.instance.content_hash,
        "policy": outcome.policy, "policy_version": outcome.policy_version, "seed": outcome.seed,
        "end": outcome.end, "success": outcome.success, "collision": outcome.collision,
        "collided_with": list(outcome.collided_with), "steps": outcome.steps,
        "time_nd": round(outcome.time_nd, 6),
        "min_clearance_m": None if not math.isfinite(clearance) else round(clearance, 6),
        "min_clearance_L": None if not math.isfinite(clearance) else round(clearance / L, 6),
        "nearest": outcome.nearest,
        "endings": {a: {"end": e["end"], "step": e["step"]} for a, e in outcome.endings.items()},
    }


def results_payload(results: Sequence[CaseResult], *, seed: int, fallback: bool = False) -> dict:
    """The content of ``results.json``: provenance (package version, commit, seed, the policies of each group with
    their versions, whether a stand-in replaced the DQN), one row per case for the main policies, and the
    comparison rows (same fields)."""
    rows = [dict(_row(r, r.main), image=r.case.filename) for r in results]
    comparisons = [_row(r, o) for r in results for o in r.comparisons]
    outcomes = [o for r in results for o in (r.main, *r.comparisons)]
    policies = {group: next((r.main.policy for r in results if r.case.group == group), None)
                for group in (STATIC, DYNAMIC)}
    policies.update(versions={o.policy: o.policy_version for o in outcomes},
                    compare=list(dict.fromkeys(o.policy for r in results for o in r.comparisons)),
                    fallback=bool(fallback))
    return {
        "format": RESULTS_FORMAT, "format_version": RESULTS_VERSION,
        "paper": "Alam, Ramkumar Sudha & Somayajula, AI on the Water: Applying DRL to Autonomous Vessel "
                 "Navigation (Sections 5-6)",
        "marinetraffic_version": __version__, "commit": provenance.git_commit()[0], "seed": int(seed),
        "policies": policies,
        "summary": {"cases": len(rows), "success": sum(r["success"] for r in rows),
                    "collisions": sum(r["collision"] for r in rows)},
        "rows": rows, "comparisons": comparisons,
    }


_COLUMNS = (("case", "case"), ("scenario", "scenario"), ("policy", "policy"), ("end", "end"),
            ("success", "success"), ("collision", "collision"), ("steps", "steps"), ("time [L/U]", "time_nd"),
            ("min clearance [L]", "min_clearance_L"), ("nearest", "nearest"))


def _cell(key: str, value) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if value is None:
        return "-"
    if key == "time_nd":
        return f"{value:.1f}"
    if key == "min_clearance_L":
        return f"{value:.2f}"
    return str(value)


def table_rows(rows: Sequence[dict]) -> tuple[list[str], list[list[str]]]:
    """(header, cells) of the results table for ``rows`` of :func:`results_payload`."""
    return [h for h, _ in _COLUMNS], [[_cell(k, r[k]) for _, k in _COLUMNS] for r in rows]


def markdown(payload: dict) -> str:
    """``results.md``: the table(s) and what the columns mean."""
    pol = payload["policies"]
    commit = payload["commit"][:10] if payload["commit"] else "unknown"
    lines = [
        "# Reproduction of the seed paper's Sections 5-6",
        "",
        f"{payload['paper']}.",
        "",
        f"marinetraffic {payload['marinetraffic_version']} (commit {commit}), seed {payload['seed']}; "
        + "; ".join(f"{group} cases steered by `{pol[group]}` (version {pol['versions'][pol[group]]})"
                    for group in (STATIC, DYNAMIC) if pol[group]) + "."
        + (" The paper's DQN policies were not registered, so a classical policy stood in." if pol["fallback"]
           else ""),
        "",
        f"{payload['summary']['success']} of {payload['summary']['cases']} cases reached the destination, "
        f"{payload['summary']['collisions']} collided.",
        "",
    ]

    def table(rows):
        header, cells = table_rows(rows)
        out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        out += ["| " + " | ".join(c) + " |" for c in cells]
        return out

    lines += table(payload["rows"])
    if payload["comparisons"]:
        lines += ["", "## Comparison policies (faint tracks in the figures)", ""] + table(payload["comparisons"])
    lines += [
        "",
        "Columns: *end* is how the episode ended (goal, collision, wandering off the route, time limit); *steps* "
        "are decision steps of 0.3 L/U; *min clearance* is the smallest distance between the ship's hull outline "
        "and any obstacle or other ship over the episode, in ship lengths (0 on contact), with the body it was "
        "measured to.",
        "",
    ]
    return "\n".join(lines)


def text_table(rows: Sequence[dict]) -> str:
    """The results table with aligned columns, for a terminal."""
    header, cells = table_rows(rows)
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h) for i, h in enumerate(header)]
    right = {"steps", "time [L/U]", "min clearance [L]"}
    fmt = lambda row: "  ".join(c.rjust(w) if h in right else c.ljust(w)  # noqa: E731
                                for c, w, h in zip(row, widths, header)).rstrip()
    return "\n".join([fmt(header), fmt(["-" * w for w in widths])] + [fmt(c) for c in cells])


# ---- the whole reproduction --------------------------------------------------------------------------------------

OVERVIEW_FILE = "paper_overview.png"
RESULTS_MD = "results.md"
RESULTS_JSON = "results.json"


@dataclass(frozen=True)
class Reproduction:
    """What :func:`reproduce_paper` played and wrote."""

    results: tuple[CaseResult, ...]
    payload: dict
    figures: tuple[Path, ...]
    overview: Path
    results_md: Path
    results_json: Path
    notes: tuple[str, ...] = ()

    @property
    def paths(self) -> tuple[Path, ...]:
        return (*self.figures, self.overview, self.results_md, self.results_json)


def reproduce_paper(out_dir: str | Path, *, cases: Iterable[str] | None = None, static_policy: str | None = None,
                    dynamic_policy: str | None = None, seed: int = 0, compare: Sequence[str] = (),
                    dpi: int = 120, on_progress: Callable[[int, int, str], None] | None = None) -> Reproduction:
    """Play the paper's ``cases`` (names as :func:`select_cases`; default all) and write their figures and tables
    into ``out_dir`` (created if missing).

    ``static_policy`` / ``dynamic_policy``: registered names or ``module:factory`` (default: the paper's DQN,
    ``dqn-paper-static`` / ``dqn-dynamic``, or :data:`FALLBACK_POLICY` while they are not registered, noted in
    ``notes`` and the tables); ``compare``: policies drawn as faint tracks and listed in the comparison table (the
    main policy of a case is not compared with itself); ``on_progress(done, total, label)`` is called after every
    episode and every file.  Raises ValueError for unknown cases, PolicyError for unknown policies, and whatever
    a policy given by name raises when it cannot be built (a missing checkpoint: FileNotFoundError).
    """
    from ..policies import PolicyError, load_policy
    from ..viz.paper_figures import case_figure, overview_figure

    chosen = select_cases(cases)
    groups_used = [g for g in (STATIC, DYNAMIC) if any(c.group == g for c in chosen)]
    default_static, default_dynamic, _ = default_policies()
    given = {STATIC: static_policy, DYNAMIC: dynamic_policy}
    defaults = {STATIC: default_static, DYNAMIC: default_dynamic}
    dqn = {STATIC: DQN_STATIC, DYNAMIC: DQN_DYNAMIC}
    policies: dict = {}
    mains: dict[str, str] = {}
    notes = []
    for group in groups_used:
        name = given[group] or defaults[group]
        if name not in policies:
            try:
                policies[name] = load_policy(name)
            except (PolicyError, ValueError, OSError, ImportError) as exc:
                # Only the default falls back: the DQN may be registered before its checkpoint ships, or torch
                # (an optional extra) may be missing.  A policy the user named fails loudly.
                if given[group] is not None or name != dqn[group]:
                    raise
                notes.append(f"{name} is registered but could not be loaded ({exc})")
                name = FALLBACK_POLICY
                policies.setdefault(name, load_policy(name))
        if given[group] is None and name != dqn[group]:
            notes.append(f"the paper's DQN is not available for the {group} cases; {name} stands in")
        mains[group] = name
    fell_back = any(given[g] is None and mains[g] != dqn[g] for g in groups_used)
    for name in dict.fromkeys(compare):
        if name not in policies:
            policies[name] = load_policy(name)

    plan = [(case, [name for name in dict.fromkeys(compare) if name != mains[case.group]]) for case in chosen]
    total = sum(1 + len(others) for _, others in plan) + len(plan) + 3
    done = 0

    def tick(label: str) -> None:
        nonlocal done
        done += 1
        if on_progress is not None:
            on_progress(done, total, label)

    results = []
    for case, others in plan:
        results.append(run_case(case, policies[mains[case.group]], seed=int(seed),
                                compare=[policies[name] for name in others],
                                on_episode=lambda name, key=case.key: tick(f"{key} {name}")))

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = []
    for result in results:
        figures.append(case_figure(result, out / result.case.filename, dpi=dpi))
        tick(result.case.filename)
    overview = overview_figure(results, out / OVERVIEW_FILE, dpi=max(60, int(dpi * 0.9)))
    tick(OVERVIEW_FILE)

    payload = results_payload(results, seed=seed, fallback=fell_back)
    results_json = atomic_write_bytes(out / RESULTS_JSON,
                                      (json.dumps(payload, indent=2, sort_keys=False) + "\n").encode())
    tick(RESULTS_JSON)
    results_md = atomic_write_bytes(out / RESULTS_MD, markdown(payload).encode())
    tick(RESULTS_MD)
    return Reproduction(tuple(results), payload, tuple(figures), overview, results_md, results_json, tuple(notes))
