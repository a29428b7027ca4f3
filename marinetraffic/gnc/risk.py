"""Closest point of approach and collision risk.

Implements the seed paper's Section 2.2 ("AI on the Water", eqs. 4-5) in vector form, with the conventions of
``reference/guidance_colregs.md``:

* relative position p = p_B - p_A and relative velocity v_r = v_B - v_A (B seen from A);
  TCPA = -(p . v_r) / |v_r|^2, 0 when |v_r| = 0; DCPA = |p + v_r TCPA|.  TCPA < 0 means the CPA is already
  behind (passed, or diverging).  The paper's eq. 4 is the same quantity written with the relative course chi_R,
  the range R and the relative bearing theta_T.
* collision risk, paper form (eq. 5, Mou et al. 2010): CR = exp(-DCPA - TCPA) for TCPA > 0, else 0, with DCPA in
  ship lengths L and TCPA in L/U of the *observing* ship (the paper works in its own ship's units).
* collision risk, unit-scaled form (reference, "a unit-safe form used in working code"):
  CR = exp(-DCPA/DCPA_n) exp(-max(TCPA, 0)/TCPA_n), DCPA_n = 8 L (about 1 NM for KCS), TCPA_n = 48 L/U (about
  15 min).  With TCPA clamped at 0 the CPA it refers to is "now", so for a passed target :func:`assess` feeds this
  form the current range instead of the past DCPA (a target that passed close long ago is not a risk now).
* in both forms DCPA may be reduced by the extents of the two bodies (the paper's obstacle size S_obs; for a ship,
  its bounding-circle radius by default) and clamped at 0, so that CR <= 1.  That is the default.

The paper's Section 6 runs static obstacles through the same formulas with zero velocity; nothing special is
needed here for that.  The critical obstacle (:func:`critical_obstacle`) is the visible candidate with the highest
CR; when no visible candidate has CR > 0 (everything passed or diverging, or nothing moves relative to the
observer) it is the nearest visible one (smallest range less its extent); :data:`NO_OBSTACLE` when nothing is
visible.  The environment's sensing kernel calls :func:`pair_assess` and :func:`critical_obstacle` (numba scalars),
and :func:`assess` runs the same :func:`pair_assess` over arrays, so that tests of either certify the code that runs.

Everything is SI at the interface (m, m/s, s); ship lengths and L/U appear only inside the risk formula.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

NO_OBSTACLE = -1
"""Index returned by :func:`critical_obstacle` when no candidate is visible."""

FORM_PAPER = "paper"
FORM_SCALED = "scaled"
FORMS = (FORM_PAPER, FORM_SCALED)

# Relative speeds below this (m/s) count as "no relative motion": TCPA = 0, DCPA = range.  A float test against
# exactly 0 would let 1e-300 produce TCPA of 1e300 s; 1e-9 m/s is far below any speed the world produces.
REL_SPEED_EPS_MPS = 1e-9

_jit = numba.njit(cache=True, nogil=True)


@dataclass(frozen=True)
class RiskParams:
    """How collision risk is computed.  The defaults reproduce the seed paper.

    ``form``: ``"paper"`` (eq. 5, exp(-DCPA - TCPA) for TCPA > 0) or ``"scaled"`` (unit-safe form).
    ``reduce_by_extent``: subtract the two bodies' extents from DCPA (clamped at 0) before the formula.
    ``dcpa_scale_L``, ``tcpa_scale_nd``: DCPA_n in ship lengths and TCPA_n in L/U of the observing ship (scaled form).
    """

    form: str = FORM_PAPER
    reduce_by_extent: bool = True
    dcpa_scale_L: float = 8.0
    tcpa_scale_nd: float = 48.0

    def __post_init__(self):
        if self.form not in FORMS:
            raise ValueError(f"risk form must be one of {FORMS}, got {self.form!r}")
        if not (self.dcpa_scale_L > 0 and self.tcpa_scale_nd > 0):
            raise ValueError("dcpa_scale_L and tcpa_scale_nd must be positive")


DEFAULT_RISK = RiskParams()


def _as_points(a) -> np.ndarray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr.reshape(1, 2)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"expected points of shape (N, 2), got {arr.shape}")
    return arr


@_jit
def pair_cpa(px, py, vx, vy):
    """DCPA (m) and TCPA (s) of one pair from the relative position (px, py) and velocity (vx, vy) of B seen
    from A.  The scalar primitive every CPA in the package goes through (numba; callable from other kernels)."""
    v2 = vx * vx + vy * vy
    if v2 > REL_SPEED_EPS_MPS * REL_SPEED_EPS_MPS:
        t = -(px * vx + py * vy) / v2
    else:
        t = 0.0
    return math.hypot(px + vx * t, py + vy * t), t


@_jit
def pair_risk(dcpa_m, tcpa_s, length_m, speed_mps, extent_m, scaled, reduce_by_extent, dcpa_scale_L,
              tcpa_scale_nd):
    """Collision risk of one pair in the observer's units (L, L/U); the scalar form of :func:`collision_risk`."""
    d = max(dcpa_m - extent_m, 0.0) if reduce_by_extent else dcpa_m
    d_L = d / length_m
    t_nd = tcpa_s * speed_mps / length_m
    if not scaled:
        return math.exp(-d_L - t_nd) if t_nd > 0.0 else 0.0
    return math.exp(-d_L / dcpa_scale_L) * math.exp(-max(t_nd, 0.0) / tcpa_scale_nd)


