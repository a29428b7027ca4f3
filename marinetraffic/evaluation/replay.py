"""Replaying recorded rudder commands through the simulator: an episode rebuilt from its compact evidence.

:func:`replay` plays a :class:`.compact.CompactEpisode` on its library scenario and seed, feeding each live agent
the recorded command at every step in place of a policy's action, and returns the full
:class:`.record.EpisodeRecord` (the same recorder as :func:`.record.run_episode`), from which the metrics, verdicts,
score and thumbnail follow.  The env is built with the result's observation and action modes; the commands must be
ones that action mode can give (in the paper's mode one of its five rudder angles exactly, otherwise a finite angle
within the rudder limit), one per live agent, NaN for every agent that has finished, and the episode must end
exactly at the last recorded step.  Anything else is a :class:`ReplayError` naming the step.

Cost: the simulator without the policy, about what the env takes in an evaluation (the public-v2 suite, 121
episodes, is a few CPU seconds per result).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..envs.parallel import ACTION_PAPER, PAPER_RUDDER_DEG, MarineTrafficEnv
from .compact import CompactEpisode, commands_valid

MAX_RUDDER_RAD = math.radians(35.0)
_PAPER_RUDDER_RAD = frozenset(math.radians(d) for d in PAPER_RUDDER_DEG)


class ReplayError(ValueError):
    """Recorded commands that the simulator cannot follow as recorded."""


class _CommandEnv(MarineTrafficEnv):
    """The env steered by recorded rudder commands (radians, already in the env's range) instead of actions."""

    def rudder_command_rad(self, action) -> float:
        return float(action)


def _policy_info(policy: dict) -> SimpleNamespace:
    """What a record's metadata needs of the policy that played it (the result's declaration)."""
    return SimpleNamespace(name=policy["name"], version=str(policy["version"]), privileged=bool(policy["privileged"]),
                           observation=policy["observation"], action=policy["action"])


def replay(scenario, episode: CompactEpisode, policy: dict):
    """The record of ``episode`` replayed on ``scenario`` (a loaded library scenario); ``policy`` is the result's
    policy block (name, version, privileged, observation, action)."""
    from .record import _Recorder

    commands = episode.commands_rad
    problem = commands_valid(commands, MAX_RUDDER_RAD)
    if problem:
        raise ReplayError(problem)
    if policy["action"] == ACTION_PAPER:
        live = commands[~np.isnan(commands)]
        if not all(float(c) in _PAPER_RUDDER_RAD for c in np.unique(live)):
            raise ReplayError("a rudder command that is none of the paper action mode's five angles")
    try:
        env = _CommandEnv(scenario, observation=policy["observation"], action=policy["action"])
    except ValueError as exc:
        raise ReplayError(f"the env cannot be built with the result's modes ({exc})") from None
    env.reset(seed=int(episode.seed))
    if list(env.possible_agents) != list(episode.agents):
        raise ReplayError(f"agents {list(episode.agents)} but the scenario has {env.possible_agents}")
    index = {a: k for k, a in enumerate(episode.agents)}
    recorder = _Recorder(env)
    for step in range(episode.steps):
        if not env.agents:
            raise ReplayError(f"the episode ends after step {step}, the record goes on to step {episode.steps}")
        live = list(env.agents)
        row = commands[step]
        given = {a for a in episode.agents if not math.isnan(row[index[a]])}
        if given != set(live):
            raise ReplayError(f"step {step}: commands for {sorted(given)} but the live agents are {sorted(live)}")
        step_commands = {a: float(row[index[a]]) for a in live}
        _, rewards, _, _, infos = env.step(step_commands)
        recorder.step(live, step_commands, rewards, infos)
    if env.agents:
        raise ReplayError(f"the episode has not ended after the {episode.steps} recorded steps")
    return recorder.record(_policy_info(policy), int(episode.seed))
