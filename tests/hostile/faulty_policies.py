"""Policies that misbehave on purpose (``faulty_policies:NAME``), for the hostile runs of ``evaluate``.

Each is a :class:`~marinetraffic.policies.PerShip` steering amidships until its fault: raising at a given step,
``sys.exit``, ``os._exit``, never returning, a NaN action, no action for an agent.  ``sleepy`` writes a marker
file (``MARINETRAFFIC_TEST_MARKER`` names its folder) when it starts deciding, then sleeps, so that a test knows
the workers are busy before it kills their parent.
"""

from __future__ import annotations

import os
import sys
import time

from marinetraffic.policies import PerShip

AMIDSHIPS = 2  # the paper's Discrete(5): index 2 is rudder amidships


def _per_ship(decide, name: str) -> PerShip:
    return PerShip(decide, name=name, version="1", observation="paper", action="paper", privileged=False)


def _counting(fault, at_step: int):
    def decide(agent, observation, info, state):
        step = 0 if state is None else state
        if step >= at_step:
            fault()
        return AMIDSHIPS, step + 1

    return decide


def raises(at_step: int = 3) -> PerShip:
    def fault():
        raise RuntimeError("the planner lost its map")

    return _per_ship(_counting(fault, at_step), "raises")


def exits(at_step: int = 2, code: int = 0) -> PerShip:
    return _per_ship(_counting(lambda: sys.exit(code), at_step), "exits")


def dies(at_step: int = 2) -> PerShip:
    return _per_ship(_counting(lambda: os._exit(0), at_step), "dies")


def hangs(at_step: int = 1) -> PerShip:
    def fault():
        while True:  # a busy loop: what the alarm must stop between bytecodes
            pass

    return _per_ship(_counting(fault, at_step), "hangs")


def nan_action(at_step: int = 1) -> PerShip:
    def decide(agent, observation, info, state):
        step = 0 if state is None else state
        return (float("nan") if step >= at_step else AMIDSHIPS), step + 1

    return _per_ship(decide, "nan-action")


class _Forgetful(PerShip):
    """Returns no action at all from its second step on (the env asks for one per live agent)."""

    def act(self, observations, infos):
        actions = super().act(observations, infos)
        self.calls = getattr(self, "calls", 0) + 1
        return {} if self.calls > 1 else actions


def forgets() -> PerShip:
    return _Forgetful(lambda agent, observation, info, state: (AMIDSHIPS, None), name="forgets", version="1",
                      observation="paper", action="paper", privileged=False)


class _FailsOnSeed(PerShip):
    def __init__(self, seed: int):
        super().__init__(lambda agent, observation, info, state: (AMIDSHIPS, None), name="fails-on-seed",
                         version="1", observation="paper", action="paper", privileged=False)
        self.bad_seed, self.seed = seed, None

    def reset(self, seed=None):
        super().reset(seed)
        self.seed = seed

    def act(self, observations, infos):
        if self.seed == self.bad_seed:
            raise KeyError("own")
        return super().act(observations, infos)


def fails_on_seed(seed: int = 3) -> PerShip:
    """Fails in the episodes of one seed only, so that the others finish."""
    return _FailsOnSeed(seed)


def sleepy(delay_s: float = 3600.0) -> PerShip:
    def decide(agent, observation, info, state):
        folder = os.environ.get("MARINETRAFFIC_TEST_MARKER")
        if folder:
            with open(os.path.join(folder, f"busy-{os.getpid()}"), "w") as handle:
                handle.write(str(os.getppid()))
        time.sleep(delay_s)
        return AMIDSHIPS, None

    return _per_ship(decide, "sleepy")
