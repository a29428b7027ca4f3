"""Do the encounter distributions test avoidance?  LOS-PID and SB-MPC success rates on each.

    python benchmarks/avoidance_calibration.py [--seeds 0-99] [--policies los-pid,sbmpc] [--scenarios ID,...]
                                               [--no-docs]

Plays every policy on every scenario (default :data:`SCENARIOS`: the encounter-rich dynamic distribution and the
random COLREG encounter families) on the given seeds, one process, episode by episode, through the runner's
own path (:func:`marinetraffic.evaluation.record.run_episode` and :func:`marinetraffic.evaluation.metrics.
evaluate_record`, what ``marinetraffic evaluate`` scores with), and prints the success rate of each with its seeds.
The calibration target (issue 13): LOS-PID, which avoids nothing, succeeds in at most 60 % of the episodes of each.
The table goes into ``docs/scenarios.md`` between the ``avoidance-calibration`` markers with the commit, the seeds
and the load average.  The rates are measured, never asserted by a test.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = "avoidance-calibration"
SCENARIOS = ("encounter-dynamic-v1", "encounters-random-v1", "head-on-random-v1", "crossing-give-way-random-v1",
             "crossing-stand-on-random-v1", "overtaking-random-v1", "being-overtaken-random-v1")
POLICIES = ("los-pid", "sbmpc")
LOS_PID_TARGET = 0.60


def rates(policy_name: str, scenario_id: str, seeds) -> dict:
    """Success, collision and other endings of ``policy_name`` on ``scenario_id`` over ``seeds``."""
    from marinetraffic import scenario as scenarios
    from marinetraffic.evaluation import metrics
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy

    policy = load_policy(policy_name)
    loaded = scenarios.load(scenario_id)
    ends: dict[str, int] = {}
    clearances = []
    t0 = time.process_time()
    for seed in seeds:
        row = metrics.evaluate_record(run_episode(loaded, policy, int(seed)))[0]
        ends[row.end] = ends.get(row.end, 0) + 1
        if row.min_clearance_L is not None:
            clearances.append(row.min_clearance_L)
    n = len(seeds)
    return {"policy": policy_name, "scenario": scenario_id, "episodes": n, "success": ends.get("goal", 0) / n,
            "collision": ends.get("collision", 0) / n, "ends": ends, "cpu_s": time.process_time() - t0}


def table(results: list[dict], seeds_text: str) -> str:
    policies = list(dict.fromkeys(r["policy"] for r in results))
    by = {(r["scenario"], r["policy"]): r for r in results}
    head = "| scenario | " + " | ".join(f"{p} success (collision)" for p in policies) + " | LOS-PID <= 60 % |"
    lines = [head, "|---" * (len(policies) + 2) + "|"]
    for sid in dict.fromkeys(r["scenario"] for r in results):
        cells = []
        for p in policies:
            r = by.get((sid, p))
            cells.append(f"{r['success']:.0%} ({r['collision']:.0%})" if r else "-")
        los = by.get((sid, "los-pid"))
        verdict = "-" if los is None else ("yes" if los["success"] <= LOS_PID_TARGET else "**no**")
        lines.append(f"| `{sid}` | " + " | ".join(cells) + f" | {verdict} |")
    n = results[0]["episodes"] if results else 0
    lines.append("")
    lines.append(f"{n} episodes each, seeds {seeds_text}.")
    return "\n".join(lines)


def _commit() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv=None) -> int:
    from marinetraffic.evaluation.adhoc import parse_seeds

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-99", help="seeds to play (default 0-99)")
    parser.add_argument("--policies", default=",".join(POLICIES))
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--no-docs", action="store_true", help="print only; leave docs/scenarios.md alone")
    args = parser.parse_args(argv)
    seeds = parse_seeds(args.seeds)
    results = []
    for sid in args.scenarios.split(","):
        for name in args.policies.split(","):
            r = rates(name, sid, seeds)
            results.append(r)
            print(f"{sid:32s} {name:10s} success {r['success']:6.1%} collision {r['collision']:6.1%} "
                  f"ends {r['ends']} ({r['cpu_s']:.0f} CPU s)", flush=True)
    text = table(results, args.seeds)
    with open("/proc/loadavg") as fh:
        load = " ".join(fh.read().split()[:3])
    text += f"  Measured at commit {_commit()}, load average {load}.\n"
    print(text)
    if not args.no_docs:
        from marinetraffic.files import replace_marked_block

        replace_marked_block(ROOT / "docs" / "scenarios.md", MARKER, "\n" + text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
