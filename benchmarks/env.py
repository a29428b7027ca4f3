"""Environment speed: steps per second of the marinetraffic envs, side by side with highway-env and MPE, in one run.

    python benchmarks/env.py [--seconds S] [--quick] [--only-marinetraffic] [--json results.json]
                             [--scaling | --scaling-only] [--cell-seconds S] [--write-readme]

Rows (each timed over at least ``--seconds`` of wall time after a warm-up episode that also compiles the kernels;
resets are part of the timed loop, as they are in training):

* ``PaperStatic-v0`` through the PettingZoo parallel API and through ``gymnasium.make`` (with Gymnasium's default
  wrappers, as users get it), uniformly random actions from the paper's five rudder commands;
* joint steps/s (one ``step`` moves every ship) of a fleet of 10 agent ships + 10 autopilot ships, and of
  50 + 50 = 100 ships: built here as compiled scenario instances, ships on parallel lanes 8 L apart in alternating
  directions (so every pair's CPA is computed and nobody collides), agents holding 0 deg rudder so that every agent
  stays live for the whole 160-step episode (random rudders would end agents early and flatter the figure);
* highway-env ``highway-fast-v0`` (random actions) and PettingZoo MPE ``simple_spread`` with N = 10 (package
  ``mpe2``, random actions), if installed, else "not installed".

The scaling table (``--scaling``, or ``--scaling-only`` for the table alone): microseconds per joint step per CPU
second for 1 to 1 000 ships and 1 to 100 agents, the ships on a grid of lanes at a fixed density (lanes 8 L apart
in alternating directions, 16 L between ships along a lane, so the area grows with the fleet), agents spread
evenly among autopilot ships, ``infos="light"`` (where the package has it); each cell is paired with a fixed peer
measured just before it (Gymnasium's CartPole-v1, whose code does not change with ours), so that figures from runs
on a loaded machine, or from the old code (``PYTHONPATH=old-checkout python benchmarks/env.py --scaling-only``),
compare as "CartPole steps per joint step".  Every cell and target row also splits its CPU time between the
steps and the episode resets (one per 160-step episode, a new world each): us per step without the resets and ms
per reset, so that a reset's cost is seen, not hidden in (or left out of) the per-step figure; the issue-13
verdicts are given for both.  Then the issue-13 target rows on the lane fleets above: 100 agents,
and 1 agent among 1 000 autopilot ships, with both info modes (and 1 agent among 100, for the growth on lanes).

``--components`` (with ``--scaling`` or ``--scaling-only``) also splits the target rows' steps into their compiled
parts, each called alone on the same state: the world's step kernel (guidance, autopilot and dynamics of every ship),
the collision check, the sensing-and-scoring kernel, and the rest (Python: phases, dicts, infos).  Each figure is
the smallest over many short blocks of CPU time: a loaded machine only ever adds to a block.

Targets (issue 4, this 2-core machine): >= 20 000 steps/s single ship; >= 3 000 joint steps/s for 10 agents + 10
autopilot ships (5x MPE simple_spread at N = 10).  Issue 13: <= 300 us per joint step at 100 agents, <= 1.2 ms at
1 000 autopilot ships + 1 agent, cost growing no faster than linearly in the number of ships at fixed density.
The machine may be shared: the load average is printed with the figures, and wall-clock figures taken under load
are lower bounds.  Every row therefore also gives steps per CPU second of this process (``time.process_time``),
which a loaded machine disturbs far less; a target is "met in CPU time" when only that figure reaches it.
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import platform
import time

import numpy as np

TARGET_SINGLE = 20_000.0
TARGET_FLEET = 3_000.0
TARGET_100_AGENTS_US = 300.0
TARGET_1000_SHIPS_US = 1_200.0
SCALING_SHIPS = (1, 10, 100, 1_000)
SCALING_AGENTS = (1, 10, 100)


# ---- marinetraffic rows -----------------------------------------------------------------------------------------

def _timed(step, reset, seconds: float) -> tuple[float, float]:
    """Steps per second of ``step()`` (returns True when the episode is over) over at least ``seconds`` of wall
    time: (per wall second, per CPU second of this process).  On a shared machine the wall figure drops with the
    load while the CPU-time figure stays close to what an idle machine gives.  Episode resets are in the timed
    loop, as they are in training (:func:`_timed_split` also separates them)."""
    return _timed_split(step, reset, seconds)[:2]


def _timed_split(step, reset, seconds: float) -> tuple[float, float, float, float, int]:
    """:func:`_timed`, and the CPU time it spent split between steps and resets: (steps per wall second, steps per
    CPU second, CPU us per step without the resets, CPU us per reset, resets timed).  The two CPU figures add up
    to the first: us per step with resets = us per step + resets x us per reset / steps."""
    reset()
    done = False
    while not done:  # warm-up episode: JIT compilation, caches
        done = step()
    reset()
    n = 0
    resets = 0
    reset_cpu = 0.0
    start = time.perf_counter()
    cpu_start = time.process_time()
    deadline = start + seconds
    while True:
        for _ in range(100):
            if step():
                t = time.process_time()
                reset()
                reset_cpu += time.process_time() - t
                resets += 1
            n += 1
        now = time.perf_counter()
        if now >= deadline:
            cpu = max(time.process_time() - cpu_start, 1e-9)
            per_reset = reset_cpu / resets * 1e6 if resets else float("nan")
            return n / (now - start), n / cpu, (cpu - reset_cpu) / n * 1e6, per_reset, resets


def bench_paper_pettingzoo(seconds: float) -> tuple[float, float]:
    import marinetraffic

    env = marinetraffic.parallel_env(marinetraffic.PAPER_STATIC_SCENARIO)
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 5, size=1 << 16).tolist()
    agent = env.possible_agents[0]
    state = {"i": 0, "seed": 0}

    def reset():
        state["seed"] += 1
        env.reset(seed=state["seed"])

    def step():
        state["i"] = (state["i"] + 1) & 0xFFFF
        env.step({agent: actions[state["i"]]})
        return not env.agents

    return _timed(step, reset, seconds)


def bench_paper_gymnasium(seconds: float) -> tuple[float, float]:
    import gymnasium

    import marinetraffic  # noqa: F401  (registers the ids)

    env = gymnasium.make("marinetraffic/PaperStatic-v0")
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 5, size=1 << 16).tolist()
    state = {"i": 0, "seed": 0}

    def reset():
        state["seed"] += 1
        env.reset(seed=state["seed"])

    def step():
        state["i"] = (state["i"] + 1) & 0xFFFF
        _, _, terminated, truncated, _ = env.step(actions[state["i"]])
        return terminated or truncated

    return _timed(step, reset, seconds)


class _Fixed:
    """A scenario object for the env: the same compiled instance for every seed."""

    def __init__(self, instance):
        self.instance = instance
        self.id = instance.id
        self.eval_seeds = (0,)

    def sample(self, seed=None):
        return self.instance


def fleet_scenario(n_agents: int, n_autopilot: int, *, max_steps: int = 160) -> _Fixed:
    """Ships on parallel lanes 8 L apart, alternate lanes north- and south-bound, agents and autopilot ships
    interleaved; every route runs 200 L, beyond any 160-step episode (48 L at 1 U)."""
    from marinetraffic.scenario.compiled import ScenarioInstance, Termination, VesselSpec
    from marinetraffic.sim.vessels import KCS

    L, U = KCS.length_m, KCS.design_speed_mps
    kinds = []  # agent, autopilot, agent, autopilot, ... across the lanes
    for j in range(max(n_agents, n_autopilot)):
        kinds += ["agent"] * (j < n_agents) + ["autopilot"] * (j < n_autopilot)
    vessels = []
    for lane, control in enumerate(kinds):
        north = lane % 2 == 0
        y = lane * 8.0 * L
        x0, x1 = (0.0, 200.0 * L) if north else (200.0 * L, 0.0)
        vessels.append(VesselSpec(f"{control}{lane}", "kcs", control, x0, y, 0.0 if north else math.pi, U,
                                  np.array([[x1, y]])))
    instance = ScenarioInstance(
        id=f"bench-fleet-{n_agents}a-{n_autopilot}p-v1", family="bench", description="", content_hash="0" * 64,
        seed=None, dt_s=0.3 * L / U, max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U,
        current_mps=(0.0, 0.0), vessels=tuple(vessels), termination=Termination(0.5 * L, 0.5 * L, max_steps=max_steps))
    return _Fixed(instance)


def grid_fleet(n_agents: int, n_ships: int, *, max_steps: int = 160) -> _Fixed:
    """``n_ships`` ships at a fixed density: ceil(sqrt(2 N)) lanes 8 L apart, alternately north- and south-bound,
    16 L between ships along a lane (southbound ones offset by 8 L), so that the field is about square and its area
    grows with N; ``n_agents`` of them agents, spread evenly, the rest autopilot ships.  Routes run 200 L ahead."""
    from marinetraffic.scenario.compiled import ScenarioInstance, Termination, VesselSpec
    from marinetraffic.sim.vessels import KCS

    if not 1 <= n_agents <= n_ships:
        raise ValueError("need 1 <= agents <= ships")
    L, U = KCS.length_m, KCS.design_speed_mps
    lanes = math.ceil(math.sqrt(2 * n_ships))
    agents = {round(k * n_ships / n_agents) for k in range(n_agents)}
    vessels = []
    for i in range(n_ships):
        lane, slot = i % lanes, i // lanes
        north = lane % 2 == 0
        y = lane * 8.0 * L
        x0 = slot * 16.0 * L + (0.0 if north else 8.0 * L)
        x1 = x0 + (200.0 if north else -200.0) * L
        control = "agent" if i in agents else "autopilot"
        vessels.append(VesselSpec(f"{control}{i}", "kcs", control, x0, y, 0.0 if north else math.pi, U,
                                  np.array([[x1, y]])))
    instance = ScenarioInstance(
        id=f"bench-grid-{n_agents}a-{n_ships}s-v1", family="bench", description="", content_hash="0" * 64,
        seed=None, dt_s=0.3 * L / U, max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U,
        current_mps=(0.0, 0.0), vessels=tuple(vessels), termination=Termination(0.5 * L, 0.5 * L, max_steps=max_steps))
    return _Fixed(instance)


def _env_options(infos: str | None) -> dict:
    """``infos=...`` for the env, if this version of the package has info modes (the old code has not)."""
    from marinetraffic.envs.parallel import MarineTrafficEnv

    if infos is None or "infos" not in inspect.signature(MarineTrafficEnv).parameters:
        return {}
    return {"infos": infos}


def bench_fleet(n_agents: int, n_autopilot: int, seconds: float, *, infos: str | None = None,
                scenario=None, split: bool = False):
    """Joint steps/s (wall, CPU), and the smallest number of live agents seen (must be n_agents: nobody ends
    early).  ``scenario`` replaces the lane fleet; ``infos`` the env's info mode (if it has them).  With ``split``
    the first item is :func:`_timed_split`'s five figures (resets separated) instead of the two."""
    from marinetraffic.envs.parallel import MarineTrafficEnv

    env = MarineTrafficEnv(fleet_scenario(n_agents, n_autopilot) if scenario is None else scenario,
                           **_env_options(infos))
    hold = {a: 2 for a in env.possible_agents}  # index 2 = 0 deg rudder
    state = {"min_live": n_agents}

    def reset():
        env.reset(seed=0)

    def step():
        live = env.agents
        state["min_live"] = min(state["min_live"], len(live))
        env.step(hold)
        return not env.agents

    figures = _timed_split(step, reset, seconds)
    return (figures if split else figures[:2]), state["min_live"]


