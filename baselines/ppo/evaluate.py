"""The PPO model card's held-out check: the deterministic policy on seeds ``EVAL_SEED_BASE + i`` of every training
family of any config (:data:`.families.MIXTURE_V4` and ppo-v5's mirrored islands; disjoint from training and suite seeds, :mod:`.families`), and
on library scenarios at their first evaluation seed.

    python -m marinetraffic.baselines.ppo.evaluate [--checkpoint ppo] [--episodes 50]

Each family is run in its batched env (copy i starts on seed ``EVAL_SEED_BASE + i``; only that first episode of
each copy counts); library scenarios in the standard env.  Prints one line per family and scenario: episodes,
success, collision, wandering and time-limit rates.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from marinetraffic.envs.rewards import ENDINGS

from .families import EVAL_SEED_BASE, MIXTURE_V4, MIXTURE_V5
from .policy import PPOPolicy

LIBRARY_CHECK = ("static-line-1-v1", "static-path-2-v1", "square-v1", "dynamic-1-v1", "dynamic-2-v1",
                 "dynamic-3-v1", "dynamic-4-v1", "head-on-v2", "crossing-give-way-v1", "overtaking-v2",
                 "imazu-01-v1", "imazu-05-v1", "imazu-14-v1")


def family_endings(policy: PPOPolicy, scenario: str, episodes: int) -> list[str]:
    """The ending of the first episode of each of ``episodes`` copies, copy i on seed EVAL_SEED_BASE + i."""
    from marinetraffic.envs.vector import make_vector_env

    env = make_vector_env(episodes, scenario, observation=policy.observation, action=policy.action)
    obs, _ = env.reset(seed=[EVAL_SEED_BASE + i for i in range(episodes)])
    endings: list[str | None] = [None] * episodes
    while any(e is None for e in endings):
        obs, _, _, _, info = env.step(policy.actions(obs).astype(np.float64))
        if "final_info" in info:
            for i in np.flatnonzero(info["_final_info"]):
                if endings[i] is None:
                    endings[i] = ENDINGS[int(info["final_info"]["end"][i])]
    return endings


def scenario_ending(policy: PPOPolicy, scenario: str) -> str:
    """The ending of the (first) agent in one episode of a library scenario at its first eval seed."""
    import marinetraffic

    env = marinetraffic.parallel_env(scenario, observation=policy.observation, action=policy.action)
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
    args = parser.parse_args(argv)
    policy = PPOPolicy(args.checkpoint)
    print(f"policy ppo {policy.version} ({policy.path}); seeds {EVAL_SEED_BASE} + i")
    print(f"{'family / scenario':<30} {'n':>4} {'goal':>6} {'coll':>6} {'wand':>6} {'time':>6}")
    every = []
    for fam in MIXTURE_V4 + MIXTURE_V5[-1:]:  # every family any config trains on (v4's, v5's mirrored islands)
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
