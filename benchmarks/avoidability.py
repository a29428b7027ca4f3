"""How many episodes of a distribution can be won at all: a measured lower bound on the success ceiling.

    python benchmarks/avoidability.py [--scenarios encounter-dynamic-v1,paper-static-v1,paper-dynamic-v1] [--seeds 200]
                                      [--first-seed 1000000] [--rounds 5] [--batch 192] [--cpu-budget 8]
                                      [--action paper] [--policies los-pid,sbmpc,DQN] [--write-docs] [--json FILE]

Every seed of a random distribution is one deterministic episode.  For each seed this script searches over
manoeuvre plans on that episode with the batched env (:class:`marinetraffic.envs.vector.MarineTrafficVectorEnv`):
``reset(seed=[s] * N)`` puts N copies on the same episode and each copy flies one candidate plan.  The episode is
*won* when some plan reaches the destination (the env's ``goal`` ending), and the plan is then replayed in the
standard env (:class:`marinetraffic.envs.parallel.MarineTrafficEnv`) to confirm it; only confirmed wins count.  The
share of won seeds is a **lower bound** on the best success any policy could have on those seeds (a better search
could win more; nothing can win fewer), the counterpart of the upper bound given by seeds that every constant
rudder loses within 8 decisions (:func:`marinetraffic.baselines.dqn.evaluate.doomed_seeds`).

**Plans.**  A plan gives, for every decision step, either a course offset o (the ship steers so that chi_e, its
course over ground minus the bearing to its waypoint, tends to o: a proportional rudder on the error with yaw
damping, rounded to the action mode's rudders) or a fixed rudder; after its manoeuvre every plan steers for the
destination (o = 0), the guidance that keeps a plan from wandering (eq. 11) past it.  Rounds of N candidates:

1. structured: hold course (rudder 0 throughout), steer for the destination throughout, a course offset of
   +-15..90 deg held 4-48 steps, a hard or half rudder held 2-16 steps, rudder 0 for 4-32 steps, and late turns
   (steer for the destination, then +-30..90 deg for 8 or 16 steps), each followed by steering for the destination;
   the rest of the round random plans (1-12 blocks of 8 steps, each a random offset or a random rudder);
2. refinement (cross-entropy style): the 16 best plans so far (score: the closest approach to the destination, in
   L, plus 5 for a collision) are perturbed by Gaussian noise on blocks of 8 steps (width shrinking each round)
   and shifted in time by up to 6 steps; a quarter of each round stays random.

The search stops at the first winning plan, after ``--rounds`` rounds, or when the seed's CPU time passes
``--cpu-budget`` (checked between rounds; seeds cut this way are counted and printed, since that is the one thing
that makes a run depend on the machine).  Every random draw comes from ``numpy.random.default_rng((search_seed,
episode_seed))``.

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
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import marinetraffic
from marinetraffic.envs import rewards as rw
from marinetraffic.envs.observations import OWN_NAMES, PAPER_STATIC_NAMES
from marinetraffic.envs.parallel import PAPER_RUDDER_DEG, RUDDER_RANGE_DEG, MarineTrafficEnv
from marinetraffic.envs.vector import MarineTrafficVectorEnv

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "training.md"
MARKER = "avoidability"
DEFAULT_SCENARIOS = ("encounter-dynamic-v1", "paper-static-v1", "paper-dynamic-v1")
STATIC_SCENARIOS = ("paper-static-v1",)
DQN_FOR = {"paper-static-v1": "dqn-static-plus"}  # every other scenario: dqn-dynamic-plus
DEFAULT_DQN = "dqn-dynamic-plus"
SEARCH_SEED = 20261221

STEER, RUDDER = 0, 1  # a plan step: steer for a course offset (rad), or hold a rudder (fraction of 35 deg)
GAIN = 2.0  # rudder fraction per rad of course error: full rudder from about 30 deg off
DAMPING = 1.5  # rudder fraction per unit of r' = r L / U: checks the swing before the course is reached
BLOCK = 8  # steps per block of random plans and of the refinement's noise (2.4 L/U at the paper's dt)
ELITES = 16
COLLISION_PENALTY_L = 5.0
EARLY_STEPS = 8  # a collision within this many decisions is "at the start" (doomed_seeds' horizon)
OBS_CHI_E, OBS_D_WP, OBS_R = (PAPER_STATIC_NAMES.index(c) for c in ("chi_e", "d_wp", "r"))
# ...the same columns of the neighbours observation, which the plans may fly too:
assert (OBS_CHI_E, OBS_D_WP, OBS_R) == tuple(OWN_NAMES.index(c) for c in ("chi_e", "d_wp", "r"))


# ---- plans ----------------------------------------------------------------------------------------------------


@dataclass
class Plans:
    """N candidate plans over H steps: ``kind`` (N, H) STEER or RUDDER, ``value`` (N, H) offset rad or rudder
    fraction; ``label`` names each (structured plans by what they do, others ``random`` or ``refined``)."""

    kind: np.ndarray
    value: np.ndarray
    label: list[str]

    def __len__(self) -> int:
        return len(self.label)

    @staticmethod
    def concat(parts: list["Plans"]) -> "Plans":
        return Plans(np.concatenate([p.kind for p in parts]), np.concatenate([p.value for p in parts]),
                     [lab for p in parts for lab in p.label])

    def take(self, idx) -> "Plans":
        idx = np.asarray(idx, dtype=np.int64)
        return Plans(self.kind[idx].copy(), self.value[idx].copy(), [self.label[i] for i in idx])


def _plan(horizon: int, phases: list[tuple[int, float, int]], label: str) -> Plans:
    """One plan: phases (kind, value, steps) in order, then steering for the destination to the horizon."""
    kind = np.full(horizon, STEER, dtype=np.int8)
    value = np.zeros(horizon)
    t = 0
    for k, v, n in phases:
        kind[t:t + n] = k
        value[t:t + n] = v
        t += n
    return Plans(kind[None, :], value[None, :], [label])


def structured_plans(horizon: int) -> Plans:
    """The hand-made candidates (module docstring, round 1)."""
    plans = [_plan(horizon, [(RUDDER, 0.0, horizon)], "hold course"),
             _plan(horizon, [], "steer for the destination")]
    for deg in (15, 30, 45, 60, 90):
        for sign in (1, -1):
            for steps in (4, 8, 12, 16, 24, 32, 48):
                plans.append(_plan(horizon, [(STEER, sign * math.radians(deg), steps)],
                                   f"offset {sign * deg:+d} deg for {steps} steps"))
    for frac in (1.0, 20.0 / 35.0):
        for sign in (1, -1):
            for steps in (2, 4, 6, 8, 12, 16):
                plans.append(_plan(horizon, [(RUDDER, sign * frac, steps)],
                                   f"rudder {sign * frac * 35:+.0f} deg for {steps} steps"))
    for steps in (4, 8, 16, 24, 32):
        plans.append(_plan(horizon, [(RUDDER, 0.0, steps)], f"rudder 0 for {steps} steps"))
    for wait in (8, 16, 24, 32):
        for deg in (30, 60, 90):
            for sign in (1, -1):
                for steps in (8, 16):
                    plans.append(_plan(horizon, [(STEER, 0.0, wait), (STEER, sign * math.radians(deg), steps)],
                                       f"after {wait} steps offset {sign * deg:+d} deg for {steps} steps"))
    return Plans.concat(plans)


def random_plans(rng: np.random.Generator, n: int, horizon: int) -> Plans:
    """n random plans: 1-12 blocks, each a uniform offset in +-90 deg (4 in 5) or a uniform rudder, then steering
    for the destination."""
    kind = np.full((n, horizon), STEER, dtype=np.int8)
    value = np.zeros((n, horizon))
    blocks = rng.integers(1, 13, size=n)
    for i in range(n):
        for b in range(int(blocks[i])):
            lo, hi = b * BLOCK, min((b + 1) * BLOCK, horizon)
            if rng.random() < 0.8:
                kind[i, lo:hi], value[i, lo:hi] = STEER, rng.uniform(-math.pi / 2, math.pi / 2)
            else:
                kind[i, lo:hi], value[i, lo:hi] = RUDDER, rng.uniform(-1.0, 1.0)
    return Plans(kind, value, ["random"] * n)


def refined_plans(rng: np.random.Generator, elites: Plans, n: int, width: float) -> Plans:
    """n perturbations of the elites (in turn): a time shift of -6..6 steps, then Gaussian noise of std ``width``
    (rad for offsets, rudder fraction for rudders) per block of BLOCK steps, up to a random block at most 3 blocks
    past the elite's last manoeuvre, so that its final steering for the destination is kept."""
    horizon = elites.kind.shape[1]
    kind = np.empty((n, horizon), dtype=np.int8)
    value = np.empty((n, horizon))
    for i in range(n):
        e = i % len(elites)
        k, v = elites.kind[e], elites.value[e]
        shift = int(rng.integers(-6, 7))
        if shift > 0:  # later: the first steps steer for the destination
            k = np.concatenate([np.full(shift, STEER, dtype=np.int8), k[:-shift]])
            v = np.concatenate([np.zeros(shift), v[:-shift]])
        elif shift < 0:
            k = np.concatenate([k[-shift:], np.full(-shift, STEER, dtype=np.int8)])
            v = np.concatenate([v[-shift:], np.zeros(-shift)])
        active = np.flatnonzero((k != STEER) | (v != 0.0))
        last_block = int(active[-1]) // BLOCK if active.size else 0
        reach = int(rng.integers(1, last_block + 4)) * BLOCK
        noise = np.repeat(rng.normal(0.0, width, size=-(-horizon // BLOCK)), BLOCK)[:horizon]
        noise[reach:] = 0.0
        v = v + noise
        v = np.where(k == RUDDER, np.clip(v, -1.0, 1.0), np.clip(v, -math.pi, math.pi))
        kind[i], value[i] = k, v
    return Plans(kind, value, ["refined"] * n)


# ---- flying plans ---------------------------------------------------------------------------------------------

_PAPER_FRACTIONS = np.array(PAPER_RUDDER_DEG) / RUDDER_RANGE_DEG  # the paper's rudders as fractions of 35 deg


def rudder_fractions(obs: np.ndarray, kind: np.ndarray, value: np.ndarray) -> np.ndarray:
    """The rudder (fraction of 35 deg, + starboard) each plan asks for at this step, from the observations: for
    STEER, a proportional-derivative rudder on the course error ssa(chi_e - offset) (chi_e > 0: the course is to
    starboard of the waypoint, so port rudder); for RUDDER, the plan's rudder."""
    err = np.mod(obs[:, OBS_CHI_E] - value + math.pi, 2.0 * math.pi) - math.pi
    steer = np.clip(-GAIN * err - DAMPING * obs[:, OBS_R], -1.0, 1.0)
    return np.where(kind == STEER, steer, value)


def actions_for(fractions: np.ndarray, action_mode: str):
    """The env actions for rudder fractions: the nearest paper rudder (index), or the fraction itself."""
    if action_mode == "paper":
        return np.abs(fractions[:, None] - _PAPER_FRACTIONS[None, :]).argmin(axis=1).astype(np.int64)
    if action_mode == "continuous-normalised":
        return fractions.reshape(-1, 1)
    raise ValueError(f"action mode {action_mode!r}: the search flies 'paper' or 'continuous-normalised' rudders")


@dataclass
class Outcome:
    """Per candidate: ending code (marinetraffic.envs.rewards CODE_*), steps flown, closest approach to the
    waypoint (L)."""

    end: np.ndarray
    steps: np.ndarray
    closest_L: np.ndarray


def fly(env, seed: int, plans: Plans, action_mode: str, *, stop_on_goal: bool = True) -> Outcome:
    """Every plan on the episode of ``seed``, one per copy of ``env`` (num_envs == len(plans)).  Copies that ended
    auto-reset onto other episodes; what they do after is ignored."""
    n, horizon = plans.kind.shape
    if env.num_envs != n:
        raise ValueError(f"env has {env.num_envs} copies for {n} plans")
    obs, _ = env.reset(seed=[int(seed)] * n)
    end = np.full(n, rw.NO_END, dtype=np.int64)
    steps = np.zeros(n, dtype=np.int64)
    closest = obs[:, OBS_D_WP].astype(np.float64)
    done = np.zeros(n, dtype=bool)
    t = 0
    while not done.all():
        col = min(t, horizon - 1)
        obs, _, terminated, truncated, infos = env.step(
            actions_for(rudder_fractions(obs, plans.kind[:, col], plans.value[:, col]), action_mode))
        t += 1
        ended = (terminated | truncated) & ~done
        live = ~done & ~ended
        closest[live] = np.minimum(closest[live], obs[live, OBS_D_WP])
        if ended.any():
            final = infos["final_obs"]
            closest[ended] = np.minimum(closest[ended], final[ended, OBS_D_WP])
            end[ended] = infos["final_info"]["end"][ended]
            steps[ended] = t
            done |= ended
            if stop_on_goal and (end == rw.CODE_GOAL).any():
                break
    return Outcome(end, steps, closest)


def replay(scenario, seed: int, kind: np.ndarray, value: np.ndarray, action_mode: str) -> dict:
    """One plan flown in the standard env (full infos): its ending, steps, and what it collided with."""
    env = marinetraffic.parallel_env(scenario, action=action_mode)
    observations, _ = env.reset(seed=int(seed))
    agent = env.possible_agents[0]
    t = 0
    while env.agents:
        o = np.asarray(observations[agent], dtype=np.float32)[None, :]
        col = min(t, kind.size - 1)
        a = actions_for(rudder_fractions(o, kind[col:col + 1], value[col:col + 1]), action_mode)[0]
        observations, _, term, trunc, infos = env.step({agent: int(a) if action_mode == "paper" else a})
        t += 1
        if term[agent] or trunc[agent]:
            info = infos[agent]
            hit = [e["with"] for e in info.get("events", ()) if e.get("type") == "collision"]
            return {"end": info["end"], "steps": t, "hit": hit, "instance": env.instance}
    raise RuntimeError("the agent left without an ending")  # unreachable: the env always names one


# ---- the search -----------------------------------------------------------------------------------------------


@dataclass
class SeedResult:
    seed: int
    won: bool
    plan: str | None  # the winning plan's label
    candidates: int
    rounds: int
    cpu_s: float
    cut: bool  # stopped by the CPU budget before its rounds ran out
    ends: dict[str, int]  # candidates by ending
    latest_collision_step: int | None  # when every candidate collided: the latest one
    best_closest_L: float
    lost_class: str | None = None
    detail: str = ""
    verified: bool | None = None  # the winning plan replayed in the standard env reached the goal
    best: tuple | None = field(default=None, repr=False)  # (kind, value) of the winning or best plan


def _score(out: Outcome) -> np.ndarray:
    s = out.closest_L + COLLISION_PENALTY_L * (out.end == rw.CODE_COLLISION)
    return np.where(out.end == rw.CODE_GOAL, -np.inf, s)


class Search:
    """The per-seed search on one scenario (module docstring); one batched env of ``batch`` copies reused."""

    def __init__(self, scenario, *, batch: int = 192, rounds: int = 5, cpu_budget_s: float = 8.0,
                 action_mode: str | None = None, search_seed: int = SEARCH_SEED):
        kwargs = {} if action_mode is None else {"action": action_mode}
        self.env = MarineTrafficVectorEnv(scenario, batch, pool_size=1, **kwargs)
        self.scenario = self.env.scenario
        self.action_mode = self.env.action_mode
        self.batch = int(batch)
        self.rounds = int(rounds)
        self.cpu_budget_s = float(cpu_budget_s)
        self.search_seed = int(search_seed)
        probe = MarineTrafficEnv(self.scenario, **kwargs)
        probe.reset(seed=0)
        self.horizon = int(probe.instance.max_steps)  # the plans' length: the scenario's time limit
        self.structured = structured_plans(self.horizon)
        if len(self.structured) > self.batch:
            raise ValueError(f"batch {self.batch} is smaller than the {len(self.structured)} structured plans")

    def run(self, seed: int) -> SeedResult:
        t0 = time.process_time()
        rng = np.random.default_rng((self.search_seed, int(seed)))
        tried: list[Plans] = []
        outcomes: list[Outcome] = []
        won_at = None
        cut = False
        r = 0
        for r in range(self.rounds):
            if r == 0:
                plans = Plans.concat([self.structured,
                                      random_plans(rng, self.batch - len(self.structured), self.horizon)])
            else:
                if time.process_time() - t0 > self.cpu_budget_s:
                    cut = True
                    break
                all_plans = Plans.concat(tried)
                scores = np.concatenate([_score(o) for o in outcomes])
                elites = all_plans.take(np.argsort(scores, kind="stable")[:ELITES])
                n_random = self.batch // 4
                width = 0.5 * 0.7 ** (r - 1)
                plans = Plans.concat([refined_plans(rng, elites, self.batch - n_random, width),
                                      random_plans(rng, n_random, self.horizon)])
            out = fly(self.env, seed, plans, self.action_mode, stop_on_goal=False)
            tried.append(plans)
            outcomes.append(out)
            goal = np.flatnonzero(out.end == rw.CODE_GOAL)
            if goal.size:
                won_at = (len(tried) - 1, int(goal[0]))
                break
        ends = np.concatenate([o.end[o.end != rw.NO_END] for o in outcomes])
        names = {rw.CODE_GOAL: "goal", rw.CODE_COLLISION: "collision", rw.CODE_WANDERING: "wandering",
                 rw.CODE_TIME: "time_limit"}
        counts = {names[c]: int((ends == c).sum()) for c in names}
        all_end = np.concatenate([o.end for o in outcomes])
        all_steps = np.concatenate([o.steps for o in outcomes])
        flown = all_end != rw.NO_END
        collided = all_end[flown] == rw.CODE_COLLISION
        latest = int(all_steps[flown].max()) if collided.all() else None
        scores = np.concatenate([_score(o) for o in outcomes])
        if won_at is not None:
            p = tried[won_at[0]]
            best = (p.kind[won_at[1]].copy(), p.value[won_at[1]].copy())
            label = p.label[won_at[1]]
        else:
            all_plans = Plans.concat(tried)
            i = int(np.argmin(scores))
            best = (all_plans.kind[i].copy(), all_plans.value[i].copy())
            label = None
        closest = float(np.concatenate([o.closest_L for o in outcomes])[flown].min())
        return SeedResult(seed=int(seed), won=won_at is not None, plan=label, candidates=int(flown.sum()),
                          rounds=r + 1 if not cut else r, cpu_s=time.process_time() - t0, cut=cut, ends=counts,
                          latest_collision_step=latest, best_closest_L=closest, best=best)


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
