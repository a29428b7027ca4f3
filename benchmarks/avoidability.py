"""How many episodes of a distribution can be won at all: a measured lower bound on the success ceiling.

    python benchmarks/avoidability.py [--scenarios encounter-dynamic-v1,paper-static-v1,paper-dynamic-v1] [--seeds 200]
                                      [--first-seed 1000000] [--rounds 5] [--batch 192] [--cpu-budget 8]
                                      [--action paper] [--policies los-pid,sbmpc,DQN] [--write-docs] [--json FILE]

Every seed of a random distribution is one deterministic episode.  For each seed this script runs the plan search of
:mod:`marinetraffic.baselines.plan_search` (its docstring describes the plans, the rounds and the budget) with the
batched env: N copies on the same episode, each flying one candidate plan.  The episode is *won* when some plan
reaches the destination (the env's ``goal`` ending), and the plan is then replayed in the standard env
(:class:`marinetraffic.envs.parallel.MarineTrafficEnv`) to confirm it; only confirmed wins count.  The share of won
seeds is a **lower bound** on the best success any policy could have on those seeds (a better search could win
more; nothing can win fewer), the counterpart of the upper bound given by seeds that every constant rudder loses
within 8 decisions (:func:`marinetraffic.baselines.dqn.evaluate.doomed_seeds`).  Seeds cut by ``--cpu-budget``
(checked between rounds) are counted and printed, since that is the one thing that makes a run depend on the
machine.

**Action mode.**  By default the scenario's own (``paper``: the 5 discrete rudders of the networks that issue 13
measures), so the bound is the ceiling of *those* actions; ``--action continuous-normalised`` searches the
continuous rudder instead (a superset of plans: its bound can only be higher, for a policy that steers finer).

**Seeds no plan wins** are classified from every candidate's ending: ``collision-at-start`` (every candidate
collides within 8 decisions: the obstacle starts within reach of the bow), ``collision`` (every candidate collides,
later), ``out-of-reach`` (some candidate avoids every collision, but none reaches the destination: wandering past it
or the time limit).  For each the best plan is replayed in the standard env to name what it hits and how fast that
moves.

Beside the bound, the success of the policies (``--policies``) on the same seeds, measured as
``benchmarks/dqn_targets.py`` measures it (:func:`marinetraffic.baselines.dqn.evaluate.evaluate`), and the seeds won
by the search or by some policy (a policy's episode is a plan too).  ``--write-docs`` writes the table into
docs/training.md between ``<!-- avoidability:begin -->`` and ``<!-- avoidability:end -->``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from marinetraffic.baselines.plan_search import SeedResult, Search, replay

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "training.md"
MARKER = "avoidability"
DEFAULT_SCENARIOS = ("encounter-dynamic-v1", "paper-static-v1", "paper-dynamic-v1")
STATIC_SCENARIOS = ("paper-static-v1",)
DQN_FOR = {"paper-static-v1": "dqn-static-plus"}  # every other scenario: dqn-dynamic-plus
DEFAULT_DQN = "dqn-dynamic-plus"
EARLY_STEPS = 8  # a collision within this many decisions is "at the start" (doomed_seeds' horizon)


# ---- seeds no plan wins ---------------------------------------------------------------------------------------


def classify(result: SeedResult) -> str:
    """Why no plan won (module docstring)."""
    if result.latest_collision_step is not None:
        return "collision-at-start" if result.latest_collision_step <= EARLY_STEPS else "collision"
    return "out-of-reach"


def describe_lost(scenario, result: SeedResult, action_mode: str) -> str:
    """The best plan replayed: its ending and, for a collision, the body it hit (speed in U, radius in L)."""
    kind, value = result.best
    rep = replay(scenario, result.seed, kind, value, action_mode)
    inst = rep["instance"]
    L, U = inst.reference_length_m, inst.reference_speed_mps
    own = next(v for v in inst.vessels if v.control == "agent")
    dest = own.route_m[-1]
    text = (f"best plan: {rep['end']} after {rep['steps']} steps, closest {result.best_closest_L:.2f} L; destination "
            f"{math.hypot(dest[0] - own.x_m, dest[1] - own.y_m) / L:.1f} L away")
    statics = inst.static_names
    for name in rep["hit"]:
        v = next((v for v in inst.vessels if v.name == name), None)
        if v is not None:
            size = f"radius {v.radius_m / L:.2f} L" if v.radius_m is not None else v.type
            text += (f"; hit {name} ({v.speed_mps / U:.2f} U, {size}, starting "
                     f"{math.hypot(v.x_m - own.x_m, v.y_m - own.y_m) / L:.1f} L away)")
        elif name in statics and statics.index(name) < len(inst.circles):
            c = inst.circles[statics.index(name)]
            gap = math.hypot(c.x_m - own.x_m, c.y_m - own.y_m) - c.radius_m
            text += f"; hit {name} (static, radius {c.radius_m / L:.2f} L, its edge {gap / L:.2f} L from the start)"
        else:
            text += f"; hit {name}"
    return text


def verify(scenario, result: SeedResult, action_mode: str) -> bool:
    kind, value = result.best
    return replay(scenario, result.seed, kind, value, action_mode)["end"] == "goal"


# ---- the table ------------------------------------------------------------------------------------------------


def policy_successes(names: list[str], scenario: str, seeds: list[int]) -> dict[str, set[int]]:
    """The seeds each policy wins, measured as benchmarks/dqn_targets.py does."""
    import torch

    from marinetraffic.baselines.dqn.evaluate import evaluate
    from marinetraffic.policies import load_policy

    torch.set_num_threads(1)  # the machine is shared: one thread, as the searches
    out = {}
    for name in names:
        policy = load_policy(name) if not name.endswith(".pt") else load_policy("dqn", checkpoint=name)
        ev = evaluate(policy, scenario, seeds)
        failed = {s for ss in ev.failures.values() for s in ss}
        out[name] = {s for s in seeds if s not in failed}
    return out


def measure(scenario: str, seeds: list[int], args, progress: bool = True) -> dict:
    from tqdm import tqdm

    t0 = time.process_time()
    search = Search(scenario, batch=args.batch, rounds=args.rounds, cpu_budget_s=args.cpu_budget,
                    action_mode=args.action)
    results = []
    bar = tqdm(seeds, desc=scenario, unit="seed", disable=not progress, file=sys.stderr)
    for seed in bar:
        res = search.run(seed)
        if res.won:
            res.verified = verify(scenario, res, search.action_mode)
            res.won = res.verified
        if not res.won:
            res.lost_class = classify(res)
            res.detail = describe_lost(scenario, res, search.action_mode)
        results.append(res)
        bar.set_postfix(won=sum(r.won for r in results))
    search_cpu = time.process_time() - t0
    names = [DQN_FOR.get(scenario, DEFAULT_DQN) if n == "DQN" else n for n in args.policies.split(",") if n]
    t1 = time.process_time()
    wins = policy_successes(names, scenario, seeds)
    won = {r.seed for r in results if r.won}
    union = won.union(*wins.values()) if wins else won
    lost = [r for r in results if not r.won]
    classes = {}
    for r in lost:
        classes[r.lost_class] = classes.get(r.lost_class, 0) + 1
    return {"scenario": scenario, "seeds": f"{seeds[0]}..{seeds[-1]}", "n": len(seeds), "won": len(won),
            "union": len(union), "action": search.action_mode,
            "policies": {n: len(w) for n, w in wins.items()},
            "policy_wins_search_lost": {n: sorted(w - won) for n, w in wins.items()},
            "lost_classes": classes, "cut": [r.seed for r in results if r.cut],
            "unverified": [r.seed for r in results if r.verified is False],
            "lost": [{"seed": r.seed, "class": r.lost_class, "candidates": r.candidates, "ends": r.ends,
                      "detail": r.detail} for r in lost],
            "won_by": _won_by(results), "candidates": int(sum(r.candidates for r in results)),
            "narrowest": _narrowest(results),
            "plan_of": {r.seed: r.plan for r in results if r.won},
            "policy_losses": {n: _losses(w, results) for n, w in wins.items()},
            "search_cpu_s": search_cpu, "policy_cpu_s": time.process_time() - t1,
            "rounds": args.rounds, "batch": args.batch, "cpu_budget_s": args.cpu_budget}


def _losses(wins: set[int], results: list[SeedResult]) -> dict[str, int]:
    """The seeds a policy loses, by what the search needed to win them: nothing but steering for the destination,
    a manoeuvre, or nothing wins them."""
    out = {"steer for the destination": 0, "a manoeuvre": 0, "no plan": 0}
    for r in results:
        if r.seed in wins:
            continue
        key = "no plan" if not r.won else r.plan if r.plan == "steer for the destination" else "a manoeuvre"
        out[key] += 1
    return out


def _narrowest(results: list[SeedResult], k: int = 5) -> list[tuple[int, int, int]]:
    """The k won seeds with the fewest winning candidates (seed, winners, candidates): how narrow a window the
    hardest won episodes leave."""
    won = [(r.ends["goal"], r.seed, r.candidates) for r in results if r.won]
    return [(seed, goals, n) for goals, seed, n in sorted(won)[:k]]


def _won_by(results: list[SeedResult]) -> dict[str, int]:
    """Winning plans by family: hold course, steer for the destination, structured manoeuvres, random, refined."""
    fam = {}
    for r in results:
        if not r.won:
            continue
        key = r.plan if r.plan in ("hold course", "steer for the destination", "random", "refined") else "structured"
        fam[key] = fam.get(key, 0) + 1
    return fam


def table(rows: list[dict]) -> str:
    """One row per scenario; the policies in the order asked, one column per place in that order (a column whose
    policy differs by scenario, the DQN network of each target, names it in its cells)."""
    width = max(len(m["policies"]) for m in rows)
    columns = []
    for k in range(width):
        names = list(dict.fromkeys(list(m["policies"])[k] for m in rows if len(m["policies"]) > k))
        columns.append(names)
    head = ("| scenario | seeds | won by a plan (lower bound) | won by a plan or a policy | "
            + "".join(" / ".join(f"`{n}`" for n in names) + " | " for names in columns) + "seeds no plan wins |")
    lines = [head, "|" + "---|" * (5 + width)]
    for m in rows:
        n = m["n"]
        cells = [f"`{m['scenario']}`", f"{m['seeds']} ({n})", f"**{m['won'] / n:.1%}** ({m['won']})",
                 f"{m['union'] / n:.1%} ({m['union']})"]
        policies = list(m["policies"].items())
        for k, names in enumerate(columns):
            if k >= len(policies):
                cells.append("-")
                continue
            name, wins = policies[k]
            cells.append((f"`{name}` " if len(names) > 1 else "") + f"{wins / n:.1%} ({wins})")
        cells.append(", ".join(f"{c} {k}" for c, k in sorted(m["lost_classes"].items())) or "none")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def notes(rows: list[dict], load: str) -> str:
    out = []
    for m in rows:
        lost = ", ".join(f"{x['seed']} ({x['class']})" for x in m["lost"]) or "none"
        won_by = ", ".join(f"{k} {v}" for k, v in sorted(m["won_by"].items()))
        extra = []
        for name, seeds in m["policy_wins_search_lost"].items():
            if seeds:
                extra.append(f"`{name}` wins {len(seeds)} seed(s) the search lost ({', '.join(map(str, seeds))})")
        if m["cut"]:
            extra.append(f"{len(m['cut'])} seed(s) stopped by the CPU budget")
        if m["unverified"]:
            extra.append(f"{len(m['unverified'])} win(s) of the batched env not confirmed by the standard env "
                         "(not counted)")
        for name, why in m["policy_losses"].items():
            phrase = {"steer for the destination": "won by steering for the destination",
                      "a manoeuvre": "won with a manoeuvre", "no plan": "won by no plan"}
            extra.append(f"`{name}` loses {sum(why.values())} seeds: " + ", ".join(
                f"{v} {phrase[k]}" for k, v in why.items() if v))
        if m["narrowest"]:
            extra.append("fewest winning plans: " + ", ".join(f"seed {s} {g} of {n}" for s, g, n in m["narrowest"]))
        out.append(f"- `{m['scenario']}` ({m['action']} rudders): won by {won_by}; {m['candidates']} candidate plans, "
                   f"{m['search_cpu_s']:.0f} CPU s for the search, {m['policy_cpu_s']:.0f} for the policies. Seeds no "
                   f"plan wins: {lost}." + (" " + "; ".join(extra) + "." if extra else ""))
    out.append(f"\nAt most {rows[0]['rounds']} rounds of {rows[0]['batch']} plans per seed, CPU budget "
               f"{rows[0]['cpu_budget_s']:g} s per seed; load average {load}.")
    return "\n".join(out)


def _load_average() -> str:
    with open("/proc/loadavg") as fh:
        return " ".join(fh.read().split()[:3])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(DEFAULT_SCENARIOS))
    parser.add_argument("--seeds", type=int, default=200, help="seeds per scenario (default 200)")
    parser.add_argument("--first-seed", type=int, default=1_000_000, help="default 1 000 000 (dqn_targets' seeds)")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of plans per seed at most (default 5)")
    parser.add_argument("--batch", type=int, default=192, help="plans per round (default 192)")
    parser.add_argument("--cpu-budget", type=float, default=8.0, help="CPU s per seed, checked between rounds")
    parser.add_argument("--action", default=None, help="action mode (default: the scenario's)")
    parser.add_argument("--policies", default=None,
                        help="comma-separated; DQN = dqn-static-plus on paper-static-v1, else dqn-dynamic-plus "
                             "(default los-pid,sbmpc,DQN; empty: none)")
    parser.add_argument("--write-docs", action="store_true", help="write the table into docs/training.md")
    parser.add_argument("--json", default=None)
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    if args.policies is None:
        args.policies = "los-pid,sbmpc,DQN"
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    rows = []
    for scenario in args.scenarios.split(","):
        m = measure(scenario, seeds, args, progress=not args.no_progress)
        rows.append(m)
        print(table([m]), flush=True)
        print(notes([m], _load_average()), flush=True)
        print()
    load = _load_average()
    text = table(rows) + "\n\n" + notes(rows, load)
    print(text)
    if args.write_docs:
        from marinetraffic.files import replace_marked_block

        replace_marked_block(DOCS, MARKER, "\n" + text + "\n\n")
    if args.json:
        from marinetraffic.files import atomic_write_text

        atomic_write_text(args.json, json.dumps(rows, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
