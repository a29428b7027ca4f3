"""A uniform experience replay buffer as preallocated numpy arrays (Mnih et al. 2013; Table 1: 100 000).

A ring buffer: the oldest transitions are overwritten once it is full.  Batches are drawn uniformly *with
replacement* (as TF-Agents' ``TFUniformReplayBuffer`` samples) from a ``numpy.random.Generator`` owned by the caller.
``done`` marks terminations only (goal, collision, wandering): a time-out is a truncation and the target bootstraps
through it.
"""

from __future__ import annotations

import numpy as np

from marinetraffic.extras import require


class ReplayBuffer:
    def __init__(self, capacity: int, obs_size: int):
        self.capacity = int(capacity)
        self.obs_size = int(obs_size)
        self.obs = np.zeros((self.capacity, self.obs_size), dtype=np.float32)
        self.next_obs = np.zeros((self.capacity, self.obs_size), dtype=np.float32)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.done = np.zeros(self.capacity, dtype=np.float32)
        self.pos = 0  # next slot to write
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, obs, action: int, reward: float, next_obs, done: bool) -> None:
        i = self.pos
        self.obs[i] = obs
        self.action[i] = action
        self.reward[i] = reward
        self.next_obs[i] = next_obs
        self.done[i] = done
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, rng: np.random.Generator, batch_size: int):
        """(obs, action, reward, next_obs, done) arrays of ``batch_size`` uniformly drawn transitions."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        idx = rng.integers(0, self.size, size=batch_size)
        return self.obs[idx], self.action[idx], self.reward[idx], self.next_obs[idx], self.done[idx]

    # ---- checkpointing --------------------------------------------------------------------------------------------

    def state_dict(self) -> dict:
        """The filled part as torch tensors (``torch.load(weights_only=True)`` reads tensors, not numpy arrays)."""
        torch = require("torch", "the DQN replay buffer's checkpoint")

        n = self.size
        return {"capacity": self.capacity, "obs_size": self.obs_size, "pos": self.pos, "size": n,
                "obs": torch.from_numpy(self.obs[:n].copy()), "next_obs": torch.from_numpy(self.next_obs[:n].copy()),
                "action": torch.from_numpy(self.action[:n].copy()), "reward": torch.from_numpy(self.reward[:n].copy()),
                "done": torch.from_numpy(self.done[:n].copy())}

    def load_state_dict(self, state: dict) -> None:
        if int(state["capacity"]) != self.capacity or int(state["obs_size"]) != self.obs_size:
            raise ValueError(f"replay state of capacity {state['capacity']} x {state['obs_size']} does not fit a "
                             f"buffer of {self.capacity} x {self.obs_size}")
        n = int(state["size"])
        for name in ("obs", "next_obs", "action", "reward", "done"):
            values = state[name].numpy()
            if values.shape[0] != n:
                raise ValueError(f"replay state field {name!r} has {values.shape[0]} rows, expected {n}")
            getattr(self, name)[:n] = values
        self.size = n
        self.pos = int(state["pos"])
