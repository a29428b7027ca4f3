"""The trained DQN as a marinetraffic Policy: greedy argmax over the Q-network of a checkpoint.

>>> from marinetraffic.policies import load_policy
>>> policy = load_policy("dqn-static")                       # a shipped checkpoint
>>> policy = load_policy("dqn", checkpoint="runs/x/policy.pt")  # any checkpoint file

For multi-ship scenarios the same network steers every agent ship; each agent's observation already describes its
own critical obstacle (chosen by collision risk, the paper's Section 6), so acting is one batched forward pass over
the stacked observations of the live agents.  The policy is deterministic (``reset`` has nothing to seed) and not
privileged: it reads only observations, never ``infos``.
"""

from __future__ import annotations

import hashlib
import json
import os

import numpy as np

from .checkpoint import behaviour_fields, load_checkpoint
from .network import NumpyMirror


class DQNPolicy:
    privileged = False

    def __init__(self, checkpoint: str | os.PathLike = "dqn-static", *, name: str | None = None):
        ckpt = load_checkpoint(checkpoint)
        self.checkpoint = ckpt
        self.path = ckpt.path
        text = str(checkpoint)
        self.name = name or (text if os.path.basename(text) == text and not text.endswith(".pt")
                             else ckpt.config.name)
        digest = hashlib.sha256()
        for key in sorted(ckpt.data["model"]):
            digest.update(ckpt.data["model"][key].numpy().tobytes())
        self.weights_sha256 = digest.hexdigest()
        # Version: the checkpoint format and a digest of the weights *and* of every other field that changes what
        # the policy does (action and observation modes, observation order, activation, ...; checkpoint.
        # behaviour_fields), so that results name the exact behaviour: two checkpoints with the same weights but,
        # say, another activation never share a version.
        behaviour = hashlib.sha256(self.weights_sha256.encode())
        behaviour.update(json.dumps(behaviour_fields(ckpt), sort_keys=True, separators=(",", ":")).encode())
        self.behaviour_sha256 = behaviour.hexdigest()
        self.version = f"{ckpt.data['format_version']}+{self.behaviour_sha256[:10]}"
        self.action = ckpt.data["action"]
        self.observation_size = ckpt.observation_size
        # Ask the env for the vector the network was trained on: "paper" alone would give 7 values wherever
        # nothing else moves, 9 otherwise.  The static model in a scene with moving ships is the paper's Section 6.
        trained = ckpt.data["observation"]
        self.observation = {7: "paper-static", 9: "paper-dynamic"}.get(self.observation_size, trained) \
            if trained == "paper" else trained
        self.observation_names = tuple(ckpt.data["observation_names"])
        self._net = ckpt.network()  # kept alive: the mirror views its parameter storage
        self._mirror = NumpyMirror(self._net, dtype=np.float64)  # float64: see NumpyMirror

    def reset(self, seed: int | None = None) -> None:
        """Greedy and memoryless: nothing to reset."""

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != self.observation_size:
            raise ValueError(f"{self.name} was trained on {self.observation_size} observation values "
                             f"{self.observation_names}, got an observation of shape {obs.shape[1:]}; use the "
                             "checkpoint that matches the scenario (dqn-static: 7 values, no moving obstacles; "
                             "dqn-dynamic: 9)")
        return self._mirror.q_values(obs)

    def act(self, observations: dict, infos: dict | None = None) -> dict:
        agents = sorted(observations)
        if not agents:
            return {}
        best = np.argmax(self.q_values(np.stack([observations[a] for a in agents])), axis=1)
        return {a: int(b) for a, b in zip(agents, best)}


def dqn_policy(*, checkpoint: str = "dqn-static") -> DQNPolicy:
    """Entry point ``dqn``: any checkpoint by shipped name or path."""
    return DQNPolicy(checkpoint)


def dqn_static() -> DQNPolicy:
    """Entry point ``dqn-static``."""
    return DQNPolicy("dqn-static")


def dqn_dynamic() -> DQNPolicy:
    """Entry point ``dqn-dynamic`` (Table 1 exactly as written, which meets the dynamic target)."""
    return DQNPolicy("dqn-dynamic")


def dqn_paper_static() -> DQNPolicy:
    """Entry point ``dqn-paper-static``: Table 1 exactly as written."""
    return DQNPolicy("dqn-paper-static")


def dqn_static_plus() -> DQNPolicy:
    """Entry point ``dqn-static-plus``: the static network with issue 13's documented deviations (its model card)."""
    return DQNPolicy("dqn-static-plus")


def dqn_dynamic_plus() -> DQNPolicy:
    """Entry point ``dqn-dynamic-plus``: the dynamic network trained on the encounter-rich distribution."""
    return DQNPolicy("dqn-dynamic-plus")
