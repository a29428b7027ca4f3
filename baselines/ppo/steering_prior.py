"""A course-keeping prior added to the network's rudder (``PPOConfig.prior_limit``; off unless a config sets it).

Why.  The PPO networks miss the destination: they pass beside its 0.5 L circle and the episode ends "wandering".
The 12 M-step run of ``ppo-v4 --port-alteration-weight 20`` (docs/training.md) ended 45 of its 208 public-v3
agents that way. Of the 43 own-ship endings, half passed within 1.5 L of the destination (median 1.4 L), five Imazu
cases within 0.52-0.78 L. The network's rudder barely answers the course error to the waypoint near the end. In
``imazu-13-v1`` it held 0.008 of full rudder with the waypoint 9 deg off the course at 4.6 L, and reached 0.34 only
when the waypoint lay 77 deg off at 0.52 L. The PD law below, alone on the same observation, reaches the goal on
15 of 20 paper-static-v1 seeds and collides on the other 5 (it avoids nothing); none ends wandering.

What.  The rudder command the env receives is ``clip(a + p, -1, 1)``. Here ``a`` is the network's action and
``p = clip(-(kp chi_e + kd r') / 35 deg, -limit, limit)``, LOS-PID's PD law (``kp`` = ``kd`` = 2, rudder in rad
per rad) on the observed course error to the waypoint ``chi_e`` and the yaw rate ``r'``. It is written in units of
a 35 deg rudder, the continuous-normalised action's full scale for KCS. The network learns what the law does not
know, which is avoidance. The Gaussian's log-probabilities are those of the network's own action: to PPO the prior
is part of the environment. The loss on the Gaussian's mean widens its bound to 1 + ``limit``, so that the network
can cancel a saturated prior.

The gate (``gate_near`` < ``gate_far``, in L; off when both are 0, as in ``ppo-v7``).  Why.  The prior pulls
for the waypoint whatever lies between: in the two session-13 runs collisions rose (Imazu 1 -> 6 and 9; 10 of 11
land agents grounded), because the network had to cancel the pull while it avoided.  What.  The prior is scaled by
``g`` in [0, 1], read from the ``neighbours`` rows alone: for each present row, the hull clearance it will leave
``c = dcpa - size - 0.5`` (DCPA and TCPA of the row's relative position and velocity; the current range once TCPA
<= 0, so a body being passed still counts), and ``g = min over rows of clip((c - gate_near) / (gate_far -
gate_near), 0, 1)``; 1 with nothing in view.  So the prior is off while any body would pass within ``gate_near``
(the score's 1 L near-miss edge in ``ppo-v8``), whole from ``gate_far`` (its 4 L preferred passing distance): the
network steers alone through an encounter, and the prior brings the ship home once the encounter is resolved.
The rows show no land (ships, static circles and static polygons' bounding circles only; never the
rays), so land never closes the gate.

The policy (:class:`..policy.PPOPolicy`) adds the same law, from the checkpoint's ``steering_prior`` entry, to its
mean. A checkpoint without that entry acts as before.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES
from marinetraffic.gnc.risk import cpa_relative

from .shaping import OWN_HALF_LENGTH_L, neighbour_rows

FULL_RUDDER_RAD = math.radians(35.0)
"""The rudder angle of action 1: KCS's maximum, the scale of the continuous-normalised action."""
_CHI_E, _R = OWN_NAMES.index("chi_e"), OWN_NAMES.index("r")
_X, _Y, _VX, _VY, _SIZE, _PRESENT = (NEIGHBOUR_NAMES.index(c)
                                     for c in ("x_rel", "y_rel", "vx_rel", "vy_rel", "size", "present"))
_KEYS = {"limit", "kp", "kd_nd"}
_GATE_KEYS = {"gate_near", "gate_far"}
CONFIG_FIELDS = {"limit": "prior_limit", "kp": "prior_kp", "kd_nd": "prior_kd", "gate_near": "prior_gate_near",
                 "gate_far": "prior_gate_far"}
"""Each field of the prior and the ``PPOConfig`` field that sets it (``train.PPOConfig.steering_prior``)."""


