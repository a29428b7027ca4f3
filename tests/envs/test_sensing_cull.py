"""Culled sensing (observations.sense_kernel with K_CULL) against sensing every pair, on random dense geometries.

The culled kernel may skip pairs (their planes hold NaN), but every output must be bit-identical: own state,
obstacle features, the critical obstacle, the paper observation rows, the visibility matrix, the neighbours table,
and every pair it does assess must hold exactly the values of the full kernel.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.envs import observations as obs

L, U = 230.0, 12.35


def _geometry(rng, case):
    """One random scene: n ships (the first a agents), m static bodies, packed as the env packs them."""
    n = int(rng.integers(2, 60))
    a = int(rng.integers(1, min(n, 12) + 1))
    m = int(rng.integers(0, 12))
    span = rng.choice([3.0, 20.0, 300.0, 3000.0]) * L  # dense to sparse: beyond 760 L the CR bound alone culls
    pos = rng.uniform(-span, span, (n, 2))
    heading = rng.uniform(-math.pi, math.pi, n)
    speed = rng.uniform(0.0, 1.5 * U, n)
    if case == "convoy":  # identical velocities: no relative motion between most pairs, TCPA 0
        heading[:] = heading[0]
        speed[:] = speed[0]
    elif case == "still":  # nobody moves: V = 0
        speed[:] = 0.0
    vel = np.column_stack([speed * np.cos(heading), speed * np.sin(heading)])
    active = rng.random(n) < 0.85
    active[0] = True
    static = rng.uniform(-span, span, (m, 2))
    static_size = rng.uniform(0.0, 2.0 * L, m)
    if m >= 2:  # exact duplicates: ties in CR and in surface distance, decided by the lower index
        static[1] = static[0]
        static_size[1] = static_size[0]
    ship_size = rng.choice([0.5 * L, 0.3 * L], n)
    if n >= 3:
        pos[2] = pos[1] + 1e-3  # two ships nearly on top of each other
    bodies = np.zeros((n + m, 3))
    bodies[n:, obs.BODY_X:obs.BODY_Y + 1] = static
    bodies[:, obs.BODY_SIZE] = np.concatenate([ship_size, static_size])
    ships = rng.permutation(n)[:a].astype(np.int64)
    state = np.zeros((a, 7))
    state[:, 2] = heading[ships]
    state[:, 3:7] = rng.normal(0.0, 0.5, (a, 4))
    waypoints = np.zeros((a, 3, 2))
    waypoints[:, 0] = pos[ships]
    waypoints[:, 1:] = pos[ships, None, :] + rng.uniform(-30 * L, 30 * L, (a, 2, 2))
    count = np.full(a, 3, dtype=np.int64)
    leg = rng.integers(0, 2, a).astype(np.int64)
    seed = rng.integers(-1, n + m, a)  # last step's critical obstacle: any index, or none
    agent_int = np.column_stack([ships, np.arange(a), count, seed]).astype(np.int64)
    agent_float = np.zeros((a, obs.AF_SIZE_TOTAL))
    agent_float[:, obs.AF_LENGTH] = L
    agent_float[:, obs.AF_SPEED] = U
    agent_float[:, obs.AF_SIZE] = ship_size[ships]
    agent_float[:, obs.AF_DELTA_MAX] = math.radians(35.0)
    agent_float[:, obs.AF_NOISE:] = rng.normal(0.0, 5.0, (a, 4)) * (rng.random() < 0.3)
    return dict(agent_int=agent_int, agent_float=agent_float, waypoints=waypoints, leg=leg, state=state, pos=pos,
                vel=vel, active=active, bodies=bodies, heading=heading, ship_size=ship_size, static=static,
                static_size=static_size)


def _sense(g, cull, *, scaled, reduce, detection, width, k):
    consts = np.zeros(obs.N_CONSTANTS)
    consts[obs.K_RISK_SCALED] = scaled
    consts[obs.K_RISK_REDUCE] = reduce
    consts[obs.K_DCPA_SCALE] = 8.0
    consts[obs.K_TCPA_SCALE] = 48.0
    consts[obs.K_DETECTION] = detection
    consts[obs.K_OBS_WIDTH] = width
    consts[obs.K_CULL] = cull
    a, t = g["agent_int"].shape[0], g["bodies"].shape[0]
    agent_int = g["agent_int"].copy()
    out = np.zeros((a, obs.OUT_SIZE))
    pair = np.zeros((4, a, t))
    visible = np.zeros((a, t), dtype=bool)
    observation = np.zeros((a, max(width, 1)), dtype=np.float32)
    obs.sense_kernel(agent_int, g["agent_float"], g["waypoints"], g["leg"], g["state"], g["pos"], g["vel"],
                     g["active"], g["bodies"], consts, out, pair, visible, observation)
    alive = g["active"][g["agent_int"][:, obs.AI_SHIP]]
    table = np.zeros((a, max(k, 1), 7))
    if k:
        obs.neighbours_kernel(alive, g["agent_int"][:, obs.AI_SHIP], g["agent_float"][:, obs.AF_LENGTH],
                              g["agent_float"][:, obs.AF_SPEED], g["pos"], g["vel"], g["heading"], g["ship_size"],
                              g["static"].reshape(-1, 2), g["static_size"], pair[obs.PAIR_RANGE],
                              pair[obs.PAIR_CR], visible, k, table)
    return dict(critical=agent_int[:, obs.AI_CRITICAL], out=out, pair=pair, visible=visible,
                observation=observation, table=table, alive=alive)


@pytest.mark.parametrize("case", ["random", "convoy", "still"])
def test_culled_sensing_is_bit_identical_to_sensing_every_pair(case):
    rng = np.random.default_rng(["random", "convoy", "still"].index(case))
    skipped = assessed = 0
    for trial in range(60):
        g = _geometry(rng, case)
        k = int(rng.choice([0, 1, 4]))
        setting = dict(scaled=bool(rng.random() < 0.3), reduce=bool(rng.random() < 0.8),
                       detection=float(rng.choice([math.inf, 5 * L, 40 * L])), width=0 if k else 9, k=k)
        full = _sense(g, obs.CULL_NONE, **setting)
        culled = _sense(g, obs.CULL_CRITICAL + k, **setting)
        live = full["alive"]
        for name in ("critical", "out", "observation", "visible", "table"):
            assert np.array_equal(full[name][live], culled[name][live]), (trial, name, setting)
        planes_full, planes_culled = full["pair"][:, live], culled["pair"][:, live]
        kept = ~np.isnan(planes_culled[obs.PAIR_RANGE])
        # Every pair the culled kernel assessed holds exactly the full kernel's four values ...
        assert np.array_equal(planes_culled[:, kept], planes_full[:, kept]), (trial, setting)
        # ... and the pairs that reach the outputs were all assessed: the critical obstacle's (the infos read its
        # CR, DCPA and TCPA) and, with k neighbours, each agent's k nearest visible bodies (whose CR the table holds).
        crit = full["critical"][live]
        rows = np.flatnonzero(crit >= 0)
        assert kept[rows, crit[rows]].all()
        skipped += int((~kept & full["visible"][live]).sum())
        assessed += int(kept.sum())
    assert skipped > assessed  # the scenes are such that culling skips most visible pairs: the test tests it



class _Fixed:
    """A scenario object for the env: the same compiled instance for every seed."""

    def __init__(self, instance):
        self.instance, self.id, self.eval_seeds = instance, instance.id, (0,)

    def sample(self, seed=None):
        return self.instance


def _melee(detection_m):
    """14 agents crossing a 12 L circle to its far side, 6 autopilot ships through it, 4 buoys: 24 bodies (the
    library's scenarios have at most 8, below the culling threshold), collisions and goals within a short episode."""
    from marinetraffic.scenario.compiled import CircleObstacle, ScenarioInstance, Sensing, Termination, VesselSpec

    rng = np.random.default_rng(11)
    vessels = []
    for k in range(20):
        angle = 2 * math.pi * k / 20 + rng.uniform(-0.1, 0.1)
        start = 12 * L * np.array([math.cos(angle), math.sin(angle)])
        goal = -start + rng.normal(0.0, 2 * L, 2)
        heading = math.atan2(*(goal - start)[::-1])
        control = "agent" if k % 10 < 7 else "autopilot"
        vessels.append(VesselSpec(f"s{k}", "kcs", control, *start, heading, U, goal[None, :]))
    circles = tuple(CircleObstacle(*rng.uniform(-6 * L, 6 * L, 2), 0.3 * L, name=f"buoy{k}") for k in range(4))
    instance = ScenarioInstance(
        id="melee-v1", family="test", description="", content_hash="0" * 64, seed=None, dt_s=0.3 * L / U,
        max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U, current_mps=(0.0, 0.0),
        vessels=tuple(vessels), circles=circles, termination=Termination(0.5 * L, 0.5 * L, max_steps=120),
        sensing=Sensing(detection_range_m=detection_m))
    return _Fixed(instance)

@pytest.mark.parametrize("observation,detection", [("paper", math.inf), ("neighbours", math.inf),
                                                   ("paper", 6 * L)])
def test_the_env_with_culling_steps_exactly_as_with_every_pair(observation, detection):
    from marinetraffic.envs.parallel import MarineTrafficEnv

    envs = [MarineTrafficEnv(_melee(detection), observation=observation, neighbours=3) for _ in range(2)]
    for env in envs:
        env.reset(seed=5)
    envs[1]._consts[obs.K_CULL] = obs.CULL_NONE  # the every-pair path (the env turns culling on at reset)
    assert envs[0]._consts[obs.K_CULL] != obs.CULL_NONE
    rng = np.random.default_rng(5)
    steps = skipped = 0
    while envs[0].agents:
        actions = {a: int(rng.integers(0, 5)) for a in envs[0].agents}
        (o0, r0, t0, u0, i0), (o1, r1, t1, u1, i1) = (env.step(actions) for env in envs)
        assert all(np.array_equal(o0[a], o1[a]) for a in o0) and (r0, t0, u0) == (r1, t1, u1)
        assert i0 == i1  # CR, DCPA, TCPA and the critical body of every agent, and NavState (visible bodies)
        steps += 1
        skipped += int(np.isnan(envs[0]._range[envs[0]._alive]).sum())
    assert steps > 50 and len(envs[0]._ended) == len(envs[0].possible_agents)
    endings = set(envs[0]._ended.values())
    assert "collision" in endings and len(endings) >= 2, endings
    assert skipped > 0  # the culled path ran
