"""A search over manoeuvre plans on one deterministic episode: which rudder sequences reach the destination.

Every seed of a random distribution is one deterministic episode.  :class:`Search` puts N copies of the batched env
(:class:`marinetraffic.envs.vector.MarineTrafficVectorEnv`) on the same episode (``reset(seed=[s] * N)``) and lets
each copy fly one candidate plan; the episode is *won* when some plan reaches the destination (the env's ``goal``
ending).  ``benchmarks/avoidability.py`` measures with it how many seeds can be won at all (a lower bound on the
success ceiling); ``marinetraffic.baselines.dqn.demonstrations`` turns winning plans into demonstrations for DQN
from demonstrations.  The winning plan is confirmed by :func:`replay` in the standard env
(:class:`marinetraffic.envs.parallel.MarineTrafficEnv`), which also records the actions it took.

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

The search stops after the first round with a winning plan, after ``rounds`` rounds, or when the seed's CPU time
passes ``cpu_budget_s`` (checked between rounds).  Every random draw comes from ``numpy.random.default_rng((
search_seed, episode_seed))``.

**Which winner.**  ``pick="first"`` (the avoidability bound's choice) takes the first winning candidate of the
winning round.  ``pick="safest"`` (for demonstrations, where a plan that merely wins teaches poorly) takes, among
the winning round's winners, the one with the largest hull clearance capped at :data:`CLEARANCE_CAP_L`, then the
highest env return.  The cap is the judge's near-miss edge (``DEFAULT_BANDS.near_miss_L``, 1 L): below it a plan
is a near miss, above it more room is bought with detours, and a wide loop that wins with a poor return (off the
track, late) teaches worse than a pass at 1 L that holds the track; the return rewards holding the track and
arriving sooner.  The clearance per candidate is a lower bound read from the ``neighbours`` observation (the env
must be built with it): min over steps and present bodies of centre distance - body size - L/2 (every point of the
hull lies within L/2 of its centre), clipped at 0.

**From a state along an episode** (``prefix``, for DAgger-style labels, :mod:`marinetraffic.baselines.dqn.dagger`):
``Search.run(seed, prefix=actions)`` first flies the given env actions in every copy (the state another policy
reached after them; the episode is deterministic, so replaying them restores it), then searches the continuation:
the plans, their horizon (the time limit minus the prefix), the score, the clearance bound and the step counts are
those of the continuation alone; the return is the whole episode's.  The random draws then come from
``default_rng((search_seed, episode_seed, len(prefix)))``.  Without a prefix nothing differs from the above.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

import marinetraffic
from marinetraffic.envs import rewards as rw
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES, PAPER_STATIC_NAMES
from marinetraffic.envs.parallel import PAPER_RUDDER_DEG, RUDDER_RANGE_DEG, MarineTrafficEnv
from marinetraffic.envs.vector import MarineTrafficVectorEnv
from marinetraffic.evaluation.clearance import DEFAULT_BANDS

SEARCH_SEED = 20261221

CLEARANCE_CAP_L = DEFAULT_BANDS.near_miss_L  # pick="safest": more clearance than this counts as this much
PICKS = ("first", "safest")
STEER, RUDDER = 0, 1  # a plan step: steer for a course offset (rad), or hold a rudder (fraction of 35 deg)
GAIN = 2.0  # rudder fraction per rad of course error: full rudder from about 30 deg off
DAMPING = 1.5  # rudder fraction per unit of r' = r L / U: checks the swing before the course is reached
BLOCK = 8  # steps per block of random plans and of the refinement's noise (2.4 L/U at the paper's dt)
ELITES = 16
COLLISION_PENALTY_L = 5.0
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
        shift = max(1 - horizon, min(horizon - 1, shift))  # a no-op unless a prefix left fewer than 7 steps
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
    waypoint (L), the episode's return, and a lower bound on the hull clearance (L; NaN unless the env's observation
    is ``neighbours``: module docstring)."""

    end: np.ndarray
    steps: np.ndarray
    closest_L: np.ndarray
    ret: np.ndarray
    clearance_L: np.ndarray


def observation_names(env) -> tuple[str, ...]:
    """The observation's column names of a batched env (those of the standard env it samples episodes with)."""
    return tuple(env._sampler.observation_names)


