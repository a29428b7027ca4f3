"""The PPO actor-critic: a running observation normaliser, a Gaussian actor and a value network (separate MLPs,
as in CleanRL's ``ppo_continuous_action.py``).

The actor's mean is unbounded and its log standard deviation is a state-independent parameter; the env clips
actions to the box ([-1, 1]: the rudder as a fraction of 35 deg), and the deterministic policy is the clipped mean.
Observations are normalised by the running mean and variance of every observation seen in training (updated from
each rollout step's batch, Chan et al.'s parallel update) and clipped to +-:data:`OBS_CLIP`, the recipe of
Gymnasium's ``NormalizeObservation``; the statistics travel in the checkpoint, so the policy sees what training saw.
"""

from __future__ import annotations

import math

import numpy as np

from marinetraffic.extras import require

torch = require("torch", "the PPO baseline")
nn = torch.nn

OBS_CLIP = 10.0
EPSILON = 1e-8


class RunningMeanStd:
    """Running mean and variance of vectors of a fixed width (float64), merged batch by batch."""

    def __init__(self, width: int, count: float = 1e-4):
        self.mean = np.zeros(width, dtype=np.float64)
        self.var = np.ones(width, dtype=np.float64)
        self.count = float(count)

    def update(self, batch: np.ndarray) -> None:
        batch = np.asarray(batch, dtype=np.float64).reshape(-1, self.mean.shape[0])
        n = batch.shape[0]
        if n == 0:
            return
        b_mean, b_var = batch.mean(axis=0), batch.var(axis=0)
        delta = b_mean - self.mean
        total = self.count + n
        self.mean = self.mean + delta * n / total
        self.var = (self.var * self.count + b_var * n + delta ** 2 * self.count * n / total) / total
        self.count = total

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        out = (np.asarray(obs, dtype=np.float64) - self.mean) / np.sqrt(self.var + EPSILON)
        return np.clip(out, -OBS_CLIP, OBS_CLIP).astype(np.float32)

    def state_dict(self) -> dict:
        return {"mean": torch.from_numpy(self.mean.copy()), "var": torch.from_numpy(self.var.copy()),
                "count": float(self.count)}

    def load_state_dict(self, state: dict) -> None:
        mean = state["mean"].numpy().astype(np.float64)
        var = state["var"].numpy().astype(np.float64)
        count = float(state["count"])
        if mean.shape != self.mean.shape or var.shape != self.var.shape:
            raise ValueError(f"normaliser width {mean.shape} does not match {self.mean.shape}")
        if not (np.isfinite(mean).all() and np.isfinite(var).all() and (var >= 0).all() and count > 0
                and math.isfinite(count)):
            raise ValueError("normaliser statistics are not finite and non-negative")
        self.mean, self.var, self.count = mean, var, count


def _layer(n_in: int, n_out: int, gain: float) -> nn.Linear:
    layer = nn.Linear(n_in, n_out)
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


def _mlp(n_in: int, hidden: tuple[int, ...], n_out: int, out_gain: float) -> nn.Sequential:
    layers, width = [], n_in
    for h in hidden:
        layers += [_layer(width, h, math.sqrt(2.0)), nn.Tanh()]
        width = h
    layers.append(_layer(width, n_out, out_gain))
    return nn.Sequential(*layers)


class ActorCritic(nn.Module):
    """Gaussian actor and value critic on normalised observations (CleanRL's initialisation: orthogonal, gain
    sqrt 2 in hidden layers, 0.01 on the actor's output, 1 on the critic's)."""

    def __init__(self, obs_size: int, action_size: int, hidden: tuple[int, ...] = (64, 64),
                 initial_log_std: float = -0.5, max_log_std: float | None = None):
        super().__init__()
        # a ceiling on the exploration noise (None: none; the deterministic policy, the mean, does not use it); the
        # log std starts at or below it, so that it can still fall (a clamped parameter gets no gradient)
        self.max_log_std = None if max_log_std is None else float(max_log_std)
        if self.max_log_std is not None:
            initial_log_std = min(float(initial_log_std), self.max_log_std)
        self.obs_size, self.action_size, self.hidden = int(obs_size), int(action_size), tuple(int(h) for h in hidden)
        self.actor = _mlp(self.obs_size, self.hidden, self.action_size, 0.01)
        self.critic = _mlp(self.obs_size, self.hidden, 1, 1.0)
        self.log_std = nn.Parameter(torch.full((self.action_size,), float(initial_log_std)))

    def value(self, obs):
        return self.critic(obs).squeeze(-1)

    def distribution(self, obs):
        mean = self.actor(obs)
        log_std = self.log_std if self.max_log_std is None else self.log_std.clamp(max=self.max_log_std)
        return torch.distributions.Normal(mean, log_std.expand_as(mean).exp())

    def evaluate(self, obs, actions):
        """(log-probability of ``actions``, entropy, value, the Gaussian's mean) for a minibatch."""
        dist = self.distribution(obs)
        return dist.log_prob(actions).sum(-1), dist.entropy().sum(-1), self.value(obs), dist.mean


def mean_bound_loss(mean, bound: float = 1.0):
    """mean over the batch of sum_i max(0, |mean_i| - bound)^2: zero while the Gaussian's mean stays inside the
    action range [-bound, bound] (the env clips the command there), growing outside it.  Why: without it the mean
    of the colregs run stayed above +1 (up to +9.6) in full-rudder turns whatever the course error, where the
    clipped command no longer depends on it (the model card's circling diagnosis)."""
    return (torch.relu(mean.abs() - float(bound)) ** 2).sum(-1).mean()


def expected_shapes(obs_size: int, action_size: int, hidden: tuple[int, ...]) -> dict[str, tuple[int, ...]]:
    """The state-dict shapes of an :class:`ActorCritic`, computed without building one (checkpoint checks)."""
    shapes: dict[str, tuple[int, ...]] = {"log_std": (action_size,)}
    for head, n_out in (("actor", action_size), ("critic", 1)):
        width = obs_size
        for i, h in enumerate((*hidden, n_out)):
            shapes[f"{head}.{2 * i}.weight"] = (h, width)
            shapes[f"{head}.{2 * i}.bias"] = (h,)
            width = h
    return shapes


class NumpyActor:
    """The actor's mean in numpy (a forward pass per decision without torch's per-call overhead)."""

    def __init__(self, net: ActorCritic):
        linears = [m for m in net.actor if isinstance(m, nn.Linear)]
        self._weights = [(m.weight.detach().numpy().astype(np.float64).T, m.bias.detach().numpy().astype(np.float64))
                         for m in linears]

    def mean(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64)
        last = len(self._weights) - 1
        for i, (w, b) in enumerate(self._weights):
            x = x @ w + b
            if i < last:
                x = np.tanh(x)
        return x
