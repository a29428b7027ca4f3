"""The Policy protocol and the registry that finds policies by name.

A policy steers the live agent ships of a :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`:

>>> policy = load_policy("los-pid")
>>> policy.reset(seed=0)
>>> actions = policy.act(observations, infos)   # dicts keyed by the live agents

It declares its ``name`` and ``version``, the ``observation`` and ``action`` modes it needs (the env is built with
them), and whether it is ``privileged``: reads ``infos[agent]["nav"]`` (ground truth the paper's agent does not
see) rather than only its observation.  Leaderboard results carry all four.  A policy that senses more than its
observation mode's defaults also declares ``observation_options`` (optional; absent or empty: none), a dict of env
options from :data:`OBSERVATION_OPTIONS`, which change only what the agents observe, never the physics, rewards or
endings: e.g. ``{"rays": 16}`` for range rays to land.  :func:`env_modes` is what every runner builds the env with,
and results carry the options beside the modes.

Policies are found by name through the ``marinetraffic.policies`` entry-point group (so the package never imports
the top-level ``baselines/`` folder by path), or given as ``module:factory`` for a user's own; a factory is called
with keyword options and returns a Policy.  A per-ship policy (one observation -> one action) is wrapped once,
generically, by :class:`PerShip`.
"""

from __future__ import annotations

import importlib
from importlib import metadata
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

ENTRY_POINT_GROUP = "marinetraffic.policies"


@runtime_checkable
class Policy(Protocol):
    name: str
    version: str
    observation: str
    action: str
    privileged: bool

    def reset(self, seed: int | None = None) -> None: ...

    def act(self, observations: dict[str, Any], infos: dict[str, dict]) -> dict[str, Any]: ...


class PolicyError(ValueError):
    """A policy could not be found, loaded or does not follow the protocol."""


OBSERVATION_OPTIONS = ("neighbours", "risk_form", "rays", "ray_range_L", "apparent_wind")
"""The env options (:class:`~marinetraffic.envs.parallel.MarineTrafficEnv`) a policy may declare in
``observation_options``: they change only the observations (how many neighbours, the CR form, range rays, the
apparent wind), so an episode's commands replay the same whatever they are."""


def unknown_observation_options(options) -> list[str]:
    """The names in ``options`` (a dict's keys) that are not :data:`OBSERVATION_OPTIONS`, sorted."""
    return sorted(str(k) for k in options if k not in OBSERVATION_OPTIONS)


def observation_options(policy) -> dict:
    """The policy's declared ``observation_options`` (a new dict; empty when it declares none), refused with a
    :class:`PolicyError` when they name an option that is not an observation option."""
    options = getattr(policy, "observation_options", None) or {}
    if not isinstance(options, dict):
        raise PolicyError(f"policy {getattr(policy, 'name', '?')!r}: observation_options must be a dict, got "
                          f"{type(options).__name__}")
    unknown = unknown_observation_options(options)
    if unknown:
        raise PolicyError(f"policy {getattr(policy, 'name', '?')!r} declares observation options {unknown}, which "
                          f"are not observation options (those are {', '.join(OBSERVATION_OPTIONS)})")
    return dict(options)


def env_modes(policy) -> dict:
    """The env keyword options a policy is played with: its observation and action modes and its observation
    options."""
    return {"observation": policy.observation, "action": policy.action, **observation_options(policy)}


class PerShip:
    """Wrap a per-ship decision function into a :class:`Policy`.

    ``decide(agent, observation, info, state) -> (action, state)`` is called once per live agent; ``state`` is that
    agent's own memory (None at the start of an episode), so that one object can steer any number of ships.
    """

    def __init__(self, decide: Callable, *, name: str, version: str, observation: str, action: str,
                 privileged: bool):
        self._decide = decide
        self.name, self.version = name, version
        self.observation, self.action, self.privileged = observation, action, privileged
        self._state: dict[str, Any] = {}
        self.rng = np.random.default_rng()

    def reset(self, seed: int | None = None) -> None:
        self._state = {}
        self.rng = np.random.default_rng(seed)

    def act(self, observations, infos):
        actions = {}
        for agent in sorted(observations):  # a fixed order, so that a shared rng gives the same draws
            action, self._state[agent] = self._decide(agent, observations[agent], infos.get(agent, {}),
                                                      self._state.get(agent))
            actions[agent] = action
        return actions


