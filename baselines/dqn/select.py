"""Choosing a run's checkpoint on validation seeds and the fixed cases, by a rule fixed before the run ends.

    python -m marinetraffic.baselines.dqn.select RUN_DIR [RUN_DIR ...] [--top 3] [--json FILE]

Candidates: the snapshots of every run given, pooled (``RUN_DIR/snapshots/ep-*.pt``, written by ``--snapshot-every``; with
demonstrations ``ep-00000.pt`` is the network after pre-training).  The held-out target seeds (1 000 000 + i) are
never used here; they are measured once, on the chosen network, by ``benchmarks/dqn_targets.py``.

The rule (session 10, written down before the ``dynamic-plus-dqfd`` run finished; the pooling of several runs'
snapshots added before the ``dynamic-plus-dqfd-2`` run finished):

1. every candidate, greedy, on the first 200 validation seeds ``VALIDATION_BASE`` + 0 .. 199 (3 000 000 ..) of
   its config's evaluation scenario, and on the fixed cases: the paper's four dynamic encounters (dynamic networks)
   or six static cases (static networks), reached with a minimum hull clearance >= 0.5 L, and the cross-track RMS
   on the free 30 L route;
2. the ``top`` (3) best by that success (ties: the later checkpoint, then the run given first) again on 400
   further validation seeds (200 .. 599);
3. chosen: among those, the highest success on all 600 validation seeds; a candidate within ``TIE_SEEDS`` (6, 1 %
   of 600) of it that reaches more fixed cases with >= 0.5 L is preferred; then the higher success on the 600, then
   the earlier checkpoint, then the run given first.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

import numpy as np

VALIDATION_BASE = 3_000_000
FIRST, MORE = 200, 400
TIE_SEEDS = 6
CLEARANCE_L = 0.5
DYNAMIC_CASES = ("dynamic-1-v1", "dynamic-2-v1", "dynamic-3-v1", "dynamic-4-v1")
STATIC_CASES = ("static-line-1-v1", "static-line-2-v1", "static-line-3-v1", "static-path-1-v1", "static-path-2-v1",
                "square-v1")
DYNAMIC_DISTRIBUTIONS = ("encounter-dynamic-v1", "paper-dynamic-v1")
FREE_ROUTE = str(Path(__file__).resolve().parent / "scenarios" / "free-route-30l-v1.yaml")


def snapshots(run_dir) -> list[Path]:
    """A run's snapshots in episode order."""
    found = sorted(Path(run_dir, "snapshots").glob("ep-*.pt"))
    if not found:
        raise FileNotFoundError(f"no snapshots in {Path(run_dir, 'snapshots')} (train with --snapshot-every)")
    return found


def episode_of(path: Path) -> int:
    m = re.fullmatch(r"ep-(\d+)\.pt", path.name)
    if m is None:
        raise ValueError(f"{path}: not a snapshot name (ep-EEEEE.pt)")
    return int(m.group(1))


def heading_swing_deg(record, agent: str) -> float:
    """The largest swing of the agent's unwrapped heading over its episode (deg): >= 360 is a full turn."""
    i = record.vessel_index(agent)
    psi = np.unwrap(np.asarray(record.heading_rad)[:, i][np.asarray(record.active)[:, i]])
    return float(np.degrees(psi.max() - psi.min())) if psi.size else 0.0


def fixed_case(policy, scenario: str, seed: int = 0) -> dict:
    """One fixed case flown by ``policy``, measured as the leaderboard measures it (``metrics.evaluate_record`` on
    a ``run_episode`` record): its ending, minimum hull clearance, cross-track RMS and heading swing (also what
    ``benchmarks/dqn_targets.py`` reports)."""
    from marinetraffic.evaluation import metrics
    from marinetraffic.evaluation.record import run_episode

    record = run_episode(scenario, policy, seed)
    row = metrics.evaluate_record(record)[0]
    return {"scenario": Path(scenario).stem, "end": row.end, "min_clearance_L": row.min_clearance_L,
            "cross_track_rms_L": row.cross_track_rms_L, "heading_swing_deg": heading_swing_deg(record, row.agent)}


def _reached(cases: list[dict]) -> int:
    return sum(1 for c in cases if c["end"] == "goal" and c["min_clearance_L"] is not None
               and c["min_clearance_L"] >= CLEARANCE_L)


