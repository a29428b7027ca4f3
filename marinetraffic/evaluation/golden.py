"""Golden rollouts: a few reference episodes and a digest of what happened in them.

A fixed set of :class:`Case` s (scenario, seed, policy) chosen so that together they exercise every part of the
simulation: static circles and polygons, land and a boundary, a current, constant-velocity obstacles, autopilot
traffic with and without the COLREG avoider (``avoid: true``), a replayed track, generated scenarios, sensor noise,
several agents, all three observation modes, both action modes, three hull models, and every ending (goal; collision
with a ship, a moving obstacle, a static circle or polygon, land, the boundary; wandering; time limit). Only
classical and scripted policies (``los-pid``, ``sbmpc``, ``random``, ``hold-rudder``) are used, so that nothing here
needs torch. Every episode runs through the public API only (:func:`marinetraffic.parallel_env`,
:func:`marinetraffic.policies.load_policy`, :func:`marinetraffic.scenario.loads`, and the env's public ``world`` for
the pose of every ship).

>>> from marinetraffic.evaluation import golden
>>> [case.name for case in golden.episodes()][:2]
>>> golden.digest(golden.episodes()[0])        # sha256 hex of one episode
>>> golden.fingerprint()                        # one sha256 over every case: the behaviour fingerprint

The digest is taken over values rounded to fixed quanta (:data:`QUANTA`: 1 mm for positions, 1e-6 rad for angles,
1e-6 for rewards, risk and observations) together with the discrete outcomes (step counts, endings, events, critical
obstacles), so that a change of the last bits of a float, from a libm or numba release or from a refactor that
reorders a sum (differences of ~1e-11 m), leaves it alone, while any change of behaviour a user could see moves it.
Playing every case takes about 2 CPU s once the numba kernels are compiled (a cold numba cache adds about 18 s of
compilation, once). A rounded value flips only when the float lies within the perturbation of a rounding boundary:
for a perturbation delta the chance is about delta / quantum per value (1e-8 for 1e-11 m against 1 mm). Observations
are float32, whose resolution near 10 L is about 1e-6: there a float64 perturbation delta flips a rounded value with
a chance of about delta / 1e-6, still negligible for round-off (delta ~ 1e-13).

The stored digests live in ``tests/golden/rollouts.json`` and tests/evaluation/test_golden.py compares them. A
change of behaviour updates them in the same commit, with its reason in the commit message::

    python -m marinetraffic.evaluation.golden --write tests/golden/rollouts.json

The same digests came out of version 0.1 (commit 141fcf2, before the package layout of 0.2) and of the refactored
0.2 tree, whose trajectories differ from 0.1 by at most ~1e-11. Result files record :func:`behaviour_fingerprint`
(the behaviour fingerprint of issue 10, computed once per process), so that ``leaderboard check`` can tell when the
simulation that produced a result has changed since.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import json
import sys
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import parallel_env
from ..policies import env_modes, load_policy

FORMAT = "marinetraffic-golden-rollouts"
FORMAT_VERSION = 1
"""Bumped when the way episodes are serialised for the digest changes (every digest changes with it)."""

QUANTA = {"position_m": 1e-3, "angle_rad": 1e-6, "reward": 1e-6, "observation": 1e-6, "risk": 1e-6}
"""The rounding step of each kind of value before it is digested."""

# Sentinels for non-finite values (an observation may be inf when nothing is visible): outside the range any
# finite rounded value can take (1e18 quanta would be 1e15 m).
_NAN, _POS_INF, _NEG_INF = np.iinfo(np.int64).min, np.iinfo(np.int64).max, np.iinfo(np.int64).min + 1

# A scenario written for the golden rollouts alone (it is not in the library): the two static obstacle shapes side
# by side, a constant-velocity obstacle, plain autopilot traffic on another hull model, sensor noise, a detection
# range and a safety radius, none of which a single library scenario combines.  v2 (0.2): the tanker sails at its
# own design speed, inside its envelope (v1 gave it the reference ship's 24 kn, 1.55 times its 15.5 kn, which the
# 110 % engine limit of 0.2 cannot hold).
MIXED_SCENARIO = """\
format_version: 1
id: golden-mixed-v2
description: "Golden rollouts: a circle, a polygon, a boundary, a drifting obstacle, KVLCC2 traffic, noisy sensing."
tags: [golden]
units: {length: L, speed: U, angle: deg}

environment:
  boundary: [[-4, -12], [34, -12], [34, 12], [-4, 12]]