def neighbour_columns(names) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Column indices (x_rel, y_rel, size, present) of every neighbour slot of a ``neighbours`` observation, or
    None for an observation without them."""
    names = list(names)
    slots = [c[:-len("_present")] for c in names if c.endswith("_present")]
    if not slots:
        return None
    return tuple(np.array([names.index(f"{s}_{k}") for s in slots]) for k in ("x_rel", "y_rel", "size", "present"))


def clearance_bound_L(obs: np.ndarray, columns) -> np.ndarray:
    """Per row, a lower bound on the hull clearance (L) to the bodies in view: min over present neighbours of
    centre distance - size - L/2, clipped at 0 (inf with none in view)."""
    x, y, size, present = (obs[:, c] for c in columns)
    gap = np.hypot(x, y) - size - 0.5
    return np.clip(np.where(present > 0.5, gap, np.inf).min(axis=1), 0.0, None)


def fly(env, seed: int, plans: Plans, action_mode: str, *, stop_on_goal: bool = True, prefix=None) -> Outcome:
    """Every plan on the episode of ``seed``, one per copy of ``env`` (num_envs == len(plans)).  Copies that ended
    auto-reset onto other episodes; what they do after is ignored.  ``prefix``: env actions every copy flies first
    (module docstring, "From a state along an episode"); an episode that ends within them is refused."""
    n, horizon = plans.kind.shape
    if env.num_envs != n:
        raise ValueError(f"env has {env.num_envs} copies for {n} plans")
    obs, _ = env.reset(seed=[int(seed)] * n)
    if prefix is not None:
        obs = _fly_prefix(env, obs, prefix, action_mode)
    columns = neighbour_columns(observation_names(env))
    end = np.full(n, rw.NO_END, dtype=np.int64)
    steps = np.zeros(n, dtype=np.int64)
    ret = np.zeros(n)
    clear = np.full(n, np.nan) if columns is None else clearance_bound_L(obs, columns)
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
        if columns is not None:
            clear[live] = np.minimum(clear[live], clearance_bound_L(obs[live], columns))
        if ended.any():
            final = infos["final_obs"]
            closest[ended] = np.minimum(closest[ended], final[ended, OBS_D_WP])
            if columns is not None:
                clear[ended] = np.minimum(clear[ended], clearance_bound_L(final[ended], columns))
            end[ended] = infos["final_info"]["end"][ended]
            ret[ended] = infos["final_info"]["return"][ended]
            steps[ended] = t
            done |= ended
            if stop_on_goal and (end == rw.CODE_GOAL).any():
                break
    return Outcome(end, steps, closest, ret, clear)


def _fly_prefix(env, obs: np.ndarray, prefix, action_mode: str) -> np.ndarray:
    """Every copy flies the same env actions ``prefix``; the observations after them."""
    n = env.num_envs
    for t, a in enumerate(prefix):
        if action_mode == "paper":
            actions = np.full(n, int(a), dtype=np.int64)
        else:
            actions = np.tile(np.asarray(a, dtype=np.float32).reshape(1, -1), (n, 1))
        obs, _, terminated, truncated, _ = env.step(actions)
        if (terminated | truncated).any():
            raise ValueError(f"the prefix ends the episode at its action {t} of {len(prefix)}")
    return obs


def replay(scenario, seed: int, kind: np.ndarray, value: np.ndarray, action_mode: str, *,
           observation: str | None = None, prefix=None) -> dict:
    """One plan flown in the standard env (full infos): its ending, steps, what it collided with, the actions it
    took and its return (``observation``: the env's observation mode, default the scenario's; the plans read only
    the own-ship columns, the same in every mode).  ``prefix``: env actions flown before the plan (module
    docstring, "From a state along an episode"); ``actions`` and ``steps`` then include them."""
    env = marinetraffic.parallel_env(scenario, action=action_mode,
                                     **({} if observation is None else {"observation": observation}))
    observations, _ = env.reset(seed=int(seed))
    agent = env.possible_agents[0]
    t = 0
    actions = []
    ret = 0.0
    first = 0 if prefix is None else len(prefix)
    while env.agents:
        o = np.asarray(observations[agent], dtype=np.float32)[None, :]
        if t < first:
            a = prefix[t]
        else:
            col = min(t - first, kind.size - 1)
            a = actions_for(rudder_fractions(o, kind[col:col + 1], value[col:col + 1]), action_mode)[0]
        a = int(a) if action_mode == "paper" else a
        actions.append(a)
        observations, rewards, term, trunc, infos = env.step({agent: a})
        ret += float(rewards[agent])
        t += 1
        if term[agent] or trunc[agent]:
            info = infos[agent]
            hit = [e["with"] for e in info.get("events", ()) if e.get("type") == "collision"]
            return {"end": info["end"], "steps": t, "hit": hit, "instance": env.instance, "actions": actions,
                    "return": ret}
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
    best_return: float | None = None  # the winning plan's return in the batched env (None: lost)
    best_clearance_L: float | None = None  # the winning plan's clearance bound (None: lost, or not measured)


def _score(out: Outcome) -> np.ndarray:
    s = out.closest_L + COLLISION_PENALTY_L * (out.end == rw.CODE_COLLISION)
    return np.where(out.end == rw.CODE_GOAL, -np.inf, s)


class Search:
    """The per-seed search on one scenario (module docstring); one batched env of ``batch`` copies reused."""

    def __init__(self, scenario, *, batch: int = 192, rounds: int = 5, cpu_budget_s: float = 8.0,
                 action_mode: str | None = None, search_seed: int = SEARCH_SEED, pick: str = "first",
                 observation: str | None = None):
        if pick not in PICKS:
            raise ValueError(f"pick must be one of {PICKS}, got {pick!r}")
        kwargs = {} if action_mode is None else {"action": action_mode}
        if observation is not None:
            kwargs["observation"] = observation
        self.env = MarineTrafficVectorEnv(scenario, batch, pool_size=1, **kwargs)
        if pick == "safest" and neighbour_columns(observation_names(self.env)) is None:
            raise ValueError('pick="safest" reads the clearance from the neighbours observation: pass '
                             'observation="neighbours"')
        self.pick = pick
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

    def run(self, seed: int, prefix=None) -> SeedResult:
        """Search the episode of ``seed`` (from the state after the env actions ``prefix``, when given: module
        docstring, "From a state along an episode")."""
        t0 = time.process_time()
        if prefix is None:
            rng = np.random.default_rng((self.search_seed, int(seed)))
            horizon, structured = self.horizon, self.structured
        else:
            prefix = list(prefix)
            rng = np.random.default_rng((self.search_seed, int(seed), len(prefix)))
            horizon = self.horizon - len(prefix)
            if horizon < 1:
                raise ValueError(f"a prefix of {len(prefix)} actions leaves nothing of the {self.horizon}-step "
                                 "episode to search")
            structured = structured_plans(horizon)
        tried: list[Plans] = []
        outcomes: list[Outcome] = []
        won_at = None
        cut = False
        r = 0
        for r in range(self.rounds):
            if r == 0:
                plans = Plans.concat([structured, random_plans(rng, self.batch - len(structured), horizon)])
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
                                      random_plans(rng, n_random, horizon)])
            out = fly(self.env, seed, plans, self.action_mode, stop_on_goal=False, prefix=prefix)
            tried.append(plans)
            outcomes.append(out)
            goal = np.flatnonzero(out.end == rw.CODE_GOAL)
            if goal.size:
                won_at = (len(tried) - 1, self._winner(out, goal))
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
            win = outcomes[won_at[0]]
            best_return = float(win.ret[won_at[1]])
            best_clearance = None if np.isnan(win.clearance_L[won_at[1]]) else float(win.clearance_L[won_at[1]])
        else:
            best_return = best_clearance = None
            all_plans = Plans.concat(tried)
            i = int(np.argmin(scores))
            best = (all_plans.kind[i].copy(), all_plans.value[i].copy())
            label = None
        closest = float(np.concatenate([o.closest_L for o in outcomes])[flown].min())
        return SeedResult(seed=int(seed), won=won_at is not None, plan=label, candidates=int(flown.sum()),
                          rounds=r + 1 if not cut else r, cpu_s=time.process_time() - t0, cut=cut, ends=counts,
                          latest_collision_step=latest, best_closest_L=closest, best=best,
                          best_return=best_return, best_clearance_L=best_clearance)

    def _winner(self, out: Outcome, goal: np.ndarray) -> int:
        """Which of the round's winning candidates ``goal`` the search keeps (module docstring, "Which winner")."""
        if self.pick == "first":
            return int(goal[0])
        clear = np.minimum(out.clearance_L[goal], CLEARANCE_CAP_L)
        order = np.lexsort((-out.ret[goal], -clear))  # the last key sorts first: clearance, then return
        return int(goal[order[0]])
