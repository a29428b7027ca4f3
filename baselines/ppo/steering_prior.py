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

The policy (:class:`..policy.PPOPolicy`) adds the same law, from the checkpoint's ``steering_prior`` entry, to its
mean. A checkpoint without that entry acts as before.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from marinetraffic.envs.observations import OWN_NAMES

FULL_RUDDER_RAD = math.radians(35.0)
"""The rudder angle of action 1: KCS's maximum, the scale of the continuous-normalised action."""
_CHI_E, _R = OWN_NAMES.index("chi_e"), OWN_NAMES.index("r")


@dataclass(frozen=True)
class SteeringPrior:
    limit: float          # the prior's largest command, in units of full rudder (0 < limit <= 1)
    kp: float = 2.0       # rudder rad per rad of course error (LOS-PID's Kp)
    kd_nd: float = 2.0    # rudder rad per unit of the nondimensional yaw rate r' = r L / U (LOS-PID's Kd')

    def __post_init__(self):
        values = (self.limit, self.kp, self.kd_nd)
        if not all(type(v) in (int, float) and math.isfinite(v) for v in values):
            raise ValueError("the steering prior's limit, kp and kd_nd must be finite numbers")
        if not 0.0 < self.limit <= 1.0 or self.kp < 0.0 or self.kd_nd < 0.0:
            raise ValueError(f"the steering prior needs 0 < limit <= 1 and gains >= 0, got limit {self.limit}, "
                             f"kp {self.kp}, kd_nd {self.kd_nd}")

    def rudder(self, obs: np.ndarray) -> np.ndarray:
        """(n,) the prior's rudder command for (n, >= 7) observations (own columns first, raw, not normalised)."""
        obs = np.asarray(obs, dtype=np.float64)
        law = -(self.kp * obs[:, _CHI_E] + self.kd_nd * obs[:, _R]) / FULL_RUDDER_RAD
        return np.clip(law, -self.limit, self.limit)

    def apply(self, actions: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """(n, action_size) float64 env actions: ``actions`` with the prior added to the rudder (column 0), all
        clipped to [-1, 1]."""
        out = np.array(actions, dtype=np.float64)
        out[:, 0] += self.rudder(obs)
        return np.clip(out, -1.0, 1.0)

    @property
    def mean_bound(self) -> float:
        """The Gaussian mean's free range: +-(1 + limit), enough to cancel the prior anywhere."""
        return 1.0 + self.limit

    def to_dict(self) -> dict:
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data) -> "SteeringPrior":
        """The prior a checkpoint stores; ValueError (with the reason) for anything else."""
        if not isinstance(data, dict) or set(data) != {"limit", "kp", "kd_nd"}:
            raise ValueError("steering_prior must be a dict of limit, kp and kd_nd")
        return cls(**data)
