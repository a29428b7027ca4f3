"""The PPO model card's COLREG check on validation seeds: the judge (compliance v2, through
:func:`marinetraffic.evaluation.metrics.evaluate_record` on each episode's record) over the training scenarios with
ships to meet, on seeds ``VALIDATION_SEED_BASE + i`` (the project's selection seeds: never training seeds, which are
>= 2**62, nor suite seeds).  For choosing between pilots and runs without looking at a suite.

    python -m marinetraffic.baselines.ppo.compliance_check [--checkpoint ppo] [--episodes 20]

Prints, per scenario and over all: agent ships, goal and collision rates, encounters judged, the compliance rate
and, by situation, compliant / judged; then how often the checks that decide Rules 14, 15 and 17 failed.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

from marinetraffic.evaluation import metrics
from marinetraffic.evaluation.compliance import VERDICT_COMPLIANT, VERDICT_VIOLATION
from marinetraffic.evaluation.record import run_episode

from .policy import PPOPolicy

VALIDATION_SEED_BASE = 3_000_000
SCENARIOS = ("crossing-give-way-random-v1", "head-on-random-v1", "crossing-stand-on-random-v1",
             "encounters-random-v1", "multi-crossing-v2")
"""Training-library scenarios with ships whose situations the rules settle (multi-crossing-v2: four agent ships,
all steered by the policy)."""
WATCHED_CHECKS = ("15 no turn to port", "15 does not cross ahead", "14 no turn to port", "14 alters to starboard",
                  "14 port to port", "17(a)(i) keeps course and speed", "17(c) no port turn for a vessel to port",
                  "8(b) readily apparent", "8(d) safe distance")


def scenario_rows(policy: PPOPolicy, scenario: str, episodes: int) -> list[dict]:
    """The result rows (one per agent ship) of ``episodes`` episodes on seeds VALIDATION_SEED_BASE + i."""
    rows = []
    for i in range(episodes):
        record = run_episode(scenario, policy, VALIDATION_SEED_BASE + i)
        rows += [r.to_dict() for r in metrics.evaluate_record(record)]
    return rows


def summary(rows: list[dict]) -> dict:
    """Agents, goal and collision rates, judged and compliant encounters (overall and by situation) and the
    failures of :data:`WATCHED_CHECKS`."""
    judged, compliant, failed = Counter(), Counter(), Counter()
    for r in rows:
        for e in r.get("colreg") or []:
            if e["verdict"] not in (VERDICT_COMPLIANT, VERDICT_VIOLATION):
                continue
            judged[e["situation"]] += 1
            compliant[e["situation"]] += e["verdict"] == VERDICT_COMPLIANT
            for c in e["checks"]:
                if c["ok"] is False and c["name"] in WATCHED_CHECKS:
                    failed[c["name"]] += 1
    n = len(rows)
    total_judged = sum(judged.values())
    return {"agents": n, "goal": sum(r["end"] == "goal" for r in rows) / n if n else float("nan"),
            "collision": sum(bool(r["collision"]) for r in rows) / n if n else float("nan"),
            "judged": total_judged, "compliant": sum(compliant.values()),
            "compliance": sum(compliant.values()) / total_judged if total_judged else float("nan"),
            "by_situation": {s: (compliant[s], judged[s]) for s in sorted(judged)}, "failed": dict(failed)}


def _line(name: str, s: dict) -> str:
    by = ", ".join(f"{k} {c}/{j}" for k, (c, j) in s["by_situation"].items())
    return (f"{name:<28} {s['agents']:>4} {s['goal']:>6.0%} {s['collision']:>6.0%} {s['judged']:>6} "
            f"{s['compliance']:>6.0%}   {by}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--checkpoint", default="ppo")
    parser.add_argument("--episodes", type=int, default=20, help="episodes per scenario")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error("--episodes must be at least 1")
    policy = PPOPolicy(args.checkpoint)
    print(f"policy ppo {policy.version} ({policy.path}); seeds {VALIDATION_SEED_BASE} + i")
    print(f"{'scenario':<28} {'ags':>4} {'goal':>6} {'coll':>6} {'judged':>6} {'compl':>6}   by situation")
    every = []
    for sid in SCENARIOS:
        t = time.perf_counter()
        rows = scenario_rows(policy, sid, args.episodes)
        every += rows
        print(_line(sid, summary(rows)) + f"   ({time.perf_counter() - t:.0f} s)", flush=True)
    s = summary(every)
    print(_line("all", s))
    print("failed checks: " + ", ".join(f"{k} {s['failed'].get(k, 0)}" for k in WATCHED_CHECKS))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
