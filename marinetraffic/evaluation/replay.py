"""Replaying recorded commands through the simulator: an episode rebuilt from its compact evidence.

:func:`replay` plays a :class:`.compact.CompactEpisode` on its library scenario and seed, feeding each live agent
the recorded commands at every step in place of a policy's action (the rudder command, and in an action mode that
commands the propeller the rpm command, through ``World.step(agent_rudder_rad, agent_rpm)`` as the env does), and
returns the full :class:`.record.EpisodeRecord` (the same recorder as :func:`.record.run_episode`), from which the
metrics, verdicts, score and thumbnail follow.  The env is built with the result's observation and action modes and
observation options (which change only what a policy would have seen);
the commands must be ones that action mode can give: in ``paper`` one of its five rudder angles exactly, otherwise a
finite angle within the rudder limit; rpm commands exactly for the speed modes (:data:`SPEED_ACTION_MODES`), within
the range the hull's telegraph maps the speed fractions [-1, 1] to, and in ``rudder+speed-discrete`` one of the
paper's five rudder angles with one of the three rpm of its speeds exactly; one command per live agent, NaN for
every agent that has finished, and the episode must end exactly at the last recorded step.  Anything else is a
:class:`ReplayError` naming the reason (and the step where there is one).

Cost: the simulator without the policy, about what the env takes in an evaluation (the public-v2 suite, 121
episodes, is a few CPU seconds per result).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from ..envs.parallel import (ACTION_PAPER, ACTION_RUDDER_SPEED_DISCRETE, DISCRETE_SPEEDS, PAPER_RUDDER_DEG,
                             SPEED_ACTION_MODES, MarineTrafficEnv)
from ..sim import telegraph
from .compact import CompactEpisode, commands_valid, rpm_valid

MAX_RUDDER_RAD = math.radians(35.0)
_PAPER_RUDDER_RAD = frozenset(math.radians(d) for d in PAPER_RUDDER_DEG)
RPM_TOLERANCE = 1e-12
"""Relative slack of the rpm range (the env's rpm of the fractions -1 and +1 may differ from the anchors in the last
bit)."""


class ReplayError(ValueError):
    """Recorded commands that the simulator cannot follow as recorded."""


class _CommandEnv(MarineTrafficEnv):
    """The env steered by recorded commands instead of actions: each action is (rudder rad, rpm or None), already
    checked against the action mode; the act phase sets the commands the env's own act phase would have set."""

    def _act(self, live, actions) -> None:
        for a in live:
            k = self._index[a]
            self._rudder[k], rpm = actions[a]
            if rpm is not None:
                self._rpm[k] = rpm


def _policy_info(policy: dict) -> SimpleNamespace:
    """What a record's metadata needs of the policy that played it (the result's declaration)."""
    return SimpleNamespace(name=policy["name"], version=str(policy["version"]), privileged=bool(policy["privileged"]),
                           observation=policy["observation"], action=policy["action"],
                           observation_options=dict(policy.get("observation_options") or {}))


def _speed_problem(env, episode: CompactEpisode) -> str | None:
    """Why the episode's rpm commands are not ones the env's speed mode gives each agent's hull, or None."""
    for k, agent in enumerate(env.possible_agents):
        rpm = episode.rpm_command[:, k]
        rpm = rpm[~np.isnan(rpm)]
        t = telegraph.for_vessel(env.world.hulls[int(env.world.agent_ids[k])])  # as the env's speed modes map
        if env.action_mode == ACTION_RUDDER_SPEED_DISCRETE:
            allowed = {60.0 * t.rps(s) for s in DISCRETE_SPEEDS}
            if not all(float(r) in allowed for r in np.unique(rpm)):
                return f"agent {agent}: an rpm command that is none of the three speeds of {env.action_mode}"
        else:
            low, high = 60.0 * t.rps(-1.0), 60.0 * t.rps(1.0)
            slack = RPM_TOLERANCE * max(abs(low), abs(high), 1.0)
            if rpm.size and (rpm.min() < low - slack or rpm.max() > high + slack):
                return (f"agent {agent}: an rpm command outside the range {low:.6g}..{high:.6g} rpm of its hull's "
                        "speed fractions -1..1")
    return None


def replay(scenario, episode: CompactEpisode, policy: dict):
    """The record of ``episode`` replayed on ``scenario`` (a loaded library scenario); ``policy`` is the result's
    policy block (name, version, privileged, observation, action)."""
    from .record import _Recorder

    commands = episode.commands_rad
    problem = commands_valid(commands, MAX_RUDDER_RAD)
    if problem:
        raise ReplayError(problem)
    speed_mode = policy["action"] in SPEED_ACTION_MODES
    if speed_mode != (episode.rpm_command is not None):
        raise ReplayError(f"the action mode {policy['action']} "
                          + ("commands the propeller, the records hold no rpm commands" if speed_mode
                             else "commands no propeller, the records hold rpm commands"))
    if speed_mode:
        problem = rpm_valid(episode.rpm_command, commands)
        if problem:
            raise ReplayError(problem)
    if policy["action"] in (ACTION_PAPER, ACTION_RUDDER_SPEED_DISCRETE):
        live = commands[~np.isnan(commands)]
        if not all(float(c) in _PAPER_RUDDER_RAD for c in np.unique(live)):
            raise ReplayError(f"a rudder command that is none of the {policy['action']} action mode's five angles")
    try:
        env = _CommandEnv(scenario, observation=policy["observation"], action=policy["action"],
                          **dict(policy.get("observation_options") or {}))
    except (ValueError, TypeError) as exc:
        raise ReplayError(f"the env cannot be built with the result's modes ({exc})") from None
    env.reset(seed=int(episode.seed))
    if list(env.possible_agents) != list(episode.agents):
        raise ReplayError(f"agents {list(episode.agents)} but the scenario has {env.possible_agents}")
    if speed_mode:
        problem = _speed_problem(env, episode)
        if problem:
            raise ReplayError(problem)
    index = {a: k for k, a in enumerate(episode.agents)}
    rpm_rows = episode.rpm_command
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
        actions = {a: (step_commands[a], None if rpm_rows is None else float(rpm_rows[step, index[a]]))
                   for a in live}
        _, rewards, _, _, infos = env.step(actions)
        recorder.step(live, step_commands, rewards, infos)
    if env.agents:
        raise ReplayError(f"the episode has not ended after the {episode.steps} recorded steps")
    return recorder.record(_policy_info(policy), int(episode.seed))
