"""Milliseconds per SB-MPC decision, v1 against v2, and the chart's clearance query three ways:
``python benchmarks/sbmpc_speed.py [--rounds 5] [--decisions 200]``.

Decisions: the states of an ``imazu-14-v1`` episode (three targets) steered by SB-MPC v2 are recorded once; then both
planners plan from each recorded state with the default candidate grid (v1: 13 course offsets; v2: 14 courses x 3
speeds), in interleaved rounds (v1, v2, v1, v2, ...) so that a change in the machine's load hits both alike.  CPU
time (``time.process_time``) per decision, the median of the rounds.  The load average is printed beside.

Chart: the clearance of 60 x 42 predicted points (one decision's candidate paths) against ``narrow-channel-v1``'s
land and boundary: exact segment distances in numba (what :mod:`marinetraffic.gnc.chart` does), a shapely 2
STRtree of the edges with a prepared-polygon containment test, and a precomputed distance field (0.1 L cells,
bilinear lookup; its build time printed separately).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def _load() -> str:
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def record_states(decisions: int):
    from marinetraffic.baselines.sbmpc import SbMpcV2Avoider
    from marinetraffic.envs.parallel import MarineTrafficEnv
    from marinetraffic.gnc import avoidance

    policy = SbMpcV2Avoider()
    env = MarineTrafficEnv("imazu-14-v1", observation=policy.observation, action=policy.action)
    observations, infos = env.reset(seed=0)
    policy.reset(0)
    states = []
    while env.agents and len(states) < decisions:
        nav = infos["own"]["nav"]
        obstacles = nav.obstacles
        states.append(dict(pos=nav.position_m[None, :], vel=nav.velocity_mps[None, :],
                           targets=avoidance.Targets(obstacles["position_m"], obstacles["velocity_mps"],
                                                     obstacles["size_m"]),
                           start=nav.leg_start_m, end=nav.leg_end_m, length=nav.length_m,
                           speed=nav.design_speed_mps, size=nav.size_m))
        observations, _, _, _, infos = env.step(policy.act(observations, infos))
    return states


def time_decisions(states, version: int) -> float:
    from marinetraffic.gnc import avoidance, guidance
    from marinetraffic.gnc import sbmpc as v2

    planner = avoidance.SbMpc() if version == 1 else v2.SbMpcV2()
    state = planner.initial_state(1, states[0]["targets"].m)
    lookahead = 3.0 * states[0]["length"]
    prepared = []
    for s in states:
        pi_p = guidance.path_angle(s["start"][None, :], s["end"][None, :])
        prepared.append((s, avoidance.PathRef(s["start"][None, :], pi_p, np.array([lookahead])), pi_p))
    t0 = time.process_time()
    for s, path, pi_p in prepared:
        args = (s["pos"], s["vel"], pi_p, np.array([s["length"]]), np.array([s["speed"]]), s["targets"])
        if version == 1:
            _, state = planner.plan(state, *args, path=path, own_radius_m=np.array([s["size"]]))
        else:
            _, _, state = planner.plan(state, *args, path=path, own_radius_m=np.array([s["size"]]),
                                       target_mask=None)
    return (time.process_time() - t0) / len(prepared) * 1e3


def time_chart(rounds: int) -> dict[str, float]:
    import shapely

    from marinetraffic.gnc.chart import Chart
    from marinetraffic.scenario import load

    instance = load("narrow-channel-v1").sample(0)
    chart = Chart.from_instance(instance)
    L = instance.reference_length_m
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-30, 30, 2520), rng.uniform(-3, 3, 2520)]) * L
    out = {}
    chart.clearance(points[:10])  # compile
    times = []
    for _ in range(rounds):
        t0 = time.process_time()
        exact = chart.clearance(points)
        times.append(time.process_time() - t0)
    out["numba segments"] = statistics.median(times) * 1e3
    # shapely: STRtree over the edges for the distance, prepared land polygons for containment.
    edges = [shapely.LineString([s[:2], s[2:]]) for s in chart.segments]
    tree = shapely.STRtree(edges)
    land = shapely.union_all([shapely.Polygon(p.vertices_m) for p in instance.land])
    shapely.prepare(land)
    pts = shapely.points(points)
    times = []
    for _ in range(rounds):
        t0 = time.process_time()
        idx = tree.query_nearest(pts, return_distance=True, all_matches=False)
        dist = np.full(len(points), np.inf)
        np.minimum.at(dist, idx[0][0], idx[1])
        inside = shapely.contains_xy(land, points[:, 0], points[:, 1])
        shapely_clear = np.where(inside, -1.0, dist)
        times.append(time.process_time() - t0)
    out["shapely STRtree + prepared"] = statistics.median(times) * 1e3
    # Distance field on 0.1 L cells over the boundary's box, bilinear lookup.
    b = chart.boundary
    cell = 0.1 * L
    xs = np.arange(b[:, 0].min(), b[:, 0].max() + cell, cell)
    ys = np.arange(b[:, 1].min(), b[:, 1].max() + cell, cell)
    t0 = time.process_time()
    grid = chart.clearance(np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1))
    out["distance field build (once)"] = (time.process_time() - t0) * 1e3
    times = []
    for _ in range(rounds):
        t0 = time.process_time()
        fx = (points[:, 0] - xs[0]) / cell
        fy = (points[:, 1] - ys[0]) / cell
        i = np.clip(fx.astype(int), 0, len(xs) - 2)
        j = np.clip(fy.astype(int), 0, len(ys) - 2)
        ax, ay = fx - i, fy - j
        field = ((1 - ax) * (1 - ay) * grid[i, j] + ax * (1 - ay) * grid[i + 1, j] + (1 - ax) * ay * grid[i, j + 1]
                 + ax * ay * grid[i + 1, j + 1])
        times.append(time.process_time() - t0)
    out["distance field lookup"] = statistics.median(times) * 1e3
    out["shapely max |error| (m)"] = float(np.max(np.abs(np.where(exact < 0, -1.0, exact) - shapely_clear)))
    out["field max |error| outside land (m)"] = float(np.max(np.abs(field - exact)[exact > cell]))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--decisions", type=int, default=200)
    args = parser.parse_args(argv)
    states = record_states(args.decisions)
    time_decisions(states[:5], 1)  # compile / warm
    time_decisions(states[:5], 2)
    v1, v2 = [], []
    for _ in range(args.rounds):
        v1.append(time_decisions(states, 1))
        v2.append(time_decisions(states, 2))
    print(f"imazu-14-v1, {len(states)} decisions x {args.rounds} interleaved rounds (load average {_load()})")
    print(f"  SB-MPC v1 (13 candidates): {statistics.median(v1):.3f} ms per decision  (rounds: "
          + ", ".join(f"{x:.3f}" for x in v1) + ")")
    print(f"  SB-MPC v2 (42 candidates): {statistics.median(v2):.3f} ms per decision  (rounds: "
          + ", ".join(f"{x:.3f}" for x in v2) + ")")
    print(f"chart clearance of 2520 points, narrow-channel-v1 (load average {_load()})")
    for name, value in time_chart(args.rounds).items():
        unit = "" if "error" in name else " ms"
        print(f"  {name}: {value:.3f}{unit}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