vessels:
  - {name: own, type: kcs-mmg-standard, control: agent, position: [0, 0], heading: 0, speed: 1,
     route: [[12, 3], [26, 0]]}
  - {name: tanker, type: kvlcc2, control: autopilot, avoid: false, position: [22, 9], heading: 235, speed: 15.5 kn,
     route: [[8, -6], [-2, -11]]}
  - {name: drifter, type: kcs, control: constant, position: [30, -4], heading: 160, speed: 0.3, radius: 0.4}

obstacles:
  - {name: rock, circle: {centre: [6, 2.2], radius: 1}}
  - {name: reef, polygon: [[17, -1], [19.5, -0.5], [18, 1.5]]}

sensing:
  detection_range: 25
  position_noise: 3 m
  velocity_noise: 0.05 mps

termination:
  waypoint_radius: 2 L
  safety_radius: 10 m
  time_limit: 45 L/U
"""


@dataclass(frozen=True)
class Case:
    """One golden episode: ``scenario`` is a library id, or the YAML text of a scenario (see :data:`MIXED_SCENARIO`);
    ``options`` are the policy's keyword options and ``env_options`` extra keywords for ``parallel_env``
    (``observation`` and ``action`` default to the policy's own)."""

    name: str
    scenario: str
    seed: int
    policy: str
    options: tuple[tuple[str, Any], ...] = ()
    env_options: tuple[tuple[str, Any], ...] = ()
    exercises: str = ""


_CASES = (
    Case("head-on-avoiding-traffic", "head-on-v1", 0, "los-pid",
         exercises="autopilot traffic with the COLREG avoider (avoid: true); LOS-PID reaches the goal"),
    Case("imazu-14-sbmpc", "imazu-14-v1", 0, "sbmpc-v1",
         exercises="three constant-velocity ships; SB-MPC gives way to all of them and reaches the goal"),
    Case("crossing-random-sbmpc", "crossing-random-v1", 1000, "sbmpc-v1",
         exercises="a sampled crossing with plain autopilot traffic (avoid: false); goal"),
    Case("replay-random", "replay-crossing-v1", 4, "random",
         exercises="a replayed lat/lon track; random discrete rudder until the time limit"),
    Case("narrow-channel-los-pid", "narrow-channel-v1", 2, "los-pid",
         exercises="land and a current; four agents; a collision between two of them and two goals"),
    Case("narrow-channel-hold", "narrow-channel-v1", 0, "hold-rudder", options=(("rudder_deg", 5.0),),
         exercises="four agents turning into the shores: land contacts"),
    Case("paper-dynamic-random", "paper-dynamic-v1", 6, "random",
         exercises="the paper-dynamic generator, the 9-value observation; collision with a moving obstacle"),
    Case("static-path-hold", "static-path-1-v1", 0, "hold-rudder",
         exercises="the 7-value static observation; contact with a static circle"),
    Case("four-way-hold", "four-way-crossing-v1", 0, "hold-rudder",
         exercises="four agents colliding with each other at one point, several contacts in one step"),
    Case("multi-crossing-neighbours", "multi-crossing-v1", 3, "random",
         options=(("action", "continuous"), ("observation", "neighbours")),
         exercises="the multi-crossing generator, the neighbours observation, continuous random rudder; "
                   "wandering and time limits"),
    Case("mixed-sbmpc", MIXED_SCENARIO, 0, "sbmpc-v1",
         exercises="SB-MPC past a circle, a polygon, KVLCC2 autopilot traffic and a drifting obstacle to the goal"),
    Case("mixed-random", MIXED_SCENARIO, 0, "random",
         exercises="noisy paper observations; random rudder into the polygon (with a safety radius)"),
    Case("mixed-hold", MIXED_SCENARIO, 0, "hold-rudder", options=(("rudder_deg", -2.0),),
         exercises="a slow port turn out of the boundary"),
    # 0.2 (issues 11 and 13): SB-MPC v2 with speed, the chart, the traffic models, along-track acceptance
    Case("imazu-14-sbmpc-v2", "imazu-14-v1", 0, "sbmpc",
         exercises="SB-MPC v2 in the rudder+speed action against three crossing ships"),
    Case("channel-bend-traffic", "channel-bend-v1", 5000, "los-pid",
         exercises="avoiding traffic on SB-MPC v2 with the land chart, both ways round a bend; LOS-PID agent"),
    Case("encounters-random-sbmpc", "encounters-random-v1", 7, "sbmpc",
         exercises="the colregs-encounter generator and its scripted behaviours (sbmpc, none, port-turn)"),
    Case("square-along-track", "square-wind-current-v2", 1000, "sbmpc",
         exercises="along-track waypoint acceptance on a four-leg route in gusting wind and current"),
    Case("encounter-dynamic-random", "encounter-dynamic-v1", 3, "random",
         exercises="the encounter-dynamic generator (moving circles drawn to meet the route)"),
)


def episodes() -> tuple[Case, ...]:
    """The golden cases, in a fixed order."""
    return _CASES


def case(name: str) -> Case:
    """The golden case called ``name``."""
    for c in _CASES:
        if c.name == name:
            return c
    raise KeyError(f"no golden case {name!r}; the cases are {', '.join(c.name for c in _CASES)}")


# ---- recording ----------------------------------------------------------------------------------------------------

@dataclass
class Step:
    """What one env step did: the pose of every ship after it and each stepped agent's outcome."""

    index: int
    position_m: np.ndarray  # (n_ships, 2)
    heading_rad: np.ndarray  # (n_ships,)
    active: np.ndarray  # (n_ships,) bool
    agents: dict[str, dict]  # per agent stepped: action, observation, reward, terminated, truncated, end, events...


@dataclass
class Episode:
    """A recorded golden episode: plain data, so that it can be copied, perturbed and digested again."""

    case: str
    scenario_id: str
    ships: list[str]
    start: Step
    steps: list[Step] = field(default_factory=list)

    @property
    def endings(self) -> dict[str, str]:
        """Each agent's ending, in the order the agents ended."""
        return {a: r["end"] for s in self.steps for a, r in s.agents.items() if r["end"] is not None}


def _scenario(c: Case):
    if "\n" in c.scenario:  # YAML text
        from ..scenario import loads

        return loads(c.scenario)
    return c.scenario


def _plain(value):
    """A JSON-able copy of an info value (numpy scalars become Python ones)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _pose(env, index: int, agents: dict) -> Step:
    w = env.world
    return Step(index=index, position_m=np.array(w.position_m, dtype=np.float64),
                heading_rad=np.array(w.heading_rad, dtype=np.float64), active=np.array(w.active, dtype=bool),
                agents=agents)


_DERIVED_EVENTS = ("envelope", "traffic-contact")


def _outcome(info: dict) -> dict:
    critical = info.get("critical")
    return {"cr": float(info["cr"]), "critical": None if critical is None else _plain(critical),
            # Envelope and traffic-contact events are left out: they are functions of the states digested already.
            "events": _plain([e for e in info["events"] if e["type"] not in _DERIVED_EVENTS]), "end": info["end"]}


def rollout(c: Case) -> Episode:
    """Play one golden case through the public API and record it."""
    policy = load_policy(c.policy, **dict(c.options))
    env_options = {**env_modes(policy), **dict(c.env_options)}
    env = parallel_env(_scenario(c), **env_options)
    try:
        observations, infos = env.reset(seed=c.seed)
        policy.reset(seed=c.seed)
        start = {a: {"observation": np.array(observations[a], dtype=np.float64), **_outcome(infos[a])}
                 for a in observations}
        episode = Episode(case=c.name, scenario_id=env.scenario.id, ships=list(env.world.names),
                          start=_pose(env, 0, start))
        while env.agents:
            actions = policy.act(observations, infos)
            observations, rewards, terminations, truncations, infos = env.step(actions)
            agents = {}
            for a in observations:
                agents[a] = {"action": np.array(actions[a]), "observation": np.array(observations[a], np.float64),
                             "reward": float(rewards[a]), "terminated": bool(terminations[a]),
                             "truncated": bool(truncations[a]), **_outcome(infos[a])}
            episode.steps.append(_pose(env, env.world.step_count, agents))
    finally:
        env.close()
    return episode


# ---- the digest ---------------------------------------------------------------------------------------------------

def quantise(values, quantum: float) -> np.ndarray:
    """``values`` as int64 multiples of ``quantum`` (round half to even), non-finite values as sentinels."""
    a = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(a)
    q = np.rint(np.where(finite, a, 0.0) / quantum).astype(np.int64)
    if not finite.all():
        q = np.where(np.isnan(a), _NAN, np.where(a == np.inf, _POS_INF, np.where(a == -np.inf, _NEG_INF, q)))
    return q


class _Digest:
    """sha256 over tagged, length-prefixed records, so that no two different streams can run together."""

    def __init__(self):
        self._h = hashlib.sha256()

    def text(self, tag: str, value) -> None:
        data = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True).encode()
        self._h.update(f"{tag}:t{len(data)}:".encode() + data)

    def numbers(self, tag: str, values, quantum: float) -> None:
        q = quantise(values, quantum)
        data = q.astype("<i8").tobytes()
        self._h.update(f"{tag}:n{q.shape}:".encode() + data)

    def hexdigest(self) -> str:
        return self._h.hexdigest()


def _action(h: _Digest, action: np.ndarray) -> None:
    if np.issubdtype(action.dtype, np.integer):
        h.text("action", int(action))  # the discrete mode: an index
    else:  # the continuous mode: the rudder in degrees; digested as an angle
        h.numbers("action", np.radians(action.astype(np.float64)), QUANTA["angle_rad"])


def _step(h: _Digest, step: Step) -> None:
    h.text("step", step.index)
    h.numbers("position", step.position_m, QUANTA["position_m"])
    h.numbers("heading", step.heading_rad, QUANTA["angle_rad"])
    h.text("active", step.active.astype(int).tolist())
    for a in sorted(step.agents):
        r = step.agents[a]
        h.text("agent", a)
        if "action" in r:
            _action(h, r["action"])
        h.numbers("observation", r["observation"], QUANTA["observation"])
        if "reward" in r:
            h.numbers("reward", [r["reward"]], QUANTA["reward"])
            h.text("flags", [r["terminated"], r["truncated"]])
        h.numbers("cr", [r["cr"]], QUANTA["risk"])
        h.text("outcome", {"critical": r["critical"], "events": r["events"], "end": r["end"]})


def digest_episode(episode: Episode) -> str:
    """The sha256 (hex) of a recorded episode's rounded values and discrete outcomes."""
    h = _Digest()
    h.text("format", [FORMAT, FORMAT_VERSION, QUANTA])
    h.text("case", [episode.case, episode.scenario_id, episode.ships])
    _step(h, episode.start)
    for step in episode.steps:
        _step(h, step)
    h.text("summary", {"steps": len(episode.steps), "endings": episode.endings})
    return h.hexdigest()


def digest(c: Case | str) -> str:
    """The digest of one golden case (a :class:`Case` or its name), played afresh."""
    return digest_episode(rollout(case(c) if isinstance(c, str) else c))


def combine(digests: dict[str, str]) -> str:
    """One sha256 over per-case digests (keyed by case name, order irrelevant)."""
    h = _Digest()
    h.text("format", [FORMAT, FORMAT_VERSION])
    h.text("cases", sorted(digests.items()))
    return h.hexdigest()


def summarise(played) -> dict:
    """Every recorded episode's digest, step count and endings, and the fingerprint over them: the content of
    ``tests/golden/rollouts.json``."""
    rows = {e.case: {"digest": digest_episode(e), "steps": len(e.steps), "endings": e.endings} for e in played}
    return {"format": FORMAT, "version": FORMAT_VERSION, "quanta": dict(QUANTA), "cases": rows,
            "fingerprint": combine({name: row["digest"] for name, row in rows.items()})}


def compute(cases=None) -> dict:
    """:func:`summarise` of the golden cases (or of ``cases``), played afresh."""
    return summarise(rollout(c) for c in (episodes() if cases is None else cases))


def fingerprint() -> str:
    """The behaviour fingerprint: one digest over every golden case, computed by the code that is running."""
    return compute()["fingerprint"]


@functools.lru_cache(maxsize=1)
def behaviour_fingerprint() -> str:
    """:func:`fingerprint`, computed once per process: what every result records and what ``leaderboard check``
    compares every result with (the code cannot change under a running process, so once is enough)."""
    return fingerprint()


# ---- the command line ---------------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m marinetraffic.evaluation.golden",
                                     description="Play the golden rollouts; print each case's digest and the total.")
    parser.add_argument("--write", metavar="PATH", help="also write the digests as JSON (tests/golden/rollouts.json)")
    parser.add_argument("--case", action="append", metavar="NAME", help="only this case (repeatable)")
    args = parser.parse_args(argv)
    cases = [case(n) for n in args.case] if args.case else list(episodes())
    started = time.process_time()
    result = compute(cases)
    for name, row in result["cases"].items():
        endings = ", ".join(f"{a} {e}" for a, e in row["endings"].items())
        print(f"{row['digest']}  {name}  ({row['steps']} steps: {endings})")
    print(f"{result['fingerprint']}  total over {len(cases)} case(s), {time.process_time() - started:.2f} CPU s")
    if args.write:
        if args.case:
            parser.error("--write stores every case: do not combine it with --case")
        from ..files import atomic_write_text

        atomic_write_text(args.write, json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
