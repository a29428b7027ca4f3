"""Single-ship Gymnasium wrapper, for Stable-Baselines3, CleanRL and any other Gymnasium tooling.

``gymnasium.make("marinetraffic/PaperStatic-v0")`` and ``"marinetraffic/PaperDynamic-v0"`` are the paper's random
training distributions (Section 3.4); every single-agent library scenario has its own id,
``gymnasium.make("marinetraffic/head-on-v1")`` (:mod:`marinetraffic.gym_ids`), and
``gymnasium.make("marinetraffic/Scenario-v0", scenario="my-scenario.yaml")`` wraps any scenario file or id with
exactly one agent ship (traffic and obstacles stay part of the world).  The episode's own time
limit comes from the scenario (truncation), so no TimeLimit wrapper is added.
"""

from __future__ import annotations

import gymnasium

from .. import PAPER_STATIC_SCENARIO
from .parallel import MarineTrafficEnv


class SingleShipEnv(gymnasium.Env):
    """A one-agent scenario as a ``gymnasium.Env``; observations, actions and rewards as in
    :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`."""

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": MarineTrafficEnv.metadata["render_fps"]}

    def __init__(self, scenario: str = PAPER_STATIC_SCENARIO, *, render_mode: str | None = None, **kwargs):
        self.parallel = MarineTrafficEnv(scenario, render_mode=render_mode, **kwargs)
        agents = self.parallel.possible_agents
        if len(agents) != 1:
            raise ValueError(f"scenario {self.parallel.scenario.id} has {len(agents)} agent ships {agents}; the "
                             "Gymnasium wrapper needs exactly one (use marinetraffic.parallel_env for several)")
        self.agent = agents[0]
        self.render_mode = render_mode
        self.observation_space = self.parallel.observation_space(self.agent)
        self.action_space = self.parallel.action_space(self.agent)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        observations, infos = self.parallel.reset(seed=seed, options=options)
        return observations[self.agent], infos[self.agent]

    def step(self, action):
        observations, rewards, terminations, truncations, infos = self.parallel.step({self.agent: action})
        a = self.agent
        return observations[a], float(rewards[a]), bool(terminations[a]), bool(truncations[a]), infos[a]

    def render(self):
        return self.parallel.render()

    def close(self):
        self.parallel.close()


def scenario_env(scenario: str | None = None, **kwargs) -> SingleShipEnv:
    """``gymnasium.make("marinetraffic/Scenario-v0", scenario=...)``: the scenario is required (an id or a YAML file);
    Gymnasium's step limit is set to the scenario's own time limit."""
    if scenario is None:
        raise ValueError('marinetraffic/Scenario-v0 needs a scenario: gymnasium.make("marinetraffic/Scenario-v0", '
                         'scenario="head-on-v1") (or a YAML file); every single-agent library scenario also has its '
                         'own id, e.g. "marinetraffic/head-on-v1"')
    return SingleShipEnv(scenario, **kwargs)

