"""The Gymnasium ids: ``marinetraffic/<scenario-id>`` for every single-agent library scenario, plus the paper's two
training distributions and ``marinetraffic/Scenario-v0`` (any scenario file or id, given as ``scenario=``).

Gymnasium reads ``name-vN`` as name and version N, so ``marinetraffic/head-on-v1`` is name ``head-on``, version 1,
in namespace ``marinetraffic``: a scenario id's own version is the env's version.  Each id's ``max_episode_steps`` is
the scenario's own time limit (the env truncates there too; Gymnasium's TimeLimit wrapper then agrees with it).
Multi-agent scenarios are PettingZoo's (:func:`marinetraffic.parallel_env`).  ``gymnasium.make_vec(id, num_envs=N)``
builds the batched env of every id (the registration's ``vector_entry_point``, :mod:`marinetraffic.envs.vector`).

Which library scenarios have one agent, and their step limits, needs the library compiled (about 2 s); the answer
is kept in the user cache (``$XDG_CACHE_HOME/marinetraffic/gym-ids-<digest>.json``) under a digest of the library's
files, so an import reads one small file unless the library changed.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

NAMESPACE = "marinetraffic"
ENTRY_POINT = "marinetraffic.envs.single:SingleShipEnv"
SCENARIO_ENTRY_POINT = "marinetraffic.envs.single:scenario_env"
VECTOR_ENTRY_POINT = "marinetraffic.envs.vector:make_vector_env"
"""What ``gymnasium.make_vec(id, num_envs=N)`` builds for every id: the batched env (:mod:`marinetraffic.envs.vector`)."""
SCENARIO_VECTOR_ENTRY_POINT = "marinetraffic.envs.vector:scenario_vector_env"
CACHE_FORMAT = 1


def _cache_folder() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "marinetraffic"


def library_digest() -> str:
    """sha256 over the library's file names and contents (and this module's format)."""
    from .resources import scenario_library

    # The library's files, found the way scenario.load finds them, without importing the scenario package (pydantic
    # models: the slow part of an import).
    root = scenario_library()
    files = sorted(p for suffix in (".yaml", ".yml") for p in root.rglob(f"*{suffix}"))
    digest = hashlib.sha256(f"gym-ids {CACHE_FORMAT}\n".encode())
    for path in files:
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def compute_single_agent_limits() -> dict[str, int]:
    """``{scenario id: max steps}`` for every library scenario with exactly one agent ship (its first evaluation
    seed's instance, or seed 0, for random ones)."""
    from .scenario import library
    from .scenario.compiled import CONTROL_AGENT

    out = {}
    for scenario in library():
        seed = (scenario.eval_seeds[0] if scenario.eval_seeds else 0) if scenario.is_random else None
        instance = scenario.sample(seed)
        if sum(1 for v in instance.vessels if v.control == CONTROL_AGENT) == 1:
            out[scenario.id] = int(instance.max_steps)
    return dict(sorted(out.items()))


def single_agent_limits() -> dict[str, int]:
    """:func:`compute_single_agent_limits`, from the user cache when the library is unchanged."""
    from .files import atomic_write_bytes

    digest = library_digest()
    path = _cache_folder() / f"gym-ids-{digest[:20]}.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("digest") == digest and isinstance(data.get("limits"), dict):
            return {str(k): int(v) for k, v in data["limits"].items()}
    except (OSError, ValueError, TypeError):
        pass
    limits = compute_single_agent_limits()
    try:
        atomic_write_bytes(path, json.dumps({"digest": digest, "limits": limits}, indent=1).encode("utf-8"))
    except OSError:  # a read-only home: recompute next time
        pass
    return limits


def register_all() -> list[str]:
    """Register every id with Gymnasium (those already registered are left alone); returns the ids."""
    import gymnasium

    from . import PAPER_DYNAMIC_SCENARIO, PAPER_STATIC_SCENARIO

    registry = gymnasium.envs.registration.registry
    ids = []

    def add(env_id: str, entry_point: str, kwargs: dict, max_steps: int | None) -> None:
        ids.append(env_id)
        if env_id not in registry:
            vector = SCENARIO_VECTOR_ENTRY_POINT if entry_point == SCENARIO_ENTRY_POINT else VECTOR_ENTRY_POINT
            gymnasium.register(id=env_id, entry_point=entry_point, vector_entry_point=vector, kwargs=kwargs,
                               max_episode_steps=max_steps)

    limits = single_agent_limits()
    add(f"{NAMESPACE}/PaperStatic-v0", ENTRY_POINT, {"scenario": PAPER_STATIC_SCENARIO},
        limits.get(PAPER_STATIC_SCENARIO))
    add(f"{NAMESPACE}/PaperDynamic-v0", ENTRY_POINT, {"scenario": PAPER_DYNAMIC_SCENARIO},
        limits.get(PAPER_DYNAMIC_SCENARIO))
    add(f"{NAMESPACE}/Scenario-v0", SCENARIO_ENTRY_POINT, {}, None)  # its limit is the scenario's: the env's own
    for scenario_id, max_steps in limits.items():
        add(f"{NAMESPACE}/{scenario_id}", ENTRY_POINT, {"scenario": scenario_id}, max_steps)
    return ids
