"""marinetraffic: a multi-agent maritime traffic benchmark.

MMG 3-DOF ship dynamics (the KRISO container ship of the seed paper, and more hulls), YAML encounter scenarios,
PettingZoo and Gymnasium environments, classical and learned baselines, and a leaderboard.

>>> import marinetraffic
>>> env = marinetraffic.parallel_env("head-on-v1")          # PettingZoo ParallelEnv
>>> import gymnasium
>>> single = gymnasium.make("marinetraffic/PaperStatic-v0")  # the paper's static training distribution

Heavy dependencies (matplotlib, torch, ray) are imported lazily; the environments (pettingzoo, gymnasium) load on
first use of :func:`parallel_env` / :func:`env`, and the Gymnasium ids are registered on import when Gymnasium is
installed, so that ``gymnasium.make`` finds them.
"""

from __future__ import annotations

import importlib.util

__version__ = "0.1.0"


def _numba_cache_dir() -> None:
    """numba's cache for this package: keyed per kernel module, with a notice when it is cold (:mod:`._jitcache`)."""
    from . import _jitcache

    _jitcache.configure()


_numba_cache_dir()

__all__ = ["__version__", "black_death", "env", "parallel_env"]

PAPER_STATIC_SCENARIO = "paper-static-v1"
"""The scenario id of the paper's static-obstacle training distribution (``marinetraffic/PaperStatic-v0``)."""
PAPER_DYNAMIC_SCENARIO = "paper-dynamic-v1"
"""The scenario id of the paper's dynamic-obstacle training distribution (``marinetraffic/PaperDynamic-v0``)."""


def parallel_env(scenario, **kwargs):
    """The PettingZoo parallel environment of a scenario id or YAML file; see
    :class:`marinetraffic.envs.parallel.MarineTrafficEnv` for the options."""
    from .envs.parallel import parallel_env as make

    return make(scenario, **kwargs)


def env(scenario, **kwargs):
    """The same environment as a PettingZoo AEC env."""
    from .envs.parallel import env as make

    return make(scenario, **kwargs)


def black_death(parallel):
    """A parallel env whose finished agents stay until the episode ends (zero observations, no-op actions), for
    SuperSuit's vector envs: :mod:`marinetraffic.envs.black_death`."""
    from .envs.black_death import black_death as wrap

    return wrap(parallel)


def _register_gymnasium() -> None:
    # Gymnasium has no plugin discovery any more, so ids must be registered on import, the way highway-env does
    # (:mod:`.gym_ids`: one id per single-agent library scenario, read from a small cache file).
    if importlib.util.find_spec("gymnasium") is None or importlib.util.find_spec("pettingzoo") is None:
        return
    from . import gym_ids

    gym_ids.register_all()


_register_gymnasium()