def bench_cartpole(seconds: float) -> tuple[float, float]:
    """The fixed peer of the scaling table: Gymnasium's CartPole-v1, constant actions."""
    import gymnasium

    env = gymnasium.make("CartPole-v1")
    state = {"seed": 0}

    def reset():
        state["seed"] += 1
        env.reset(seed=state["seed"])

    def step():
        _, _, terminated, truncated, _ = env.step(state["seed"] & 1)
        return terminated or truncated

    return _timed(step, reset, seconds)


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def step_components(n_agents: int, n_autopilot: int, *, blocks: int = 30) -> dict[str, float]:
    """CPU microseconds of one joint step of the lane fleet and of its compiled parts, each called alone on the
    same mid-episode state, as the smallest over ``blocks`` short blocks."""
    import copy

    from marinetraffic.envs.parallel import MarineTrafficEnv
    from marinetraffic.sim import world as world_module

    env = MarineTrafficEnv(fleet_scenario(n_agents, n_autopilot), **_env_options("light"))
    hold = {a: 2 for a in env.possible_agents}
    per_block = max(1, 2_000 // (n_agents + n_autopilot))

    def smallest(fn, prepare=None) -> float:
        best = math.inf
        for b in range(blocks):
            if prepare is not None:
                prepare(b)
            start = time.process_time()
            for _ in range(per_block):
                fn()
            best = min(best, (time.process_time() - start) / per_block)
        return best * 1e6

    def to_block(b):  # every block starts from a fresh episode, blocks spread over its first 120 steps
        env.reset(seed=0)
        for _ in range(b % 4 * 30):
            env.step(hold)

    step = smallest(lambda: env.step(hold), to_block)
    to_block(2)
    w = copy.deepcopy(env.world)  # the kernels move it: a copy, so that env stays as it was
    kernel = smallest(lambda: w._step_kernel(world_module._STAGE_ALL, w._agent_rudder, *w._step_args))
    contacts = smallest(env.world.contacts)
    sense = smallest(env._sense)
    return {"step": step, "world kernel": kernel, "contacts": contacts, "sensing": sense,
            "rest": step - kernel - contacts - sense}


def scaling_table(seconds: float, components: bool = False) -> dict:
    """Microseconds per joint step per CPU second for every (ships, agents) cell, each beside the fixed peer
    (CartPole-v1) timed just before it, and the issue-13 target rows; printed as it goes."""
    light = "light" if _env_options("light") else "full (no info modes in this version)"
    print(f"scaling at a fixed density (grid of lanes), infos: {light}; us per joint step per CPU second with the "
          "episode resets (one per 160 steps) in the timed loop, in CartPole-v1 steps (peer timed just before each "
          "cell), us per ship-step; then the same CPU time split: us per step without the resets, ms per reset; "
          "load average")
    print(f"{'ships':>6} {'agents':>6} {'us/step':>10} {'x CartPole':>10} {'us/ship':>8} {'steps':>10} "
          f"{'reset ms':>9} {'load':>5}")
    cells = []
    for n in SCALING_SHIPS:
        for a in SCALING_AGENTS:
            if a > n:
                continue
            peer = bench_cartpole(min(seconds, 0.5))
            (_, cpu, steady, per_reset, _), live = bench_fleet(a, 0, seconds, infos="light",
                                                                 scenario=grid_fleet(a, n), split=True)
            us, peer_us = 1e6 / cpu, 1e6 / peer[1]
            cell = {"ships": n, "agents": a, "us_per_step": us, "cartpole_us_per_step": peer_us,
                    "in_cartpole_steps": us / peer_us, "steady_us_per_step": steady, "reset_us": per_reset,
                    "min_live_agents": live, "load": _load()}
            cells.append(cell)
            print(f"{n:>6} {a:>6} {us:10.1f} {us / peer_us:10.1f} {us / n:8.2f} {steady:10.1f} "
                  f"{per_reset / 1e3:9.2f} {cell['load']:5.1f}"
                  + ("" if live == a else f"  ({live} agents live at the least)"), flush=True)
    growth = []
    for a in SCALING_AGENTS:
        by_n = {c["ships"]: c["us_per_step"] for c in cells if c["agents"] == a}
        if 100 in by_n and 1_000 in by_n:
            growth.append((a, by_n[1_000] / by_n[100]))
    for a, g in growth:
        print(f"  {a} agent(s): 1 000 ships cost {g:.1f}x 100 ships (linear: 10x)")
    targets = {}
    print("issue-13 target rows (lane fleets: every ship on a lane of its own, all starting at the same two x), "
          "us per joint step per CPU second, with the resets (one per 160 steps) and without them, ms per reset; "
          "the verdict is given for both:")
    for name, (agents, autopilot), target in (("100 agents", (100, 0), TARGET_100_AGENTS_US),
                                              ("1 agent + 100 autopilot ships", (1, 100), None),
                                              ("1 agent + 1 000 autopilot ships", (1, 1_000), TARGET_1000_SHIPS_US)):
        modes = ("full", "light") if _env_options("light") else ("full",)
        for mode in modes if target is not None else modes[-1:]:
            peer = bench_cartpole(min(seconds, 0.5))
            (_, cpu, steady, per_reset, _), live = bench_fleet(agents, autopilot, seconds, infos=mode, split=True)
            us, peer_us = 1e6 / cpu, 1e6 / peer[1]
            targets[f"{name}, infos={mode}"] = {"us_per_step": us, "in_cartpole_steps": us / peer_us,
                                                "steady_us_per_step": steady, "reset_us": per_reset,
                                                "target_us": target, "load": _load()}
            verdict = "" if target is None else (
                f"target {target:,.0f} us: {'met' if us <= target else 'NOT met'} with resets, "
                f"{'met' if steady <= target else 'NOT met'} without")
            print(f"  {name + ', infos=' + mode:<44} {us:9.1f} us  {us / peer_us:6.1f} x CartPole  "
                  f"{steady:9.1f} us without resets  {per_reset / 1e3:6.2f} ms per reset  {verdict}  "
                  f"load {_load():.1f}", flush=True)
    split: dict[str, dict[str, float]] = {}
    if components:
        print("components of the lane-fleet steps (infos=light; us per step, CPU time, the smallest of 30 blocks):")
        for name, (agents, autopilot) in (("100 agents", (100, 0)), ("1 agent + 1 000 autopilot ships", (1, 1_000))):
            parts = step_components(agents, autopilot)
            split[name] = parts
            print(f"  {name:<32} " + "  ".join(f"{k} {v:8.1f}" for k, v in parts.items()), flush=True)
    mode = "light" if _env_options("light") else "full"
    lanes = [targets.get(f"1 agent + {n} autopilot ships, infos={mode}", {}).get("us_per_step")
             for n in ("100", "1 000")]
    if all(lanes):
        print(f"  lanes, 1 agent: 1 000 autopilot ships cost {lanes[1] / lanes[0]:.1f}x 100 (linear: 10x)")
    return {"cells": cells, "growth_1000_over_100": dict(growth), "targets": targets, "components": split}


# ---- other benchmarks -------------------------------------------------------------------------------------------

def bench_highway(seconds: float) -> tuple[float, float] | None:
    try:
        import gymnasium
        import highway_env  # noqa: F401  (registers highway-fast-v0)
    except ImportError:
        return None
    env = gymnasium.make("highway-fast-v0")
    rng = np.random.default_rng(0)
    n = env.action_space.n
    state = {"seed": 0}

    def reset():
        state["seed"] += 1
        env.reset(seed=state["seed"])

    def step():
        _, _, terminated, truncated, _ = env.step(int(rng.integers(n)))
        return terminated or truncated

    return _timed(step, reset, seconds)


def _mpe_spread_module():
    """mpe2's newest ``simple_spread_vN`` module (mpe2 1.x ships v4 only; older releases v3), or None."""
    import importlib

    for version in (4, 3):
        try:
            return importlib.import_module(f"mpe2.simple_spread_v{version}")
        except ImportError:
            continue
    return None


def bench_mpe_spread(seconds: float, n_agents: int = 10) -> tuple[float, float] | None:
    spread = _mpe_spread_module()
    if spread is None:
        return None
    env = spread.parallel_env(N=n_agents, continuous_actions=False)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    n_actions = env.action_space(env.possible_agents[0]).n
    state = {"seed": 0}

    def reset():
        state["seed"] += 1
        env.reset(seed=state["seed"])

    def step():
        draws = rng.integers(n_actions, size=len(env.agents))
        env.step({a: int(d) for a, d in zip(env.agents, draws)})
        return not env.agents

    return _timed(step, reset, seconds)


# ---- report -----------------------------------------------------------------------------------------------------

def _row(name: str, sps: tuple[float, float] | None, note: str = "") -> str:
    if sps is None:
        return f"{name:<58} {'not installed':>12}"
    wall, cpu = sps
    return f"{name:<58} {wall:10,.0f} {1e6 / wall:8.1f} {cpu:10,.0f} {1e6 / cpu:8.1f}  {note}"


def _met(sps: tuple[float, float], target: float) -> str:
    wall, cpu = sps
    verdict = "met" if wall >= target else ("met in CPU time" if cpu >= target else "NOT met")
    return f"target {target:,.0f}: {verdict}"


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description="Environment steps per second, marinetraffic vs highway-env/MPE.")
    parser.add_argument("--seconds", type=float, default=3.0, help="timed wall seconds per row (default 3)")
    parser.add_argument("--quick", action="store_true", help="1 s per row")
    parser.add_argument("--only-marinetraffic", action="store_true", help="skip highway-env and MPE")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    parser.add_argument("--write-readme", action="store_true",
                        help="write the figures into README.md between its env-speed (and, with the scaling "
                             "table, env-scaling) markers")
    parser.add_argument("--scaling", action="store_true", help="also print the scaling table (ships x agents)")
    parser.add_argument("--scaling-only", action="store_true", help="print the scaling table alone")
    parser.add_argument("--components", action="store_true",
                        help="with the scaling table: split the target rows' steps into world kernel, contacts, "
                             "sensing and the rest")
    parser.add_argument("--cell-seconds", type=float, default=None,
                        help="timed wall seconds per scaling cell (default: 1, --quick 0.5)")
    args = parser.parse_args(argv)
    seconds = 1.0 if args.quick else args.seconds
    cell_seconds = args.cell_seconds if args.cell_seconds is not None else (0.5 if args.quick else 1.0)
    if args.scaling_only:
        load = _load()
        print(f"machine: {os.cpu_count()} cores, {platform.python_implementation()} {platform.python_version()}, "
              f"numpy {np.__version__}, load average {load:.2f} at start; {cell_seconds:g} s per cell")
        figures = {"scaling": scaling_table(cell_seconds, args.components), "load_average": [load, _load()]}
        print(f"load average {figures['load_average'][1]:.2f} at the end")
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(figures, fh, indent=2)
        if args.write_readme:
            write_readme_scaling(figures)
        return figures

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine: {os.cpu_count()} cores, {platform.python_implementation()} {platform.python_version()}, "
          f"numpy {np.__version__}, load average {load:.2f} at start; {seconds:g} s per row")
    print("wall = steps per wall-clock second; cpu = steps per CPU second of this process (time.process_time), "
          "the figure to trust on a loaded machine")
    print(f"{'environment':<58} {'wall/s':>10} {'us/step':>8} {'cpu/s':>10} {'us/step':>8}  note")

    figures: dict[str, object] = {}
    figures["paper_static_pettingzoo"] = single = bench_paper_pettingzoo(seconds)
    print(_row("marinetraffic PaperStatic-v0, PettingZoo parallel API", single, _met(single, TARGET_SINGLE)))
    figures["paper_static_gymnasium"] = gym_sps = bench_paper_gymnasium(seconds)
    print(_row("marinetraffic PaperStatic-v0, gymnasium.make", gym_sps))
    fleet, live = bench_fleet(10, 10, seconds)
    figures["fleet_10_agents_10_autopilot"] = fleet
    print(_row("marinetraffic 10 agents + 10 autopilot ships (joint)", fleet,
               f"{_met(fleet, TARGET_FLEET)}; {live} agents live throughout"))
    big, live_big = bench_fleet(50, 50, seconds)
    figures["fleet_50_agents_50_autopilot"] = big
    print(_row("marinetraffic 50 agents + 50 autopilot ships = 100 (joint)", big,
               f"{big[1] * 100:,.0f} ship-steps per CPU s; {live_big} agents live throughout"))
    if args.only_marinetraffic:
        highway = mpe = None
    else:
        figures["highway_fast_v0"] = highway = bench_highway(seconds)
        print(_row("highway-env highway-fast-v0", highway))
        figures["mpe_simple_spread_n10"] = mpe = bench_mpe_spread(seconds)
        print(_row("MPE simple_spread, N = 10 (joint)", mpe))

    print("ratios (same run, wall / CPU):")
    if highway:
        print(f"  PaperStatic-v0 (PettingZoo) / highway-fast-v0        "
              f"{single[0] / highway[0]:8.1f}x {single[1] / highway[1]:8.1f}x")
        print(f"  PaperStatic-v0 (gymnasium)  / highway-fast-v0        "
              f"{gym_sps[0] / highway[0]:8.1f}x {gym_sps[1] / highway[1]:8.1f}x")
    elif not args.only_marinetraffic:
        print("  highway-env not installed (pip install highway-env)")
    if mpe:
        print(f"  10 agents + 10 autopilot     / MPE simple_spread N=10 "
              f"{fleet[0] / mpe[0]:8.1f}x {fleet[1] / mpe[1]:8.1f}x  (target 5x)")
        print(f"  100 ships                    / MPE simple_spread N=10 "
              f"{big[0] / mpe[0]:8.1f}x {big[1] / mpe[1]:8.1f}x")
    elif not args.only_marinetraffic:
        print("  MPE not installed (pip install mpe2)")
    if args.scaling:
        figures["scaling"] = scaling_table(cell_seconds, args.components)
    load_end = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average {load_end:.2f} at the end")
    figures["load_average"] = [load, load_end]
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    if args.write_readme:
        write_readme(figures)
        if args.scaling:
            write_readme_scaling(figures)
    return figures