def measure_first(path: Path) -> dict:
    from .evaluate import evaluate
    from .policy import DQNPolicy

    policy = DQNPolicy(path)
    scenario = policy.checkpoint.config.evaluation_scenario
    dynamic = scenario in DYNAMIC_DISTRIBUTIONS
    ev = evaluate(policy, scenario, range(VALIDATION_BASE, VALIDATION_BASE + FIRST))
    cases = [fixed_case(policy, s) for s in (DYNAMIC_CASES if dynamic else STATIC_CASES)]
    return {"snapshot": str(path), "run": str(path.parent.parent), "episode": episode_of(path), "scenario": scenario,
            "wins_first": ev.counts.get("goal", 0), "ends_first": ev.counts, "cases": cases,
            "cases_reached": _reached(cases), "free_route_rms_L": fixed_case(policy, FREE_ROUTE)["cross_track_rms_L"]}


def measure_more(row: dict) -> dict:
    from .evaluate import evaluate
    from .policy import DQNPolicy

    ev = evaluate(DQNPolicy(row["snapshot"]), row["scenario"],
                  range(VALIDATION_BASE + FIRST, VALIDATION_BASE + FIRST + MORE))
    return {**row, "wins_more": ev.counts.get("goal", 0), "ends_more": ev.counts,
            "wins_600": row["wins_first"] + ev.counts.get("goal", 0)}


def choose(finalists: list[dict]) -> dict:
    """Rule step 3 (module docstring); ``order`` is a candidate's place in the pooled list (runs as given)."""
    best = max(r["wins_600"] for r in finalists)
    near = [r for r in finalists if r["wins_600"] >= best - TIE_SEEDS]
    return min(near, key=lambda r: (-r["cases_reached"], -r["wins_600"], r["episode"], r.get("order", 0)))


def select(run_dirs, *, top: int = 3, progress: bool = True) -> dict:
    t0 = time.process_time()
    if isinstance(run_dirs, (str, Path)):
        run_dirs = [run_dirs]
    paths = [p for d in run_dirs for p in snapshots(d)]
    first = []
    for order, p in enumerate(paths):
        first.append({**measure_first(p), "order": order})
        if progress:
            r = first[-1]
            print(f"{p.parent.parent.name}/{p.name}: {r['wins_first']}/{FIRST} validation, fixed cases {r['cases_reached']}, free route "
                  f"RMS {r['free_route_rms_L']:.2f} L", file=sys.stderr, flush=True)
    ranked = sorted(first, key=lambda r: (-r["wins_first"], -r["episode"], r["order"]))[:top]
    finalists = [measure_more(r) for r in ranked]
    chosen = choose(finalists)
    with open("/proc/loadavg") as fh:
        load = " ".join(fh.read().split()[:3])
    return {"runs": [str(d) for d in run_dirs], "first": first, "finalists": finalists, "chosen": chosen["snapshot"],
            "cpu_s": time.process_time() - t0, "load": load}


def table(result: dict) -> str:
    more = {r["snapshot"]: r for r in result["finalists"]}
    lines = ["| run | checkpoint (episodes) | validation 200 | fixed cases >= 0.5 L | free-route RMS | validation 600 |",
             "|---|---|---|---|---|---|"]
    for r in result["first"]:
        f = more.get(r["snapshot"])
        mark = " **chosen**" if r["snapshot"] == result["chosen"] else ""
        lines.append(f"| {Path(r['run']).name} | {r['episode']}{mark} | {r['wins_first'] / FIRST:.1%} | {r['cases_reached']} of "
                     f"{len(r['cases'])} | {r['free_route_rms_L']:.2f} L | "
                     + (f"{f['wins_600'] / (FIRST + MORE):.1%}" if f else "-") + " |")
    return "\n".join(lines) + f"\n\n{result['cpu_s']:.0f} CPU s, load average {result['load']}."


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m marinetraffic.baselines.dqn.select",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", nargs="+", metavar="RUN_DIR")
    parser.add_argument("--top", type=int, default=3)
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    result = select(args.run_dirs, top=args.top)
    print(table(result))
    print(f"chosen: {result['chosen']}")
    if args.json:
        from marinetraffic.files import atomic_write_text

        atomic_write_text(args.json, json.dumps(result, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
