"""Stable-Baselines3 ``VecEnv`` over the batched env (:mod:`.vector`): SB3's algorithms step N copies in one
compiled call instead of N Python envs.

>>> from marinetraffic.envs.sb3 import sb3_vec_env                        # doctest: +SKIP
>>> from stable_baselines3 import PPO
>>> venv = sb3_vec_env("paper-static-v1", num_envs=64, pool_size=4096)
>>> PPO("MlpPolicy", venv).learn(100_000)

SB3's conventions, from the batched env's same-step autoreset: ``dones = terminated | truncated``; the info of a copy
whose episode ended has ``terminal_observation`` (its last observation), ``TimeLimit.truncated`` (truncated and not
terminated, for SB3's bootstrapping), ``episode_seed`` (the seed of the episode that ended, which the standard env
replays), ``end`` (its ending, a name of :data:`marinetraffic.envs.rewards.ENDINGS`) and ``episode``
(``{"r": return, "l": length}``, what SB3's Monitor would add); other copies' infos are empty.  ``seed(s)`` before
``reset()`` gives copy i the seed s + i (SB3's rule, and the batched env's).

stable-baselines3 is an optional dependency (``pip install 'marinetraffic[sb3]'``): this module imports it on first
use, with :func:`marinetraffic.extras.require`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..extras import require
from . import rewards as rw

_CLASS = None


def _adapter_class():
    """The adapter class, built on first use (it subclasses SB3's VecEnv, which needs stable-baselines3)."""
    global _CLASS
    if _CLASS is not None:
        return _CLASS
    vec_env = require("stable_baselines3.common.vec_env", "the Stable-Baselines3 VecEnv adapter")

    class MarineTrafficSB3VecEnv(vec_env.VecEnv):
        """An SB3 ``VecEnv`` over a :class:`~marinetraffic.envs.vector.MarineTrafficVectorEnv` (or any vector env of
        :func:`marinetraffic.envs.vector.make_vector_env`); module docstring for the infos."""

        def __init__(self, venv):
            self.venv = venv
            self._actions = None
            super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)

        def reset(self):
            seed = self._seeds[0]
            observations, infos = self.venv.reset(seed=seed)
            seeds = infos["episode_seed"]
            self.reset_infos = [{"episode_seed": int(s)} for s in seeds]
            self._reset_seeds()
            self._reset_options()
            return observations

        def step_async(self, actions: np.ndarray) -> None:
            self._actions = actions

        def step_wait(self):
            observations, rewards, terminated, truncated, infos = self.venv.step(self._actions)
            dones = terminated | truncated
            out: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
            if dones.any():
                final_obs = infos["final_obs"]
                final = infos["final_info"]
                for i in np.flatnonzero(dones):
                    out[i] = {"terminal_observation": final_obs[i],
                              "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                              "episode_seed": int(final["episode_seed"][i]), "end": rw.ENDINGS[int(final["end"][i])],
                              "episode": {"r": float(final["return"][i]), "l": int(final["length"][i])}}
            if "reward_terms" in infos:
                for i, terms in enumerate(infos["reward_terms"]):
                    out[i]["reward_terms"] = terms
            return observations, rewards.astype(np.float32), dones, out

        def close(self) -> None:
            self.venv.close()

        def get_attr(self, attr_name: str, indices=None) -> list[Any]:
            value = getattr(self.venv, attr_name)
            return [value for _ in self._get_indices(indices)]

        def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
            raise AttributeError(f"the batched env's copies share their settings: cannot set {attr_name!r} per copy")

        def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
            raise AttributeError(f"the batched env has no per-copy env to call {method_name!r} on")

        def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
            return [False for _ in self._get_indices(indices)]

    _CLASS = MarineTrafficSB3VecEnv
    return _CLASS


def sb3_vec_env(scenario="paper-static-v1", num_envs: int = 8, **kwargs):
    """An SB3 ``VecEnv`` of ``num_envs`` copies of ``scenario`` (keyword arguments as
    :func:`marinetraffic.envs.vector.make_vector_env`)."""
    from .vector import make_vector_env

    cls = _adapter_class()
    return cls(make_vector_env(num_envs, scenario, **kwargs))


def wrap(venv):
    """An SB3 ``VecEnv`` over an existing batched env (``gymnasium.make_vec("marinetraffic/...", num_envs=N)``)."""
    return _adapter_class()(getattr(venv, "unwrapped", venv))


def __getattr__(name: str):
    if name == "MarineTrafficSB3VecEnv":
        return _adapter_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["MarineTrafficSB3VecEnv", "sb3_vec_env", "wrap"]
