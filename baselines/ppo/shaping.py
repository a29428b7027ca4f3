"""A training-reward term aligned with the score's clearance grading (``PPOConfig.clearance_weight``, off by default).

The score multiplies every agent ship's result by the clearance credit C(d) of its closest hull clearance d over the
episode (:func:`marinetraffic.evaluation.score.clearance_credit`: 0.25 just above contact, 0.5 at the 1 L near-miss
edge, 0.8 at the 2 L minimum, 1 from the 4 L preferred passing distance), and by 0.6 per near miss.  The env's
reward says nothing of passing distance: a pass at 0.3 L and one at 5 L earn the same.  This term charges an
episode ``weight * (1 - C(d_min))``, d_min the smallest clearance the ``neighbours`` observation showed over the
episode, so the charge grows through the same bands the score grades, steepest where the score is (the close band,
1-2 L), and is zero from 4 L.  It is paid in instalments on the steps that lower the episode's minimum
(:func:`clearance_charge`; they telescope to the episode's charge), so the step that closes in is the one charged.

Why the minimum and not a charge on every step inside 4 L (tried first, ``weight * (1 - C(d))`` each step, 20):
a per-step charge is a drain that ending the episode stops, and in a 4.5-min pilot the policy learnt to end it:
wandering rose to 68 % of the training episodes against 37 % without the term, success fell to 5 % (22 %), at the
same 0.2 M env steps (model card).  A charge on the minimum is owed once it is incurred, whatever the ending.

d is read from the observation alone (what the policy sees; no privileged state): for each present neighbour row,
centre range minus its size (a ship's half length, a circle's radius) minus the own half length (0.5 L, lengths
are in own L).  That is the judge's fallback measure "centre range minus the half lengths"; it is at most the exact
outline clearance, so the term errs towards wider passing.  The rows show no land at all (ships, static circles and
static polygons' bounding circles only), so the term never charges a pass near land.
"""

from __future__ import annotations

import numpy as np

from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES
from marinetraffic.evaluation.score import DEFAULT_SCORE, ScoreParams, clearance_knots

OWN_HALF_LENGTH_L = 0.5
_X, _Y, _SIZE, _PRESENT = (NEIGHBOUR_NAMES.index(c) for c in ("x_rel", "y_rel", "size", "present"))


def neighbour_rows(obs: np.ndarray) -> np.ndarray:
    """(n, k, 7) the neighbour rows (``NEIGHBOUR_NAMES`` columns) of (n, 7 + 7 k) ``neighbours`` observations."""
    obs = np.asarray(obs, dtype=np.float64)
    width = len(NEIGHBOUR_NAMES)
    extra = obs.shape[1] - len(OWN_NAMES) if obs.ndim == 2 else -1
    if extra <= 0 or extra % width:
        raise ValueError(f"not a neighbours observation: shape {obs.shape} (expected 7 + 7 k columns)")
    return obs[:, len(OWN_NAMES):].reshape(obs.shape[0], -1, width)


def observed_clearance_L(obs: np.ndarray) -> np.ndarray:
    """(n,) the smallest hull-clearance estimate over the present neighbours of (n, 7 + 7 k) ``neighbours``
    observations (module docstring); inf where no neighbour is present; never below 0."""
    rows = neighbour_rows(obs)
    d = np.hypot(rows[:, :, _X], rows[:, :, _Y]) - rows[:, :, _SIZE] - OWN_HALF_LENGTH_L
    d = np.where(rows[:, :, _PRESENT] > 0.5, np.maximum(d, 0.0), np.inf)
    return d.min(axis=1)


def clearance_shortfall(clearance_L: np.ndarray, params: ScoreParams = DEFAULT_SCORE) -> np.ndarray:
    """1 - C(d) elementwise, C the score's clearance credit (its own knots, ``score.clearance_knots``); 0 for inf
    (nothing in view)."""
    knots_x, knots_c = np.array(clearance_knots(params)).T
    d = np.asarray(clearance_L, dtype=np.float64)
    credit = np.interp(np.minimum(d, knots_x[-1]), knots_x, knots_c)
    return np.where(d <= 0.0, 1.0, 1.0 - credit)


def clearance_charge(previous_min_L: np.ndarray, new_min_L: np.ndarray, weight: float) -> np.ndarray:
    """(n,) the term subtracted from each copy's reward on a step that takes the episode's minimum observed
    clearance from ``previous_min_L`` to ``new_min_L`` (<= previous; inf before anything was in view):
    ``weight * ((1 - C(new)) - (1 - C(previous)))``, >= 0; summed over an episode, ``weight * (1 - C(d_min))``."""
    previous = np.asarray(previous_min_L, dtype=np.float64)
    new = np.asarray(new_min_L, dtype=np.float64)
    if np.any(new > previous):
        raise ValueError("the episode's minimum clearance cannot rise")
    return float(weight) * (clearance_shortfall(new) - clearance_shortfall(previous))
