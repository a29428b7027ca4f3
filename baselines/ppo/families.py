"""The training mixture of the PPO baseline: which distributions, how many batched-env copies each, and the seeds.

Every family is one batched env (:func:`marinetraffic.envs.vector.make_vector_env`: the compiled kernel where it
serves the scenario, one standard env per copy, :class:`~marinetraffic.envs.vector.SteppedVectorEnv`, where traffic
avoids with SB-MPC), stepped in turn with the others on every rollout step, so a family's share of the data is its
share of the copies.  The families with avoiding traffic step at about a tenth of the kernel's rate (measured:
2.7 k against 27-36 k steps per CPU second with 64 copies), so they get few copies.  The four families
:data:`MIXTURE_V4` adds (constant-velocity targets, land polygons) run in the kernel: 46-84 k steps per CPU second
with 32 copies, against 33 k for paper-static in the same measurement (model card).

**Seeds.**  Family ``f`` of run seed ``s`` starts its copies on the batched env's consecutive seeds from
:func:`family_seed_base` ``= 2**62 + (s mod 2**10) * 2**50 + f * 2**40 + restart * 2**30`` (``restart``: how
many times the run was resumed), and its auto-resets carry on consecutively (fewer than 2**30 episodes per start),
so every training seed lies in [2**62, 2**63): disjoint from the public suites' seeds (explicit seeds and
``1 000 000 + i``, all below 2**62 by the suite validator), from the held-out suites' salted seeds in
[10**12, 2 * 10**12) and from :data:`EVAL_SEED_BASE` + i, the held-out check of the model card
(``tests/baselines/test_ppo.py`` asserts it).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
TRAINING_SEED_FLOOR = 2 ** 62
SEEDS_PER_START = 2 ** 30
EVAL_SEED_BASE = 5 * 10 ** 12
"""Held-out check seeds of the model card: ``EVAL_SEED_BASE + i``, above the held-out suites' [10**12, 2 * 10**12)
and below the training seeds."""


@dataclass(frozen=True)
class Family:
    name: str
    scenario: str  # a library id or a file in baselines/ppo/scenarios
    num_envs: int

    def resolved(self) -> str:
        local = SCENARIO_DIR / f"{self.scenario}.yaml"
        return str(local) if local.exists() else self.scenario


MIXTURE: tuple[Family, ...] = (
    # the paper's distributions
    Family("paper-static", "paper-static-v1", 24),
    Family("paper-dynamic", "paper-dynamic-v1", 24),
    # encounter-rich moving obstacles, with free water
    Family("encounter-dynamic", "encounter-dynamic-v1", 32),
    # random COLREG encounters (kernel: targets hold course; stepped: some targets avoid)
    Family("crossing-give-way", "crossing-give-way-random-v1", 12),
    Family("overtaking", "overtaking-random-v1", 12),
    Family("head-on", "head-on-random-v1", 4),
    Family("crossing-stand-on", "crossing-stand-on-random-v1", 4),
    Family("being-overtaken", "being-overtaken-random-v1", 4),
    Family("encounters", "encounters-random-v1", 4),
    # four-ship crossings with one agent among scripted ships
    Family("multi-scripted", "multi-crossing-scripted-v1", 24),
    Family("multi-avoiding", "multi-crossing-avoiding-v1", 4),
)
"""The default mixture (the model card states the shares it trained with)."""

MIXTURE_V4: tuple[Family, ...] = MIXTURE + (
    # Imazu-like encounters at the Imazu set's scale (a 96 L route): one to three constant-velocity targets on
    # collision courses to one meeting point (baselines/ppo/scenarios/imazu-like-*.yaml; generated, never the
    # suite's imazu-NN)
    Family("imazu-like-1", "imazu-like-1-v1", 4),
    Family("imazu-like-2", "imazu-like-2-v1", 10),
    Family("imazu-like-3", "imazu-like-3-v1", 10),
    # land: two near-round islands on or beside the route (baselines/ppo/scenarios/islands-v1.yaml)
    Family("islands", "islands-v1", 16),
)
"""The mixture of config ``ppo-v4``: :data:`MIXTURE` and four families for what the board tests and it lacked
(all served by the compiled kernel: targets hold course and speed, land is a polygon)."""


MIXTURE_V5: tuple[Family, ...] = MIXTURE_V4[:-1] + (
    # islands-v1 drawn beside its mirror image (y -> -y), 8 copies each: islands-v1 alone is won by a drift to
    # port from the start (its southern island lies west of the axis, the northern one east), and the ppo-v4
    # network learnt that drift for every long, on-course start (model card)
    Family("islands", "islands-v1", 8),
    Family("islands-mirrored", "islands-mirrored-v1", 8),
)
"""The mixture of config ``ppo-v5``: :data:`MIXTURE_V4` with the islands family split between islands-v1 and its
mirror image (the same 188 copies)."""


MIXTURE_V6: tuple[Family, ...] = MIXTURE_V4 + (
    # two-way channels about 6 L wide that bend 40 deg to starboard or to port, a course-holding ship coming the
    # other way (baselines/ppo/scenarios/channel-*.yaml; generated, never the suite's channel-bend-v1): land that
    # only the range rays show (the neighbours rows show no land)
    Family("channel-starboard", "channel-starboard-v1", 8),
    Family("channel-port", "channel-port-v1", 8),
)
"""The mixture of config ``ppo-v6``: :data:`MIXTURE_V4` and two channel families (204 copies; the earlier families
keep their indices, and so their seeds)."""

MIXTURE_V7: tuple[Family, ...] = MIXTURE_V4 + (
    # routes of 2-4 legs that turn 45-120 deg at each waypoint, a static circle on most legs
    # (baselines/ppo/scenarios/static-legs-v1.yaml, the static-legs generator; never the suite's square-v1): every
    # earlier family has a one-leg route, and the ppo-v8 network ran into the obstacle after square-v1's first turn
    Family("static-legs", "static-legs-v1", 16),
)
"""The mixture of config ``ppo-v10``: :data:`MIXTURE_V4` and the multi-leg family (204 copies; the earlier families
keep their indices, and so their seeds)."""

MIXTURE_V8: tuple[Family, ...] = MIXTURE_V7 + (
    # ppo-v6's two channels, and the same channels with a slower course-holding ship ahead in the own lane
    # (baselines/ppo/scenarios/channel-leader-*.yaml; never the suite's channel-bend-v1, where the rudder-only
    # networks ran into its leader): banks that only the range rays show, a ship to follow or overtake
    Family("channel-starboard", "channel-starboard-v1", 6),
    Family("channel-port", "channel-port-v1", 6),
    Family("channel-leader-starboard", "channel-leader-starboard-v1", 6),
    Family("channel-leader-port", "channel-leader-port-v1", 6),
)
"""The mixture of config ``ppo-v13``: :data:`MIXTURE_V7` and four channel families (228 copies; the earlier
families keep their indices, and so their seeds)."""

MIXTURE_V9: tuple[Family, ...] = MIXTURE_V7 + (
    # static-legs-v1's routes in a random gusting wind and current on kcs-mmg-standard
    # (baselines/ppo/scenarios/static-legs-weather-v1.yaml; never the suite's square-wind-current-v2): no earlier
    # family has wind or current, and the ppo-v12 network circled from the start of that square
    Family("static-legs-weather", "static-legs-weather-v1", 16),
)
"""The mixture of config ``ppo-v14``: :data:`MIXTURE_V7` and the multi-leg family in weather (220 copies; the
earlier families keep their indices, and so their seeds)."""

EVALUATED: tuple[Family, ...] = (MIXTURE_V4 + MIXTURE_V5[-1:] + MIXTURE_V6[-2:] + MIXTURE_V7[-1:]
                                 + MIXTURE_V8[-2:] + MIXTURE_V9[-1:])
"""Every family some config trains on (the model card's held-out check runs them all)."""


def pilot_families(families: tuple[Family, ...]) -> tuple[Family, ...]:
    """A quarter of each family's copies (at least one): the trainer's ``--pilot``."""
    return tuple(Family(f.name, f.scenario, max(1, f.num_envs // 4)) for f in families)


PILOT: tuple[Family, ...] = pilot_families(MIXTURE)
"""A quarter of the copies (short runs and the smoke test)."""


def family_seed_base(run_seed: int, family_index: int, restart: int = 0) -> int:
    """The first seed of family ``family_index``'s copies (module docstring)."""
    if not 0 <= family_index < 2 ** 10 or not 0 <= restart < 2 ** 10:
        raise ValueError(f"family index {family_index} or restart {restart} out of range")
    return TRAINING_SEED_FLOOR + (int(run_seed) % 2 ** 10) * 2 ** 50 + family_index * 2 ** 40 + restart * SEEDS_PER_START
