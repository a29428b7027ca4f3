"""Black death: agents that finish stay in the episode, for tools that need a fixed set of agents (SuperSuit).

The parallel env follows PettingZoo: an agent ship that arrives, collides, grounds or runs out of time leaves
``agents`` after the step that ended it.  Vectorising wrappers such as SuperSuit's
``pettingzoo_env_to_vec_env_v1`` (one vector slot per agent, shared-parameter PPO) need every agent at every step.
:func:`black_death` (``marinetraffic.black_death(env)``) keeps the agents of the reset until the whole episode is
over:

- a finished agent receives an observation of zeros (clipped into its Box, so it is always in the space), reward
  0, ``terminated = truncated = False`` and the info ``{"black_death": True}``; its actions are ignored (a no-op:
  the ship is out of the world);
- the step that ends the last live agent ends the episode for everyone: every agent then reports how it really
  ended (``terminated`` or ``truncated`` as the env said at its own last step), and ``agents`` becomes empty;
- observations, rewards and infos of live agents are the env's own, unchanged (the step where an agent finishes
  carries its real ending in its info, as without the wrapper).

This is SuperSuit's ``black_death_v3`` contract, with the episode's end decided by "no live agent left" (in
SuperSuit 3.11 the wrapper ends an episode only when an agent is both terminated and truncated, so with this env its
vector env steps past the end).  Usage::

    import supersuit as ss, marinetraffic
    env = marinetraffic.black_death(marinetraffic.parallel_env("multi-crossing-v1"))
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), 4, num_cpus=1, base_class="gymnasium")
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

INFO_KEY = "black_death"
"""The info key of a finished agent's steps: ``infos[agent]["black_death"] is True`` (a mask for learners)."""


class BlackDeath(BaseParallelWrapper):
    """A parallel env whose agents stay until the episode is over (see the module)."""

    def __init__(self, env):
        super().__init__(env)
        self._zeros: dict[str, np.ndarray] = {}
        for agent in env.possible_agents:
            space = env.observation_space(agent)
            if not isinstance(space, gymnasium.spaces.Box):
                raise TypeError(f"black death needs Box observations; agent '{agent}' has {space}")
            # zeros where the box allows them, else its nearest bound: the placeholder is always a valid observation
            self._zeros[agent] = np.clip(np.zeros(space.shape, dtype=space.dtype), space.low, space.high)
        self.agents: list[str] = []
        self._ended: dict[str, tuple[bool, bool]] = {}  # agent -> (terminated, truncated) at its own last step

    def reset(self, seed: int | None = None, options: dict | None = None):
        observations, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.agents)
        self._ended = {}
        return observations, infos

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("the episode is over (every agent has finished): call reset() before step()")
        live = list(self.env.agents)
        observations, rewards, terminations, truncations, infos = self.env.step({a: actions[a] for a in live if a in actions})
        for agent in live:
            if terminations.get(agent) or truncations.get(agent):
                self._ended[agent] = (bool(terminations.get(agent)), bool(truncations.get(agent)))
        over = not self.env.agents
        obs_out, rew_out, term_out, trunc_out, info_out = {}, {}, {}, {}, {}
        for agent in self.agents:
            if agent in live:
                obs_out[agent] = observations[agent]
                rew_out[agent] = rewards[agent]
                info_out[agent] = infos[agent]
            else:
                obs_out[agent] = self._zeros[agent].copy()
                rew_out[agent] = 0.0
                info_out[agent] = {INFO_KEY: True}
            term, trunc = self._ended.get(agent, (False, False)) if over else (False, False)
            term_out[agent], trunc_out[agent] = term, trunc
        if over:
            self.agents = []
        return obs_out, rew_out, term_out, trunc_out, info_out


def black_death(env) -> BlackDeath:
    """``env`` (a PettingZoo parallel env, e.g. :func:`marinetraffic.parallel_env`) with black-death handling."""
    return BlackDeath(env)