@dataclass(frozen=True)
class SteeringPrior:
    limit: float          # the prior's largest command, in units of full rudder (0 < limit <= 1)
    kp: float = 2.0       # rudder rad per rad of course error (LOS-PID's Kp)
    kd_nd: float = 2.0    # rudder rad per unit of the nondimensional yaw rate r' = r L / U (LOS-PID's Kd')
    gate_near: float = 0.0  # hull clearance (L) at or below which a body's pass turns the prior off (module docstring)
    gate_far: float = 0.0   # clearance (L) from which the prior is whole; 0 and 0: no gate

    def __post_init__(self):
        values = (self.limit, self.kp, self.kd_nd, self.gate_near, self.gate_far)
        if not all(type(v) in (int, float) and math.isfinite(v) for v in values):
            raise ValueError("the steering prior's limit, kp, kd_nd, gate_near and gate_far must be finite numbers")
        if not 0.0 < self.limit <= 1.0 or self.kp < 0.0 or self.kd_nd < 0.0:
            raise ValueError(f"the steering prior needs 0 < limit <= 1 and gains >= 0, got limit {self.limit}, "
                             f"kp {self.kp}, kd_nd {self.kd_nd}")
        if self.gated and not 0.0 <= self.gate_near < self.gate_far:
            raise ValueError(f"the steering prior's gate needs 0 <= gate_near < gate_far, got {self.gate_near} "
                             f"and {self.gate_far}")

    @property
    def gated(self) -> bool:
        return (self.gate_near, self.gate_far) != (0.0, 0.0)

    def gate(self, obs: np.ndarray, columns: int | None = None) -> np.ndarray:
        """(n,) the prior's share g in [0, 1] (module docstring) for (n, 7 + 7 k + extra) ``neighbours``
        observations whose first ``columns`` values (default: all) are the own and neighbour columns; 1 without
        a gate."""
        obs = np.asarray(obs, dtype=np.float64)
        if not self.gated:
            return np.ones(obs.shape[0])
        rows = neighbour_rows(obs if columns is None else obs[:, :columns])
        dcpa, tcpa = cpa_relative(rows[:, :, [_X, _Y]], rows[:, :, [_VX, _VY]])  # in L and L/U
        closest = np.where(tcpa > 0.0, dcpa, np.hypot(rows[:, :, _X], rows[:, :, _Y]))  # passed: the current range
        clearance = closest - rows[:, :, _SIZE] - OWN_HALF_LENGTH_L
        share = np.clip((clearance - self.gate_near) / (self.gate_far - self.gate_near), 0.0, 1.0)
        share = np.where(rows[:, :, _PRESENT] > 0.5, share, 1.0)
        return share.min(axis=1, initial=1.0)

    def rudder(self, obs: np.ndarray, columns: int | None = None) -> np.ndarray:
        """(n,) the prior's rudder command for (n, >= 7) observations (own columns first, raw, not normalised);
        ``columns``: how many of them are own and neighbour columns (the gate's; default all)."""
        obs = np.asarray(obs, dtype=np.float64)
        law = -(self.kp * obs[:, _CHI_E] + self.kd_nd * obs[:, _R]) / FULL_RUDDER_RAD
        return np.clip(law, -self.limit, self.limit) * self.gate(obs, columns)

    def apply(self, actions: np.ndarray, obs: np.ndarray, columns: int | None = None) -> np.ndarray:
        """(n, action_size) float64 env actions: ``actions`` with the prior added to the rudder (column 0), all
        clipped to [-1, 1]."""
        out = np.array(actions, dtype=np.float64)
        out[:, 0] += self.rudder(obs, columns)
        return np.clip(out, -1.0, 1.0)

    @property
    def mean_bound(self) -> float:
        """The Gaussian mean's free range: +-(1 + limit), enough to cancel the prior anywhere."""
        return 1.0 + self.limit

    def to_dict(self) -> dict:
        """The checkpoint's entry; the gate's two keys only when gated (so ungated checkpoints and their versions
        stay as they were)."""
        return {k: float(v) for k, v in asdict(self).items() if self.gated or k not in _GATE_KEYS}

    @classmethod
    def from_dict(cls, data) -> "SteeringPrior":
        """The prior a checkpoint stores; ValueError (with the reason) for anything else."""
        if not isinstance(data, dict) or set(data) not in (_KEYS, _KEYS | _GATE_KEYS):
            raise ValueError("steering_prior must be a dict of limit, kp and kd_nd (and gate_near and gate_far)")
        prior = cls(**data)
        if set(data) == _KEYS | _GATE_KEYS and not prior.gated:
            raise ValueError("steering_prior stores a gate of 0 and 0: an ungated prior stores no gate")
        return prior