def readme_sentence(figures: dict) -> str:
    """The README's speed sentence, from one run's figures (per CPU second: the figure a shared machine keeps)."""
    single, fleet = figures["paper_static_pettingzoo"][1], figures["fleet_10_agents_10_autopilot"][1]
    load = figures["load_average"]
    text = (f"about {single:,.0f} steps per CPU second for the single-ship paper env and {fleet:,.0f} joint steps "
            f"per CPU second for 10 agents with 10 autopilot ships")
    mpe, highway = figures.get("mpe_simple_spread_n10"), figures.get("highway_fast_v0")
    if highway:
        text += f" ({single / highway[1]:,.0f} times highway-env's `highway-fast-v0`"
        text += f", and the fleet {fleet / mpe[1]:.1f} times MPE `simple_spread` with 10 agents" if mpe else ""
        text += ", in the same run)"
    return text + f"; load average {load[0]:.1f}-{load[1]:.1f}"


def write_readme(figures: dict) -> None:
    from pathlib import Path

    from marinetraffic.files import replace_marked_block

    path = replace_marked_block(Path(__file__).resolve().parents[1] / "README.md", "env-speed",
                                readme_sentence(figures))
    print(f"wrote the figures into {path}")


def readme_scaling_table(figures: dict) -> str:
    """The README's scaling table (markdown, on lines of its own), from one run's figures."""
    scaling = figures["scaling"]
    cells = {(c["ships"], c["agents"]): c for c in scaling["cells"]}
    head = "| ships | " + " | ".join(f"{a} agent{'s' if a > 1 else ''}" for a in SCALING_AGENTS) + " |"
    lines = ["", head, "|---:|" + "---:|" * len(SCALING_AGENTS)]
    for n in SCALING_SHIPS:
        row = [f"{cells[(n, a)]['us_per_step']:,.0f} us" if (n, a) in cells else "" for a in SCALING_AGENTS]
        lines.append(f"| {n:,} | " + " | ".join(row) + " |")
    t = scaling["targets"]
    load = figures["load_average"]
    notes = "; ".join(f"{name}: {row['us_per_step']:,.0f} us"
                      + (f" ({row['steady_us_per_step']:,.0f} us without resets)" if "steady_us_per_step" in row else "")
                      for name, row in t.items())
    lines += ["", f"Microseconds per joint step per CPU second, the episode resets (one per 160 steps) included, "
              f"`infos=\"light\"`, ships at a fixed density "
              f"(`python benchmarks/env.py --scaling-only`); lane fleets: {notes}; load average "
              f"{load[0]:.1f}-{load[1]:.1f}.", ""]
    return "\n".join(lines)


def write_readme_scaling(figures: dict) -> None:
    from pathlib import Path

    from marinetraffic.files import replace_marked_block

    path = replace_marked_block(Path(__file__).resolve().parents[1] / "README.md", "env-scaling",
                                readme_scaling_table(figures))
    print(f"wrote the scaling table into {path}")


if __name__ == "__main__":
    main()