def random_policy(*, action: str = "paper", observation: str = "paper") -> PerShip:
    """Uniformly random rudder commands from the paper's five (or a uniform continuous rudder): the floor."""
    # (The leaderboard's policy card shows the docstring.)  In the action modes of issue 11 the actions are uniform
    # over their spaces: Discrete(15), or Box(-1, 1) of one or two values.
    from .envs.parallel import (ACTION_CONTINUOUS_NORMALISED, ACTION_RUDDER_SPEED, ACTION_RUDDER_SPEED_DISCRETE,
                                DISCRETE_SPEEDS, PAPER_RUDDER_DEG)

    policy: PerShip

    def decide(agent, observation_, info, state):
        if action == "paper":
            return int(policy.rng.integers(len(PAPER_RUDDER_DEG))), None
        if action == ACTION_RUDDER_SPEED_DISCRETE:
            return int(policy.rng.integers(len(PAPER_RUDDER_DEG) * len(DISCRETE_SPEEDS))), None
        if action in (ACTION_CONTINUOUS_NORMALISED, ACTION_RUDDER_SPEED):
            size = 2 if action == ACTION_RUDDER_SPEED else 1
            return policy.rng.uniform(-1.0, 1.0, size).astype(np.float32), None
        return np.array([policy.rng.uniform(-35.0, 35.0)], dtype=np.float32), None  # ACTION_CONTINUOUS

    policy = PerShip(decide, name="random", version="1", observation=observation, action=action,
                     privileged=False)
    return policy


def hold_rudder_policy(*, rudder_deg: float = 0.0) -> PerShip:
    """Keep the rudder at a fixed angle (0: sail straight on): a sanity baseline."""

    def decide(agent, observation_, info, state):
        return np.array([rudder_deg], dtype=np.float32), None

    return PerShip(decide, name="hold-rudder", version="1", observation="paper", action="continuous",
                   privileged=False)


def available() -> dict[str, str]:
    """Registered policy names and their ``module:factory`` targets."""
    return {ep.name: ep.value for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def _import_factory(target: str) -> Callable:
    module_name, _, attr = target.partition(":")
    if not module_name or not attr:
        raise PolicyError(f"expected 'module:factory', got {target!r}")
    from .extras import MissingExtra

    try:
        module = importlib.import_module(module_name)
    except MissingExtra as exc:  # already one line naming the extra to install
        raise PolicyError(f"policy {target!r}: {exc}") from None
    except ImportError as exc:
        raise PolicyError(f"cannot import module {module_name!r} for policy {target!r}: {exc}") from exc
    factory = module
    for part in attr.split("."):
        factory = getattr(factory, part, None)
        if factory is None:
            raise PolicyError(f"module {module_name!r} has no attribute {attr!r}")
    if not callable(factory):
        raise PolicyError(f"{target!r} is not callable")
    return factory


def load_policy(spec: str, **options) -> Policy:
    """A policy by registered name (``los-pid``) or ``module:factory``, built with keyword ``options``."""
    from .names import unknown_name

    names = available()
    if spec in names:
        factory = _import_factory(names[spec])
    elif ":" in spec:
        factory = _import_factory(spec)
    else:
        raise PolicyError(unknown_name("policy", spec, names) + "; or give module:factory")
    try:
        policy = factory(**options)
    except TypeError as exc:
        if not options or "argument" not in str(exc):
            raise
        raise PolicyError(f"policy {spec!r}: {_options_text(factory, options, exc)}") from None
    except PolicyError:
        raise
    except (ValueError, FileNotFoundError) as exc:
        # A factory's own refusal of what it was given (e.g. the DQN's CheckpointError for a bad checkpoint file):
        # its reason, as the PolicyError that evaluate and run report without a traceback.
        raise PolicyError(f"policy {spec!r}: {exc}") from exc
    missing = [a for a in ("name", "version", "observation", "action", "privileged", "reset", "act")
               if not hasattr(policy, a)]
    if missing:
        raise PolicyError(f"{spec!r} returned {type(policy).__name__}, which lacks {missing} of the Policy protocol")
    observation_options(policy)  # refused here, before any episode, when it names an option that is not one
    return policy



def _options_text(factory: Callable, options: dict, error: TypeError) -> str:
    """Which of ``options`` the factory refuses, with the names it takes and a "did you mean" when its signature
    lists them; else the factory's own TypeError."""
    import inspect

    from .names import did_you_mean

    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        params = {}
    accepted = [n for n, p in params.items() if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if not params or any(p.kind is p.VAR_KEYWORD for p in params.values()):
        return f"cannot be built with {sorted(options)}: {error}"
    wrong = [k for k in options if k not in accepted] or sorted(options)
    parts = []
    for key in wrong:
        hint = did_you_mean(key, accepted)
        parts.append(f"unknown option {key!r}" + (f" ({hint})" if hint else ""))
    return f"{'; '.join(parts)}; it takes: {', '.join(accepted) or 'no options'}"
