"""The trained PPO network as a marinetraffic Policy: the deterministic rudder (the Gaussian's mean, clipped to
[-1, 1]; with the speed fraction beside it for a network trained with ``--action rudder+speed``, which it declares
as its action mode) on the normalised ``neighbours`` observation (and the range rays, for a network trained with
``--rays``: it declares them as ``observation_options``, so every runner builds its env with them), plus the
course-keeping prior for a network trained over it (``--steering-prior``, :mod:`.steering_prior`), clipped to
[-1, 1].

>>> from marinetraffic.policies import load_policy
>>> policy = load_policy("ppo")                              # the shipped checkpoint
>>> policy = load_policy("ppo", checkpoint="runs/ppo/policy.pt")

The same network steers every agent ship (one batched forward pass over the live agents' observations); it reads
only observations, never ``infos`` (not privileged), and has no memory or randomness (``reset`` does nothing).
"""

from __future__ import annotations

import hashlib
import os

import numpy as np

from .checkpoint import load_checkpoint
from .network import NumpyActor


class PPOPolicy:
    privileged = False

    def __init__(self, checkpoint: str | os.PathLike = "ppo", *, name: str = "ppo"):
        ckpt = load_checkpoint(checkpoint)
        self.checkpoint = ckpt
        self.path = ckpt.path
        self.name = name
        digest = hashlib.sha256()
        for key in sorted(ckpt.data["model"]):
            digest.update(key.encode())
            digest.update(ckpt.data["model"][key].numpy().tobytes())
        for key in ("mean", "var"):
            digest.update(ckpt.data["obs_rms"][key].numpy().tobytes())
        digest.update(repr((ckpt.data["observation"], ckpt.data["action"], ckpt.hidden)).encode())
        if ckpt.observation_options:  # only then: the versions of networks without any stay as they were
            digest.update(repr(sorted(ckpt.observation_options.items())).encode())
        self._prior = ckpt.steering_prior
        self._neighbours_columns = ckpt.observation_size - int(ckpt.observation_options.get("rays", 0))
        if self._prior is not None:  # likewise
            digest.update(repr(sorted(self._prior.to_dict().items())).encode())
        self.behaviour_sha256 = digest.hexdigest()
        self.version = f"{ckpt.data['format_version']}+{self.behaviour_sha256[:10]}"
        self.observation = ckpt.data["observation"]
        self.action = ckpt.data["action"]
        self.observation_options = ckpt.observation_options  # the env options it was trained with (rays)
        self.observation_size = ckpt.observation_size
        self._rms = ckpt.normaliser()
        self._actor = NumpyActor(ckpt.network())

    def reset(self, seed: int | None = None) -> None:
        """Deterministic and memoryless: nothing to reset."""

    def actions(self, obs: np.ndarray) -> np.ndarray:
        """(N, action_size) commands in [-1, 1] for N observations."""
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != self.observation_size:
            raise ValueError(f"{self.name} was trained on {self.observation_size} observation values (the "
                             f"{self.observation} observation), got an observation of shape {obs.shape[1:]}")
        mean = self._actor.mean(self._rms.normalise(obs))
        if self._prior is not None:
            return self._prior.apply(mean, obs, self._neighbours_columns).astype(np.float32)
        return np.clip(mean, -1.0, 1.0).astype(np.float32)

    def act(self, observations: dict, infos: dict | None = None) -> dict:
        agents = sorted(observations)
        if not agents:
            return {}
        out = self.actions(np.stack([observations[a] for a in agents]))
        return {a: out[i] for i, a in enumerate(agents)}


def ppo_policy(*, checkpoint: str = "ppo") -> PPOPolicy:
    """Entry point ``ppo``: the shipped checkpoint, or any PPO checkpoint by path."""
    return PPOPolicy(checkpoint)
