"""The Q-network (a plain ``nn.Module`` MLP, Table 1: 128-128 tanh) and a numpy mirror of it for acting.

Initialisation ``"tf-agents"`` follows TF-Agents' ``QNetwork`` (the library the paper's TensorFlow set-up implies):
hidden kernels VarianceScaling(scale=2, mode=fan_in, truncated normal), zero hidden biases, output kernel uniform in
[-0.03, 0.03] and output bias -0.2.  ``"torch"`` keeps torch's default ``nn.Linear`` initialisation.

With ``input_scale`` (our deviation ``scale_observations``, not the paper's) the network first multiplies each
observation value by a fixed factor (:data:`OBSERVATION_SCALES`: about 1 / its typical range), so that distances
of up to 18 L do not saturate the tanh units from the first update on.  The factors are a non-trainable buffer,
saved with the weights, so a policy still takes the env's raw observations.

Acting needs one forward pass of a 7-128-128-5 MLP for one row.  That is the one hand-written piece kept, because
it pays: :class:`NumpyMirror` computes a greedy action in 8.5 us of CPU time against 31 us for a torch forward pass
(under ``torch.no_grad`` or ``inference_mode`` alike), batch 1, tanh, torch 2.13 on one thread, best of three runs
on this 2-core machine at load average 2.7 (``python benchmarks/train_dqn.py`` prints the comparison again).
The shipped policies use the mirror in float64 (see :class:`NumpyMirror`): 23.1 us against 13.7 us in float32
and 60.4 us for torch, measured by that script at load average 0.9.
Greedy evaluation of ``dqn-paper-static`` on 20 held-out seeds of paper-static-v1 runs 18 700 env steps per CPU
second with the mirror and 11 000 with torch acting (same outcomes; one process, load average 2.9).  The float32
mirror holds numpy *views* of the torch parameters (``Tensor.numpy()`` shares memory, and ``torch.optim.Adam`` updates
parameters in place), so it always computes with the current weights: no copy and no resync after a gradient step.
"""

from __future__ import annotations

import math

import numpy as np

from marinetraffic.extras import require

torch = require("torch", "the DQN baseline")
nn = torch.nn

# TruncatedNormal(stddev) in TF cuts at 2 stddev; the variance-scaling stddev is divided by the std of a standard
# normal truncated to [-2, 2] so that the truncated draw has the intended variance.
_TRUNCATED_STD = 0.87962566103423978


OBSERVATION_SCALES = {
    "d_c": 1 / 5.0,  # cross-track error, L
    "chi_e": 1 / math.pi,  # course error, rad
    "d_wp": 1 / 18.0,  # distance to the waypoint, L (the paper's farthest destination)
    "r": 1 / 0.5,  # yaw rate, U/L (a hard-over KCS turns at about 0.5)
    "d_obs": 1 / 18.0,  # distance to the obstacle, L
    "psi_obs": 1 / math.pi,  # bearing of the obstacle, rad
    "S_obs": 1.0,  # obstacle size, L
    "v_x": 1 / 2.0,  # obstacle velocity, U
    "v_y": 1 / 2.0,
}


def input_scale_for(names) -> list[float]:
    missing = [n for n in names if n not in OBSERVATION_SCALES]
    if missing:
        raise ValueError(f"no observation scale for {missing}")
    return [OBSERVATION_SCALES[n] for n in names]


class QNetwork(nn.Module):
    def __init__(self, obs_size: int, n_actions: int, hidden=(128, 128), activation: str = "tanh",
                 init: str = "tf-agents", input_scale=None):
        super().__init__()
        if input_scale is not None:
            scale = torch.as_tensor(input_scale, dtype=torch.float32).reshape(-1)
            if scale.numel() != obs_size:
                raise ValueError(f"input_scale has {scale.numel()} values for {obs_size} inputs")
            self.register_buffer("input_scale", scale)
        else:
            self.input_scale = None
        sizes = [int(obs_size), *map(int, hidden), int(n_actions)]
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:]))
        self.activation = activation
        self._act = torch.tanh if activation == "tanh" else torch.relu
        if init == "tf-agents":
            with torch.no_grad():
                for layer in self.layers[:-1]:
                    std = math.sqrt(2.0 / layer.in_features) / _TRUNCATED_STD
                    nn.init.trunc_normal_(layer.weight, std=std, a=-2 * std, b=2 * std)
                    layer.bias.zero_()
                nn.init.uniform_(self.layers[-1].weight, -0.03, 0.03)
                self.layers[-1].bias.fill_(-0.2)
        elif init != "torch":
            raise ValueError(f"unknown init {init!r}")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.input_scale is not None:
            x = x * self.input_scale
        *hidden, output = self.layers  # not self.layers[:-1]: slicing a ModuleList builds a new ModuleList per call
        for layer in hidden:
            x = self._act(layer(x))
        return output(x)


class NumpyMirror:
    """Greedy Q-values from a :class:`QNetwork`'s parameters with numpy.

    ``float32`` (training's acting) shares the torch storage.  ``float64`` (the shipped policies) copies the
    parameters once: float32 sums are exact only to about 1e-7 of the Q-values, and two actions' values do come that
    close (0.95e-6 apart in one board episode), so the order in which a BLAS build adds them picks the action.  A
    library upgrade then changed a recorded episode; in float64 such a tie needs values 1e-15 apart.
    """

    def __init__(self, net: QNetwork, dtype=np.float32):
        self._dtype = np.dtype(dtype)
        self._weights = [layer.weight.detach().numpy().T.astype(self._dtype, copy=False)  # (in, out) views in float32
                         for layer in net.layers]
        self._biases = [layer.bias.detach().numpy().astype(self._dtype, copy=False) for layer in net.layers]
        self._tanh = net.activation == "tanh"
        self._scale = None if net.input_scale is None else net.input_scale.numpy().astype(self._dtype, copy=False)

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=self._dtype)
        if self._scale is not None:
            x = x * self._scale
        last = len(self._weights) - 1
        for i, (w, b) in enumerate(zip(self._weights, self._biases)):
            x = x @ w
            x += b
            if i < last:
                if self._tanh:
                    np.tanh(x, out=x)
                else:
                    np.maximum(x, 0.0, out=x)
        return x

    def greedy(self, obs: np.ndarray) -> np.ndarray:
        """Argmax actions for a (batch, obs) array (lowest index on ties)."""
        return np.argmax(self.q_values(obs), axis=-1)
