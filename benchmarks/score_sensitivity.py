"""Score sensitivity table: does the score order policies as a mariner would?

    python benchmarks/score_sensitivity.py [--suite public-v3] [--workers 2] [--work DIR] [--rescore] [--no-docs]

Evaluates SB-MPC with ``safety_distance_L`` 0.5, 2 (default) and 4, LOS-PID, hold-rudder at 0 and 35 deg of
rudder (circling) and random on the public suite (default ``leaderboard/suites/public-v3.yaml``) with
:func:`marinetraffic.evaluation.runner.evaluate`, keeping every episode record in ``--work`` (default
``/tmp/marinetraffic-score-sensitivity``, never the repository).  The table is then computed from those records
by the current metrics and score code, so ``--rescore`` re-grades existing records without simulating again
(a score change needs no new episodes; a simulation change needs a fresh ``--work``).  It prints the table, says
whether the expected order holds (SB-MPC 4 > default > 0.5, circling and random the two lowest), and writes it
into ``docs/scoring.md`` between the sensitivity markers with the commit, the versions and the load average.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # the worker processes import the factories below by "benchmarks.score_sensitivity"
    sys.path.insert(0, str(ROOT))

MARKER = "sensitivity"  # docs/scoring.md's <!-- sensitivity:begin --> ... <!-- sensitivity:end -->
SUITE = "public-v3"  # the current public suite (public-v2 with issue 11's scenarios and issue 13's distributions)
BASELINE = "sbmpc_default"  # the paired differences are taken against it
MODULE = "benchmarks.score_sensitivity"


# ---- the policies: module-level factories, so that spawned workers can build them by "module:factory" ----------

def _sbmpc(safety_distance_L: float):
    from marinetraffic.gnc.avoidance import SbMpcParams
    from marinetraffic.policies import load_policy

    return load_policy("sbmpc-v1", params=SbMpcParams(safety_distance_L=safety_distance_L))


def sbmpc_tight():
    return _sbmpc(0.5)


def sbmpc_default():
    from marinetraffic.policies import load_policy

    return load_policy("sbmpc-v1")  # the 0.1 planner, whose safety distance the variants change


def sbmpc_wide():
    return _sbmpc(4.0)


def los_pid():
    from marinetraffic.policies import load_policy

    return load_policy("los-pid")


def hold_rudder_0():
    from marinetraffic.policies import load_policy

    return load_policy("hold-rudder", rudder_deg=0.0)


def hold_rudder_35():
    from marinetraffic.policies import load_policy

    return load_policy("hold-rudder", rudder_deg=35.0)


def random_rudder():
    from marinetraffic.policies import load_policy

    return load_policy("random")


POLICIES = (  # (label in the table, factory name)
    ("sbmpc-v1 safety_distance_L=4", "sbmpc_wide"),
    ("sbmpc-v1 (default, 2)", "sbmpc_default"),
    ("sbmpc-v1 safety_distance_L=0.5", "sbmpc_tight"),
    ("los-pid", "los_pid"),
    ("hold-rudder rudder_deg=0", "hold_rudder_0"),
    ("hold-rudder rudder_deg=35 (circling)", "hold_rudder_35"),
    ("random", "random_rudder"),
)


# ---- running and grading ---------------------------------------------------------------------------------------

def run(work: Path, workers: int, rescore: bool, suite: str) -> dict[str, float]:
    """Evaluate every policy whose result is missing (or all unless ``rescore``); wall times in seconds."""
    from marinetraffic.evaluation import runner

    work.mkdir(parents=True, exist_ok=True)
    times = {}
    for _, factory in POLICIES:
        out = work / f"{factory}.json"
        if rescore and out.exists():
            continue
        started = time.perf_counter()
        runner.evaluate(f"{MODULE}:{factory}", suite, out=out, workers=workers,
                        backend="process" if workers > 1 else "serial", resume=True,
                        progress=lambda o, done, total, f=factory: print(f"  {f}: {done}/{total}", end="\r",
                                                                          file=sys.stderr))
        times[factory] = time.perf_counter() - started
        print(f"{factory}: {times[factory]:.0f} s", file=sys.stderr)
    return times


def grade(work: Path, suite: str) -> tuple[dict[str, dict], dict[str, dict]]:
    """The aggregate of each policy and its paired difference to the default SB-MPC on the same episodes,
    recomputed from its saved records by the current code."""
    from marinetraffic.evaluation import metrics, runner
    from marinetraffic.evaluation.record import EpisodeRecord
    from marinetraffic.evaluation.suites import load_suite

    episodes = load_suite(suite).episodes()
    out, rows_of = {}, {}
    for _, factory in POLICIES:
        records = runner.default_records_dir(work / f"{factory}.json")
        rows = []
        for e in episodes:
            path = runner.record_path(records, e.scenario_id, e.seed)
            if not path.exists():
                raise SystemExit(f"{path}: missing record; run without --rescore")
            rows += [r.to_dict() for r in metrics.evaluate_record(EpisodeRecord.load(path))]
        out[factory] = metrics.aggregate(rows)
        rows_of[factory] = rows
    paired = {f: metrics.paired_difference(rows_of[f], rows_of[BASELINE]) for f in rows_of}
    for f in rows_of:  # the same comparison on the episodes that ended alike: the score's grading of safety alone
        alike = _same_endings(rows_of[f], rows_of[BASELINE])
        paired[f]["alike"] = metrics.paired_difference([r for r in rows_of[f] if _episode(r) in alike],
                                                       [r for r in rows_of[BASELINE] if _episode(r) in alike])
    return out, paired


def _episode(row: dict) -> tuple[str, int]:
    return str(row["scenario_id"]), int(row["seed"])


def _same_endings(rows: list[dict], baseline: list[dict]) -> set[tuple[str, int]]:
    """Episodes in which every agent ended the same way (goal, collision, wandering, time limit) in both."""
    def endings(rs):
        out: dict[tuple[str, int], list] = {}
        for r in rs:
            out.setdefault(_episode(r), []).append((r["agent"], r["end"]))
        return {k: sorted(v) for k, v in out.items()}

    mine, base = endings(rows), endings(baseline)
    return {k for k in mine if base.get(k) == mine[k]}


def _pct(x) -> str:
    return "-" if x is None else f"{100 * x:.0f} %"


def _num(x, digits=2) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def _delta(d: dict) -> str:
    if d["mean"] is None:
        return "-"
    return f"{d['mean']:+.1f} [{d['ci95'][0]:+.1f}, {d['ci95'][1]:+.1f}]"


def table(aggs: dict[str, dict], paired: dict[str, dict]) -> str:
    lines = ["| policy | score [95 % CI] | vs default SB-MPC, paired [95 % CI] | same endings only: episodes, paired "
             "[95 % CI] | success | collision | near miss | median clearance (L) | p05 clearance (L) | "
             "COLREG compliance | safe compliance |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, factory in POLICIES:
        a = aggs[factory]
        lo, hi = a["score"]["ci95"]
        c = a["colreg"]
        d = paired[factory]
        delta = "-" if factory == BASELINE else _delta(d)
        alike = "-" if factory == BASELINE else f"{d['alike']['matched']}: {_delta(d['alike'])}"
        lines.append(f"| {label} | {a['score']['mean']:.1f} [{lo:.1f}, {hi:.1f}] | {delta} | {alike} | "
                     f"{_pct(a['success_rate'])} | "
                     f"{_pct(a['collision_rate'])} | {_pct(a['near_miss_rate'])} | "
                     f"{_num(a['clearance']['median_L'])} | {_num(a['clearance']['p05_L'])} | "
                     f"{_pct(c['compliance_rate'])} ({c['compliant']}/{c['judged']}) | "
                     f"{_pct(c['safe_compliance_rate'])} |")
    return "\n".join(lines)


def order_problems(aggs: dict[str, dict]) -> list[str]:
    """What breaks the mariner's order: wide > default > tight SB-MPC, circling and random the two lowest."""
    s = {f: aggs[f]["score"]["mean"] for _, f in POLICIES}
    problems = []
    if not s["sbmpc_wide"] > s["sbmpc_default"] > s["sbmpc_tight"]:
        problems.append("SB-MPC is not ordered safety_distance_L 4 > 2 > 0.5")
    bottom = sorted(s, key=s.get)[:2]
    if set(bottom) != {"hold_rudder_35", "random_rudder"}:
        problems.append(f"the two lowest are {bottom}, not circling and random")
    return problems