@_jit
def pair_assess(px, py, vx, vy, length_m, speed_mps, extent_m, scaled, reduce_by_extent, dcpa_scale_L,
                tcpa_scale_nd):
    """DCPA (m), TCPA (s), range (m) and CR of one pair from the relative position and velocity of B seen from A.

    Scaled form: with TCPA clamped at 0 the closest future approach of a passed target is the present range, so the
    range replaces the DCPA in the formula (module docstring)."""
    d, t = pair_cpa(px, py, vx, vy)
    r = math.hypot(px, py)
    d_for_cr = r if (scaled and t < 0.0) else d
    c = pair_risk(d_for_cr, t, length_m, speed_mps, extent_m, scaled, reduce_by_extent, dcpa_scale_L, tcpa_scale_nd)
    return d, t, r, c


@_jit
def critical_obstacle(cr, range_m, extent_m, visible):
    """Index of one observer's critical obstacle among M candidates ((M,) arrays: CR, centre range in m, the
    candidate's extent in m, whether it is visible): the visible candidate with the highest CR (ties to the lowest
    index, NaN never wins); if no visible candidate has CR > 0, the nearest visible one by surface distance
    (range - extent, ties to the lowest index); :data:`NO_OBSTACLE` when none is visible."""
    best = NO_OBSTACLE
    best_cr = 0.0
    near = NO_OBSTACLE
    near_d = math.inf
    for j in range(cr.shape[0]):
        if not visible[j]:
            continue
        if cr[j] > best_cr:
            best_cr = cr[j]
            best = j
        surface = range_m[j] - extent_m[j]
        if surface < near_d:
            near_d = surface
            near = j
    return best if best >= 0 else near


@_jit
def _cpa_flat(px, py, vx, vy, dcpa, tcpa):
    for k in range(px.shape[0]):
        dcpa[k], tcpa[k] = pair_cpa(px[k], py[k], vx[k], vy[k])


@_jit
def _risk_flat(dcpa, tcpa, length, speed, extent, scaled, reduce_by_extent, dcpa_scale_L, tcpa_scale_nd, out):
    for k in range(dcpa.shape[0]):
        out[k] = pair_risk(dcpa[k], tcpa[k], length[k], speed[k], extent[k], scaled, reduce_by_extent,
                           dcpa_scale_L, tcpa_scale_nd)


@_jit
def assess_kernel(pa, va, pb, vb, length, speed, extent_a, extent_b, scaled, reduce_by_extent, dcpa_scale_L,
                  tcpa_scale_nd, dcpa, tcpa, rng, cr):
    """DCPA, TCPA, range and CR of N observers against M candidates into the (N, M) output arrays
    (:func:`pair_assess` per pair)."""
    for i in range(pa.shape[0]):
        for j in range(pb.shape[0]):
            dcpa[i, j], tcpa[i, j], rng[i, j], cr[i, j] = pair_assess(
                pb[j, 0] - pa[i, 0], pb[j, 1] - pa[i, 1], vb[j, 0] - va[i, 0], vb[j, 1] - va[i, 1], length[i],
                speed[i], extent_a[i] + extent_b[j], scaled, reduce_by_extent, dcpa_scale_L, tcpa_scale_nd)


def _flat(*arrays):
    shaped = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in arrays])
    return shaped[0].shape, [np.ascontiguousarray(a).reshape(-1) for a in shaped]


def cpa(pos_a, vel_a, pos_b, vel_b) -> tuple[np.ndarray, np.ndarray]:
    """DCPA and TCPA of every pair (a_i, b_j) under straight-line motion.

    ``pos_a``, ``vel_a``: (N, 2) positions (m, x north / y east) and velocities over ground (m/s);
    ``pos_b``, ``vel_b``: (M, 2).  Returns ``(dcpa_m, tcpa_s)``, both (N, M).  TCPA is 0 where the relative
    velocity is zero (then DCPA is the current range); negative where the CPA has passed.
    """
    pa, va, pb, vb = _as_points(pos_a), _as_points(vel_a), _as_points(pos_b), _as_points(vel_b)
    if pa.shape != va.shape or pb.shape != vb.shape:
        raise ValueError("positions and velocities must have the same shape")
    return _cpa_relative(pb[None, :, 0] - pa[:, None, 0], pb[None, :, 1] - pa[:, None, 1],
                         vb[None, :, 0] - va[:, None, 0], vb[None, :, 1] - va[:, None, 1])


def _cpa_relative(px, py, vx, vy):
    shape, (fx, fy, fvx, fvy) = _flat(px, py, vx, vy)
    dcpa = np.empty(fx.shape[0])
    tcpa = np.empty(fx.shape[0])
    _cpa_flat(fx, fy, fvx, fvy, dcpa, tcpa)
    return dcpa.reshape(shape), tcpa.reshape(shape)


