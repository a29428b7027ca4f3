"""The DQN-plus targets of issue 13, measured: one table per network.

    python benchmarks/dqn_targets.py [--policies dqn-static-plus,dqn-dynamic-plus,dqn-static,dqn-dynamic]
                                     [--seeds 200] [--json FILE]

For each policy (a registered name or a checkpoint path):

- success on held-out seeds (1 000 000 + i, never used in training: training seeds are >= 2**62) of the paper's
  static distribution ``paper-static-v1`` (static networks) or of the encounter-rich ``encounter-dynamic-v1``
  (dynamic networks: those which observe v_x, v_y, or are evaluated on a dynamic distribution); target >= 95 %
  static, >= 90 % dynamic;
- the paper's six static cases (static networks) or four dynamic encounters (dynamic networks): reached, and the
  minimum hull clearance (target: every case reached with >= 0.5 L);
- cross-track RMS on a free 30 L route (``baselines/dqn/scenarios/free-route-30l-v1.yaml``; target <= 0.3 L);
- circling in the head-on and overtaking library scenarios: the largest swing of the unwrapped heading over the
  episode (a full turn is >= 360 deg; target: none).

Metrics are :func:`marinetraffic.evaluation.metrics.evaluate_record`'s (the leaderboard's) on
:func:`marinetraffic.evaluation.record.run_episode` records; the success rates come from
:func:`marinetraffic.baselines.dqn.evaluate.evaluate` on the held-out seeds.  Nothing is asserted: it prints what
it measures.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

# the fixed cases, the free route and how one is measured: the checkpoint selection's (which flies them on validation)
from marinetraffic.baselines.dqn.select import DYNAMIC_CASES, DYNAMIC_DISTRIBUTIONS, FREE_ROUTE, STATIC_CASES
from marinetraffic.baselines.dqn.select import fixed_case as case

CIRCLING_CASES = ("head-on-v1", "overtaking-v1", "overtaking-v2")
TARGETS = {"static_success": 0.95, "dynamic_success": 0.90, "clearance_L": 0.5, "cross_track_rms_L": 0.3,
           "full_turn_deg": 360.0}


def measure(name: str, n_seeds: int) -> dict:
    from marinetraffic.baselines.dqn.evaluate import evaluate, held_out_seeds
    from marinetraffic.policies import load_policy

    policy = load_policy(name) if not name.endswith(".pt") else load_policy("dqn", checkpoint=name)
    # Dynamic networks: the paper's 9 values, or any observation of a network evaluated on a dynamic distribution
    # (the neighbours observation has 7 + 7 k values whatever the obstacles do).
    dynamic = policy.observation_size == 9 or policy.checkpoint.config.evaluation_scenario in DYNAMIC_DISTRIBUTIONS
    t0 = time.process_time()
    distribution = "encounter-dynamic-v1" if dynamic else "paper-static-v1"
    seeds = held_out_seeds(n_seeds)
    ev = evaluate(policy, distribution, seeds)
    out = {"policy": name, "kind": "dynamic" if dynamic else "static", "distribution": distribution,
           "seeds": f"{seeds[0]}..{seeds[-1]}", "success": ev.success_rate, "ends": ev.counts,
           "cases": [case(policy, s) for s in (DYNAMIC_CASES if dynamic else STATIC_CASES)],
           "free_route": case(policy, FREE_ROUTE),
           "circling": [case(policy, s) for s in CIRCLING_CASES]}
    if dynamic:  # the paper's own dynamic distribution too, for comparison with the Table 1 network
        paper = evaluate(policy, "paper-dynamic-v1", seeds)
        out["paper_dynamic_success"] = paper.success_rate
    out["cpu_s"] = time.process_time() - t0
    return out


def _fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def report(m: dict) -> str:
    target = TARGETS["dynamic_success" if m["kind"] == "dynamic" else "static_success"]
    lines = [f"### `{m['policy']}` ({m['kind']})", "",
             "| target | measured | met |", "|---|---|---|",
             f"| success on `{m['distribution']}`, held-out seeds {m['seeds']} >= {target:.0%} | {m['success']:.1%} "
             f"({', '.join(f'{k} {v}' for k, v in m['ends'].items() if v)}) | "
             f"{'yes' if m['success'] >= target else 'no'} |"]
    if "paper_dynamic_success" in m:
        lines.append(f"| (for comparison) success on `paper-dynamic-v1`, same seeds | {m['paper_dynamic_success']:.1%} "
                     "| - |")
    for c in m["cases"]:
        ok = c["end"] == "goal" and c["min_clearance_L"] is not None and c["min_clearance_L"] >= TARGETS["clearance_L"]
        lines.append(f"| `{c['scenario']}` reached with clearance >= 0.5 L | {c['end']}, clearance "
                     f"{_fmt(c['min_clearance_L'])} L | {'yes' if ok else 'no'} |")
    f = m["free_route"]
    lines.append(f"| cross-track RMS on the free 30 L route <= 0.3 L | {_fmt(f['cross_track_rms_L'])} L ({f['end']}) | "
                 f"{'yes' if f['cross_track_rms_L'] <= TARGETS['cross_track_rms_L'] else 'no'} |")
    for c in m["circling"]:
        lines.append(f"| no full turn in `{c['scenario']}` | heading swing {c['heading_swing_deg']:.0f} deg "
                     f"({c['end']}, clearance {_fmt(c['min_clearance_L'])} L) | "
                     f"{'yes' if c['heading_swing_deg'] < TARGETS['full_turn_deg'] else 'no'} |")
    lines.append("")
    lines.append(f"{m['cpu_s']:.0f} CPU s.")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", default="dqn-static-plus,dqn-dynamic-plus,dqn-static,dqn-dynamic")
    parser.add_argument("--seeds", type=int, default=200, help="held-out seeds per distribution (default 200)")
    parser.add_argument("--json", default=None, help="also write the measurements to this JSON file")
    args = parser.parse_args(argv)
    results = []
    for name in args.policies.split(","):
        m = measure(name, args.seeds)
        results.append(m)
        print(report(m), flush=True)
        print()
    with open("/proc/loadavg") as fh:
        print("load average", " ".join(fh.read().split()[:3]))
    if args.json:
        from marinetraffic.files import atomic_write_text

        atomic_write_text(args.json, json.dumps(results, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
