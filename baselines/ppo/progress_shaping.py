"""A potential-based progress term on the distance to the waypoint (``PPOConfig.progress_weight``, off by default).

Ng, Harada and Russell (1999): adding F(s, s') = gamma Phi(s') - Phi(s) to every step's reward, with Phi(terminal)
= 0, leaves the optimal policy of the episodic task unchanged (over an episode the terms telescope to -Phi(s_0),
whatever the policy does), while it pays each step for the progress it makes.  Here Phi(s) = -weight * d_wp, d_wp
the observation's distance to the current waypoint (own L), so F = weight * (d_wp - gamma d_wp') on a step that does
not end the episode and weight * d_wp on a step that terminates it (goal, collision, wandering).  A time-limit
truncation is not a terminal state (the trainer bootstraps it with gamma V(s_T)), so there Phi(s_T) is the final
observation's.

Why (the model card's diagnosis, measured on training-family seeds): the shipped network's deterministic policy
settles into a full-rudder circle near the start in a quarter of the paper-dynamic and encounter-dynamic episodes
(nothing in view, course error sweeping through every value) and ends them at the time limit; the paper's
r3 = -d_wp / 4 charges a state, not the step that lengthens the way, so a circle at 10 L costs each step about what
the straight course would cost for the next few steps.  F charges the step itself: a step away from the waypoint
costs weight x the distance lost.

Legs: d_wp refers to the current waypoint, so it jumps at a leg switch (to the next leg's length).  Phi is then
the potential of another waypoint, and the step's term would charge the whole next leg; such a step is paid
nothing (:data:`LEG_SWITCH_JUMP_L`: no ship moves that far in one decision step).  Within each leg the terms still
telescope, so the invariance holds leg by leg (every training family has a single leg).
"""

from __future__ import annotations

import numpy as np

from marinetraffic.envs.observations import OWN_NAMES

D_WP = OWN_NAMES.index("d_wp")
LEG_SWITCH_JUMP_L = 1.0
"""A rise of d_wp by more than this in one step is a leg switch, not motion (a decision step of 0.3 L/U moves an
own ship at most about 0.4 L)."""


def progress_term(obs_before: np.ndarray, obs_after: np.ndarray, terminated: np.ndarray, gamma: float,
                  weight: float) -> np.ndarray:
    """(n,) gamma Phi(s') - Phi(s) with Phi = -weight d_wp (module docstring) for n copies' step from ``obs_before``
    to ``obs_after`` (an ended copy's final observation); Phi(s') = 0 where ``terminated``; 0 on a leg switch."""
    before = np.asarray(obs_before, dtype=np.float64)[:, D_WP]
    after = np.asarray(obs_after, dtype=np.float64)[:, D_WP]
    terminated = np.asarray(terminated, dtype=bool)
    if not 0.0 < gamma <= 1.0:
        raise ValueError(f"gamma must be in (0, 1], got {gamma}")
    phi_after = np.where(terminated, 0.0, -float(weight) * after)
    term = float(gamma) * phi_after + float(weight) * before
    switched = ~terminated & (after - before > LEG_SWITCH_JUMP_L)
    return np.where(switched, 0.0, term)