def write_docs(block: str) -> None:
    from marinetraffic.files import replace_marked_block

    replace_marked_block(ROOT / "docs" / "scoring.md", MARKER, f"\n{block}\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default=SUITE)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--work", type=Path, default=Path("/tmp/marinetraffic-score-sensitivity"))
    parser.add_argument("--rescore", action="store_true", help="grade existing records; simulate only what is missing")
    parser.add_argument("--no-docs", action="store_true", help="print only; leave docs/scoring.md alone")
    args = parser.parse_args()

    from marinetraffic import provenance
    from marinetraffic.evaluation import metrics

    load_before = os.getloadavg()
    run(args.work, args.workers, args.rescore, args.suite)
    aggs, paired = grade(args.work, args.suite)
    load_after = os.getloadavg()
    commit, dirty = provenance.git_commit()
    first = aggs[POLICIES[0][1]]
    problems = order_problems(aggs)
    block = "\n".join([
        f"Generated by `python benchmarks/score_sensitivity.py --suite {args.suite}` on suite {args.suite} ({first['counts']['rows']} agent "
        f"results per policy): score version {metrics.SCORE_VERSION}, metrics {metrics.METRICS_VERSION}, compliance "
        f"{first['compliance_version']}, classification {first['colreg_version']}; commit "
        f"{(commit or 'unknown')[:12]}{' (dirty)' if dirty else ''}; load average "
        f"{load_before[0]:.2f} before, {load_after[0]:.2f} after (1 min, {os.cpu_count()} CPUs).",
        "",
        table(aggs, paired),
        "",
        "Order as a mariner would (SB-MPC 4 > 2 > 0.5, circling and random at the bottom): "
        + ("holds." if not problems else "DOES NOT HOLD: " + "; ".join(problems) + "."),
    ])
    print(block)
    if not args.no_docs:
        write_docs(block)


if __name__ == "__main__":
    main()
