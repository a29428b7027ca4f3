"""The Imazu table of the SB-MPC avoiders: ``python benchmarks/imazu_table.py [--policies sbmpc-v1 sbmpc]
[--cases 1 13] [--write-docs] [--extra]``.

Per Imazu case (seed 0) and policy: the ending (goal / collision / ...), the minimum hull clearance in own ship
lengths, the side of the first course action (S starboard / P port / - none: the first decision whose planned
course offset is not the nominal one), the number of reversals of the planned course offset (the offset series,
counting every change of the direction in which it moves), and the compliance v2 verdicts of the episode's
encounters (:func:`marinetraffic.evaluation.compliance.encounters` on the episode record: c compliant, v
violation, n not judged; the violated rules in brackets).  A summary line per policy counts the targets of issue 11.
``--extra`` adds the colregs family and the land scenarios (ending, clearance, groundings).  ``--write-docs`` writes
the table into docs/baselines.md between its ``imazu-table`` markers.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
IMAZU = tuple(range(1, 23))
COLREGS_FAMILY = ("head-on-v1", "head-on-v2", "crossing-give-way-v1", "crossing-stand-on-v1", "crossing-stand-on-v2",
                  "overtaking-v2", "being-overtaken-v2", "being-overtaken-v3")
LAND = ("narrow-channel-v1", "narrow-channel-v2", "narrow-channel-v3", "island-crossing-v1", "channel-bend-v1",
        "harbour-entrance-v1")


@dataclass
class Row:
    scenario: str
    policy: str
    end: str
    clearance_L: float
    first_side: str
    reversals: int
    verdicts: list[tuple[str, str, str, tuple[str, ...]]]  # (target, situation, verdict, rules)
    grounded: bool


def _offset_recorder(policy):
    """Wrap the policy's course_offset to log the planner's chosen offset (v2: the grid offset relative to the
    path angle, None when nominal; v1: the offset added to the LOS course)."""
    log: dict[str, list] = {}
    inner = policy.course_offset

    def course_offset(agent, nav, memory, psi_los):
        out = inner(agent, nav, memory, psi_los)
        state = policy._plans[agent]
        if hasattr(state, "nominal"):
            log.setdefault(agent, []).append(None if state.nominal[0] else float(state.chosen_offset_rad[0]))
        else:
            log.setdefault(agent, []).append(float(state.course_offset_rad[0]) or None)
        return out

    policy.course_offset = course_offset
    return log


def reversals(series) -> int:
    """Changes of direction of the offset series (nominal = 0)."""
    values = [0.0 if v is None else v for v in series]
    steps = [b - a for a, b in zip(values, values[1:]) if abs(b - a) > 1e-9]
    return sum(1 for a, b in zip(steps, steps[1:]) if (a > 0) != (b > 0))


def first_side(series) -> str:
    for v in series:
        if v is not None and abs(v) > 1e-9:
            return "S" if v > 0 else "P"
    return "-"


def play(scenario: str, policy_name: str, seed: int = 0, options: dict | None = None) -> list[Row]:
    from marinetraffic.evaluation import compliance
    from marinetraffic.evaluation.clearance import min_clearance
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy

    policy = load_policy(policy_name, **(options or {}))
    log = _offset_recorder(policy)
    record = run_episode(scenario, policy, seed)
    rows = []
    for agent in record.agents:
        ending = record.ending(agent)
        length = record.meta["vessels"]["length_m"][record.vessel_index(agent)]
        clear = min_clearance(record, agent)
        kinds = {c.get("kind") for c in ending.get("collisions", [])} if ending.get("collisions") else set()
        grounded = bool(kinds & {"land", "boundary", "static"})
        verdicts = [(e.target, e.situation, e.verdict, e.rules_violated)
                    for e in compliance.encounters(record, agent)]
        series = log.get(agent, [])
        rows.append(Row(scenario, policy_name, ending["end"], clear.distance_m / length, first_side(series),
                        reversals(series), verdicts, grounded))
    return rows


def _verdict_text(verdicts) -> str:
    parts = []
    for _, situation, verdict, rules in verdicts:
        short = {"compliant": "c", "violation": "v", "not-judged": "n"}[verdict]
        parts.append(f"{situation} {short}" + (f" ({', '.join(rules)})" if rules else ""))
    return "; ".join(parts) or "-"


def table(rows: list[Row], policies: list[str]) -> str:
    lines = ["| case | " + " | ".join(policies) + " |", "|---|" + "---|" * len(policies)]
    by = {(r.scenario, r.policy): r for r in rows}
    for scenario in dict.fromkeys(r.scenario for r in rows):
        cells = []
        for p in policies:
            r = by.get((scenario, p))
            if r is None:
                cells.append("")
                continue
            cells.append(f"{r.end}, {r.clearance_L:.2f} L, first {r.first_side}, {r.reversals} rev; "
                         f"{_verdict_text(r.verdicts)}")
        name = scenario.removeprefix("imazu-").removesuffix("-v1") if scenario.startswith("imazu-") else scenario
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def summary(rows: list[Row], policy: str) -> str:
    mine = [r for r in rows if r.policy == policy]
    imazu = [r for r in mine if r.scenario.startswith("imazu-")]
    reached = sum(r.end == "goal" for r in imazu)
    collided = sum(r.end == "collision" for r in imazu)
    clear = sum(r.clearance_L >= 1.0 for r in imazu)
    port_first = sum(r.first_side == "P" and any(v[1] in ("head-on", "crossing-give-way") for v in r.verdicts)
                     for r in imazu)
    judged = [v for r in mine if r.scenario.startswith("imazu-") or r.scenario in COLREGS_FAMILY for v in r.verdicts]
    compliant = sum(v[2] == "compliant" for v in judged)
    grounded = sum(r.grounded for r in mine if r.scenario in LAND or "land" in r.scenario)
    return (f"{policy}: Imazu reached {reached}/{len(imazu)}, collisions {collided}, clearance >= 1 L in "
            f"{clear}/{len(imazu)}, port first action with a give-way/head-on target {port_first}; encounters "
            f"compliant {compliant}/{len(judged)} ({100.0 * compliant / max(len(judged), 1):.0f} %); "
            f"groundings on land scenarios {grounded}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--policies", nargs="+", default=["sbmpc-v1", "sbmpc"])
    parser.add_argument("--cases", nargs="+", type=int, default=list(IMAZU))
    parser.add_argument("--extra", action="store_true", help="also the colregs family and the land scenarios")
    parser.add_argument("--write-docs", action="store_true")
    parser.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                        help="a planner setting for the v2 policy (sbmpc), e.g. close_range_L=5 (repeatable)")
    args = parser.parse_args(argv)
    scenarios = [f"imazu-{c:02d}-v1" for c in args.cases]
    if args.extra:
        scenarios += list(COLREGS_FAMILY) + list(LAND)
    options = {}
    for item in args.option:
        name, _, value = item.partition("=")
        options[name] = float(value)
    rows: list[Row] = []
    for s in scenarios:
        for p in args.policies:
            rows += play(s, p, options=options if p == "sbmpc" else None)
            r = rows[-1]
            print(f"{s:24s} {p:9s} {r.end:11s} {r.clearance_L:6.2f} L  first {r.first_side} rev {r.reversals:2d}  "
                  f"{_verdict_text(r.verdicts)}", file=sys.stderr, flush=True)
    text = table(rows, args.policies)
    sums = "\n".join(f"- {summary(rows, p)}" for p in args.policies)
    load = " ".join(open("/proc/loadavg").read().split()[:3]) if os.path.exists("/proc/loadavg") else "n/a"
    print(text)
    print()
    print(sums)
    print(f"(load average {load})")
    if args.write_docs:
        from marinetraffic.files import replace_marked_block

        replace_marked_block(ROOT / "docs" / "baselines.md", "imazu-table", f"\n{text}\n\n{sums}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