def cpa_relative(rel_pos_m, rel_vel_mps) -> tuple[np.ndarray, np.ndarray]:
    """DCPA and TCPA from relative positions and velocities of B seen from A, (..., 2) each, broadcast together
    (for example one pair over a time series); returns arrays of the broadcast shape without the last axis."""
    p = np.asarray(rel_pos_m, dtype=np.float64)
    v = np.asarray(rel_vel_mps, dtype=np.float64)
    return _cpa_relative(p[..., 0], p[..., 1], v[..., 0], v[..., 1])


def cpa_one(pos, vel, pos_b, vel_b) -> tuple[np.ndarray, np.ndarray]:
    """DCPA and TCPA of one own ship (``pos``, ``vel``: (2,)) against M targets ((M, 2) each); returns (M,) each."""
    p0 = np.asarray(pos, dtype=np.float64).reshape(2)
    v0 = np.asarray(vel, dtype=np.float64).reshape(2)
    pb, vb = _as_points(pos_b), _as_points(vel_b)
    return _cpa_relative(pb[:, 0] - p0[0], pb[:, 1] - p0[1], vb[:, 0] - v0[0], vb[:, 1] - v0[1])


def collision_risk(dcpa_m, tcpa_s, *, length_m, speed_mps, extent_m=0.0, params: RiskParams = DEFAULT_RISK):
    """Collision risk from DCPA (m) and TCPA (s), in the observing ship's units.

    ``length_m`` and ``speed_mps`` are the observer's L and design speed U (broadcast against the arrays, e.g.
    shape (N, 1) for N observers); ``extent_m`` is the combined extent of the two bodies (sum of their radii),
    subtracted from DCPA when ``params.reduce_by_extent``.  Returns CR in [0, 1], same shape as the inputs.

    This is the formula only: it uses DCPA as given.  For the scaled form on passed targets use :func:`assess`,
    which substitutes the current range (see the module docstring).
    """
    shape, (d, t, length, speed, extent) = _flat(dcpa_m, tcpa_s, length_m, speed_mps, extent_m)
    out = np.empty(d.shape[0])
    _risk_flat(d, t, length, speed, extent, params.form == FORM_SCALED, params.reduce_by_extent,
               params.dcpa_scale_L, params.tcpa_scale_nd, out)
    return out.reshape(shape)


@dataclass(frozen=True)
class Risk:
    """DCPA, TCPA, range and CR of observers against candidates (all (N, M), or (M,) for one observer)."""

    dcpa_m: np.ndarray
    tcpa_s: np.ndarray
    range_m: np.ndarray
    cr: np.ndarray


def assess(pos_a, vel_a, pos_b, vel_b, *, length_m, speed_mps, extent_a_m=0.0, extent_b_m=0.0,
           params: RiskParams = DEFAULT_RISK) -> Risk:
    """Everything the environment needs about N observers against M candidates in one call.

    ``length_m``, ``speed_mps``, ``extent_a_m``: scalars or (N,) for the observers; ``extent_b_m``: scalar or (M,).
    Static obstacles enter with zero velocity.  Pairs of a body with itself (in a ship-ship matrix) are the
    caller's to mask (``visible`` False in :func:`critical_obstacle`).
    """
    pa, va, pb, vb = _as_points(pos_a), _as_points(vel_a), _as_points(pos_b), _as_points(vel_b)
    n, m = pa.shape[0], pb.shape[0]
    per_a = [np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))
             for x in (length_m, speed_mps, extent_a_m)]
    extent_b = np.ascontiguousarray(np.broadcast_to(np.asarray(extent_b_m, dtype=np.float64), (m,)))
    dcpa, tcpa, rng, cr = (np.empty((n, m)) for _ in range(4))
    assess_kernel(np.ascontiguousarray(pa), np.ascontiguousarray(va), np.ascontiguousarray(pb),
                  np.ascontiguousarray(vb), *per_a, extent_b, params.form == FORM_SCALED,
                  params.reduce_by_extent, params.dcpa_scale_L, params.tcpa_scale_nd, dcpa, tcpa, rng, cr)
    return Risk(dcpa_m=dcpa, tcpa_s=tcpa, range_m=rng, cr=cr)


def assess_one(pos, vel, pos_b, vel_b, *, length_m, speed_mps, extent_m=0.0, extent_b_m=0.0,
               params: RiskParams = DEFAULT_RISK) -> Risk:
    """:func:`assess` for a single own ship; every array in the result has shape (M,)."""
    r = assess(np.asarray(pos, dtype=np.float64).reshape(1, 2), np.asarray(vel, dtype=np.float64).reshape(1, 2),
               pos_b, vel_b, length_m=length_m, speed_mps=speed_mps, extent_a_m=extent_m, extent_b_m=extent_b_m,
               params=params)
    return Risk(dcpa_m=r.dcpa_m[0], tcpa_s=r.tcpa_s[0], range_m=r.range_m[0], cr=r.cr[0])
