"""The PPO model card's held-out check: the deterministic policy on seeds ``EVAL_SEED_BASE + i`` of every training
family of any config (:data:`.families.EVALUATED`; disjoint from training and suite seeds, :mod:`.families`), and
on library scenarios at their first evaluation seed.

    python -m marinetraffic.baselines.ppo.evaluate [--checkpoint ppo] [--episodes 50] [--opening]

Each family is run in its batched env (copy i starts on seed ``EVAL_SEED_BASE + i``; only that first episode of
each copy counts); library scenarios in the standard env.  Prints one line per family and scenario: episodes,
success, collision, wandering and time-limit rates.  ``--opening`` prints instead, per family, the opening turn
(:func:`opening_turns`): how the first steps of each episode turn the ship, to port or to starboard, which is how the
model card found that the ppo-v4 network turns to port at the start of every long, on-course route.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from marinetraffic.envs.rewards import ENDINGS
from marinetraffic.policies import env_modes

from .families import EVAL_SEED_BASE, EVALUATED
from .policy import PPOPolicy

LIBRARY_CHECK = ("static-line-1-v1", "static-path-2-v1", "square-v1", "dynamic-1-v1", "dynamic-2-v1",
                 "dynamic-3-v1", "dynamic-4-v1", "head-on-v2", "crossing-give-way-v1", "overtaking-v2",
                 "imazu-01-v1", "imazu-05-v1", "imazu-14-v1")


def family_endings(policy: PPOPolicy, scenario: str, episodes: int) -> list[str]:
    """The ending of the first episode of each of ``episodes`` copies, copy i on seed EVAL_SEED_BASE + i."""
    from marinetraffic.envs.vector import make_vector_env

    env = make_vector_env(episodes, scenario, **env_modes(policy))
    obs, _ = env.reset(seed=[EVAL_SEED_BASE + i for i in range(episodes)])
    endings: list[str | None] = [None] * episodes
    while any(e is None for e in endings):
        obs, _, _, _, info = env.step(policy.actions(obs).astype(np.float64))
        if "final_info" in info:
            for i in np.flatnonzero(info["_final_info"]):
                if endings[i] is None:
                    endings[i] = ENDINGS[int(info["final_info"]["end"][i])]
    return endings


OPENING_STEPS = 10
OPENING_TURN_RAD = float(np.radians(5.0))  # the judge's course-alteration threshold (rule_thresholds.TURN_DETECT_DEG)


def opening_turns(policy: PPOPolicy, scenario: str, episodes: int, steps: int = OPENING_STEPS) -> np.ndarray:
    """(episodes,) rad: the course change over ground (+ to starboard) of copy i's first episode on seed
    EVAL_SEED_BASE + i over its first ``steps`` steps (up to its ending if sooner), read from the observation
    (:func:`.colreg_shaping.course_to_leg`, against the first leg)."""
    from marinetraffic.envs.vector import make_vector_env

    from .colreg_shaping import course_to_leg

    env = make_vector_env(episodes, scenario, **env_modes(policy))
    obs, _ = env.reset(seed=[EVAL_SEED_BASE + i for i in range(episodes)])
    start = course_to_leg(obs)
    turn = np.zeros(episodes)
    live = np.ones(episodes, dtype=bool)
    for _ in range(steps):
        obs, _, term, trunc, info = env.step(policy.actions(obs).astype(np.float64))
        final = np.where(info["_final_obs"][:, None], info["final_obs"], obs) if "final_obs" in info else obs
        now = (course_to_leg(final) - start + np.pi) % (2.0 * np.pi) - np.pi
        turn = np.where(live, now, turn)
        live &= ~(term | trunc)
    return turn


def scenario_ending(policy: PPOPolicy, scenario: str) -> str:
    """The ending of the (first) agent in one episode of a library scenario at its first eval seed."""
    import marinetraffic

    env = marinetraffic.parallel_env(scenario, **env_modes(policy))
    seeds = getattr(env.scenario, "eval_seeds", ()) or (0,)
    observations, infos = env.reset(seed=int(seeds[0]))
    first = env.possible_agents[0]
    end = None
    while env.agents:
        observations, _, _, _, infos = env.step(policy.act(observations, infos))
        if first in infos and infos[first].get("end"):
            end = end or infos[first]["end"]
    return str(end)


def rates(endings) -> dict[str, float]:
    n = len(endings)
    return {e: sum(x == e for x in endings) / n for e in ENDINGS}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--checkpoint", default="ppo")
    parser.add_argument("--episodes", type=int, default=50, help="held-out episodes per family")
    parser.add_argument("--no-library", action="store_true")
    parser.add_argument("--opening", action="store_true", help=f"the opening turn per family instead: the course "
                        f"change over the first {OPENING_STEPS} steps, port / starboard beyond 5 deg")
    args = parser.parse_args(argv)
    policy = PPOPolicy(args.checkpoint)
    print(f"policy ppo {policy.version} ({policy.path}); seeds {EVAL_SEED_BASE} + i")
    if args.opening:
        print(f"{'family':<30} {'n':>4} {'port':>6} {'stbd':>6} {'median deg':>11}")
        for fam in EVALUATED:
            turn = opening_turns(policy, fam.resolved(), args.episodes)
            print(f"{fam.name:<30} {turn.size:>4} {np.mean(turn < -OPENING_TURN_RAD):>6.0%} "
                  f"{np.mean(turn > OPENING_TURN_RAD):>6.0%} {np.degrees(np.median(turn)):>+11.1f}", flush=True)
        return 0
    print(f"{'family / scenario':<30} {'n':>4} {'goal':>6} {'coll':>6} {'wand':>6} {'time':>6}")
    every = []
    for fam in EVALUATED:  # every family any config trains on
        t = time.perf_counter()
        endings = family_endings(policy, fam.resolved(), args.episodes)
        every += endings
        r = rates(endings)
        print(f"{fam.name:<30} {len(endings):>4} " + " ".join(f"{r[e]:>6.0%}" for e in ENDINGS)
              + f"   ({time.perf_counter() - t:.0f} s)", flush=True)
    r = rates(every)
    print(f"{'all families':<30} {len(every):>4} " + " ".join(f"{r[e]:>6.0%}" for e in ENDINGS))
    if not args.no_library:
        for sid in LIBRARY_CHECK:
            print(f"{sid:<30} {scenario_ending(policy, sid)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
