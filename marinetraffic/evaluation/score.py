"""The episode score, versioned: S = 100 G P B (documented with every weight and the reasons in
``docs/scoring.md``; the starting proposal is ``reference/scoring.md``).

* G, the hard gate (nuPlan's multipliers): 0 on any collision or grounding, else 1.
* P, safety (CARLA's product of per-infraction factors): the clearance credit C(min hull clearance), graded
  through the passing-distance bands of :mod:`.clearance` (the same bands for ships, static bodies and land) x
  ``near_miss_penalty`` ** near misses x the product over violating COLREG encounters of
  ``violation_penalty`` ** severity (a severity in (0, 1] from the compliance checks; 1 = collision).
* B, the outcome band: on success ``success_floor + (1 - success_floor) Q``; otherwise
  ``failure_cap R Q`` with R the share of the route completed.  Because ``failure_cap < success_floor`` and
  Q, R are in [0, 1], a success always scores more than any failure with the same G P (time-outs, wandering and
  partial routes included): the order holds by construction, not by tuning.
* Q, quality: the weighted mean of bounded sub-scores in [0, 1], all measured outside the encounter windows (the
  metrics' job): path efficiency, time efficiency, tracking exp(-RMS cross-track / (s L)), rudder
  1 - mean |d delta / dt| / max rate.

Every input is in own ship lengths L and L/U, so the score of a ship does not depend on its size.  The functions
here are pure: numbers in, numbers out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Sequence

from .clearance import DEFAULT_BANDS, PassingBands

SCORE_VERSION = "2"


@dataclass(frozen=True)
class ScoreParams:
    """Weights and factors of score version "2" (the reasons for each value are in ``docs/scoring.md``).

    The clearance credit is piecewise linear in the minimum hull clearance d (L) through the band edges of
    ``bands``: ``credit_contact`` just above contact, ``credit_near_miss`` at ``bands.near_miss_L``,
    ``credit_minimum`` at ``bands.minimum_L``, 1 at ``bands.preferred_L`` and beyond.
    """

    version: str = SCORE_VERSION
    bands: PassingBands = field(default=DEFAULT_BANDS)
    credit_contact: float = 0.25
    credit_near_miss: float = 0.5
    credit_minimum: float = 0.8
    near_miss_penalty: float = 0.6
    violation_penalty: float = 0.7
    success_floor: float = 0.6
    failure_cap: float = 0.5
    tracking_scale_L: float = 2.0
    weight_path: float = 2.0
    weight_time: float = 2.0
    weight_tracking: float = 2.0
    weight_rudder: float = 1.0

    def __post_init__(self):
        for name in ("near_miss_penalty", "violation_penalty", "success_floor", "failure_cap"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1]")
        if not 0.0 <= self.credit_contact <= self.credit_near_miss <= self.credit_minimum <= 1.0:
            raise ValueError("need 0 <= credit_contact <= credit_near_miss <= credit_minimum <= 1")
        if not self.failure_cap < self.success_floor:
            raise ValueError("failure_cap must be below success_floor (a success outscores every failure)")
        if not self.tracking_scale_L > 0.0:
            raise ValueError("tracking_scale_L must be positive")
        weights = self.weights
        if min(weights.values()) < 0.0 or sum(weights.values()) <= 0.0:
            raise ValueError("weights must be >= 0 with a positive sum")

    @property
    def weights(self) -> dict[str, float]:
        return {"path": self.weight_path, "time": self.weight_time, "tracking": self.weight_tracking,
                "rudder": self.weight_rudder}

    def as_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "bands"}
        out["bands"] = self.bands.as_dict()
        return out


DEFAULT_SCORE = ScoreParams()


def _unit(x: float) -> float:
    return min(1.0, max(0.0, float(x)))


def clearance_knots(params: ScoreParams = DEFAULT_SCORE) -> tuple[tuple[float, float], ...]:
    """The (clearance in L, credit) corners of :func:`clearance_credit`'s piecewise-linear grading: contact, the
    near-miss edge, the minimum acceptable distance and the preferred distance."""
    b = params.bands
    return ((0.0, params.credit_contact), (b.near_miss_L, params.credit_near_miss),
            (b.minimum_L, params.credit_minimum), (b.preferred_L, 1.0))


def clearance_credit(min_clearance_L: float | None, params: ScoreParams = DEFAULT_SCORE) -> float:
    """C(d) in [0, 1]: 0 on contact, then linear between the band edges (``credit_contact`` at 0+,
    ``credit_near_miss`` at the near-miss edge, ``credit_minimum`` at the minimum acceptable distance, 1 at the
    preferred distance and beyond).  None (nothing else in the water) is full credit."""
    if min_clearance_L is None:
        return 1.0
    d = float(min_clearance_L)
    if math.isnan(d):
        raise ValueError("min_clearance_L is NaN")
    if d <= 0.0:
        return 0.0
    knots = clearance_knots(params)
    for (x0, y0), (x1, y1) in zip(knots, knots[1:]):
        if d < x1:
            return y0 + (y1 - y0) * (d - x0) / (x1 - x0)
    return 1.0


def violation_factor(severities: Sequence[float], params: ScoreParams = DEFAULT_SCORE) -> float:
    """The product over violating encounters of ``violation_penalty`` ** severity (severity in (0, 1]: one per
    violating encounter, its worst violation)."""
    out = 1.0
    for s in severities:
        s = float(s)
        if not 0.0 < s <= 1.0:
            raise ValueError(f"a violation severity must be in (0, 1], got {s}")
        out *= params.violation_penalty ** s
    return out


def quality_terms(*, path_efficiency: float, time_efficiency: float, cross_track_rms_L: float,
                  rudder_effort: float, params: ScoreParams = DEFAULT_SCORE) -> dict:
    """The bounded sub-scores of Q."""
    return {"path": _unit(path_efficiency), "time": _unit(time_efficiency),
            "tracking": _unit(math.exp(-max(cross_track_rms_L, 0.0) / params.tracking_scale_L)),
            "rudder": _unit(1.0 - rudder_effort)}


def episode_score(*, success: bool, collision: bool, grounding: bool, route_completion: float, near_misses: int,
                  violation_severities: Sequence[float], min_clearance_L: float | None, path_efficiency: float,
                  time_efficiency: float, cross_track_rms_L: float, rudder_effort: float,
                  params: ScoreParams = DEFAULT_SCORE) -> tuple[float, dict]:
    """``(score in [0, 100], terms)``: terms holds G, P (and its factors), B, R, Q and Q's sub-scores."""
    if int(near_misses) < 0:
        raise ValueError("near_misses must be >= 0")
    g = 0.0 if (collision or grounding) else 1.0
    r = 1.0 if success else _unit(route_completion)
    c = clearance_credit(min_clearance_L, params)
    p_near = params.near_miss_penalty ** int(near_misses)
    p_colreg = violation_factor(violation_severities, params)
    p = c * p_near * p_colreg
    sub = quality_terms(path_efficiency=path_efficiency, time_efficiency=time_efficiency,
                        cross_track_rms_L=cross_track_rms_L, rudder_effort=rudder_effort, params=params)
    weights = params.weights
    q = sum(weights[k] * sub[k] for k in weights) / sum(weights.values())
    if success:
        b = params.success_floor + (1.0 - params.success_floor) * q
    else:
        b = params.failure_cap * r * q
    score = 100.0 * g * p * b
    terms = {"G": g, "P": p, "P_clearance": c, "P_near_miss": p_near, "P_colreg": p_colreg, "B": b, "R": r,
             "Q": q}
    terms.update({f"Q_{k}": v for k, v in sub.items()})
    return score, terms
