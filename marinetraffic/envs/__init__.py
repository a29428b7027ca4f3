"""Environments: the PettingZoo parallel env over any scenario, the single-ship Gymnasium wrapper, the batched env
for training at scale (:mod:`.vector`), and black-death handling for tools that need every agent at every step
(:mod:`.black_death`)."""

from .black_death import BlackDeath, black_death
from .observations import OBSERVATION_MODES
from .parallel import ACTION_MODES, PAPER_RUDDER_DEG, MarineTrafficEnv, env, parallel_env
from .single import SingleShipEnv
from .vector import MarineTrafficVectorEnv, SteppedVectorEnv, make_vector_env

__all__ = ["ACTION_MODES", "BlackDeath", "OBSERVATION_MODES", "PAPER_RUDDER_DEG", "MarineTrafficEnv", "SingleShipEnv",
           "MarineTrafficVectorEnv", "SteppedVectorEnv", "black_death", "env", "make_vector_env", "parallel_env"]
