"""The compiled COLREG pair rule (marinetraffic.gnc.colregs: classify_one / pair_code_one, numba) against the
numpy implementation it replaced (session 4's code, kept here verbatim as the oracle): bit-identical codes, doubt
flags, bearings, ranges, DCPA, TCPA and gate on many random pairs, on pairs placed on the rule's edges, and on
degenerate inputs (zero relative speed, coincident ships, NaN)."""

from __future__ import annotations

import numpy as np
import pytest

from marinetraffic import geometry
from marinetraffic.gnc import colregs
from marinetraffic.gnc.colregs import (BEING_OVERTAKEN, COMPLEMENT_CODE, CROSSING_GIVE_WAY, CROSSING_STAND_ON,
                                       HEAD_ON, NONE, OVERTAKING, UNDECIDED, ColregParams)
from marinetraffic.gnc.risk import cpa_relative
from marinetraffic.sim.vessels import KCS

L, U = KCS.length_m, KCS.design_speed_mps


# ---- the oracle: the numpy classifier as it was before the compiled core (do not "fix" it) ----------------------

def _ref_relative_bearing(dx_m, dy_m, heading_rad, tolerance_rad=0.0):
    theta = geometry.wrap_2pi(np.asarray(geometry.bearing(dx_m, dy_m) - heading_rad, dtype=np.float64))
    return np.where(theta >= geometry.TWO_PI - tolerance_rad, 0.0, theta)


def _ref_pair_units(length_a_m, speed_a_mps, length_b_m, speed_b_mps):
    la, lb = np.asarray(length_a_m, dtype=np.float64), np.asarray(length_b_m, dtype=np.float64)
    ta = la / np.asarray(speed_a_mps, dtype=np.float64)
    tb = lb / np.asarray(speed_b_mps, dtype=np.float64)
    length = np.maximum(la, lb)
    time = np.where(la > lb, ta, np.where(lb > la, tb, np.maximum(ta, tb)))
    return length, time


def _ref_pair_codes(theta_ab_rad, theta_ba_rad, psi_a_rad, psi_b_rad, gate, params):
    ab = np.asarray(theta_ab_rad, dtype=np.float64)
    ba = np.asarray(theta_ba_rad, dtype=np.float64)
    ab, ba, psi_a, psi_b, gate = np.broadcast_arrays(ab, ba, np.asarray(psi_a_rad, dtype=np.float64),
                                                     np.asarray(psi_b_rad, dtype=np.float64),
                                                     np.asarray(gate, dtype=bool))
    edge, head_on, doubt_w, tol = params._radians
    two_pi = geometry.TWO_PI

    def stern(theta):
        return (theta > edge) & (theta < two_pi - edge)

    a_astern_of_b, b_astern_of_a = stern(ba), stern(ab)
    off_ahead = np.maximum(np.abs(geometry.ssa(ab)), np.abs(geometry.ssa(ba)))
    off_reciprocal = np.abs(geometry.ssa(psi_a - psi_b - np.pi))
    off = np.maximum(off_ahead, off_reciprocal)
    a_sees_b_starboard = (ab > tol) & (ab <= edge)
    b_sees_a_starboard = (ba > tol) & (ba <= edge)
    code_a = np.full(ab.shape, NONE, dtype=np.int64)
    doubt = np.zeros(ab.shape, dtype=bool)
    rules = [(a_astern_of_b & b_astern_of_a, UNDECIDED),
             (a_astern_of_b, OVERTAKING),
             (b_astern_of_a, BEING_OVERTAKEN),
             (off <= head_on, HEAD_ON),
             (off <= doubt_w, HEAD_ON),
             (a_sees_b_starboard & ~b_sees_a_starboard, CROSSING_GIVE_WAY),
             (b_sees_a_starboard & ~a_sees_b_starboard, CROSSING_STAND_ON),
             (np.ones(ab.shape, dtype=bool), UNDECIDED)]
    open_ = gate.copy()
    for k, (cond, label) in enumerate(rules):
        hit = open_ & cond
        code_a[hit] = label
        if k == 4:
            doubt[hit] = True
        open_ &= ~hit
    return code_a, COMPLEMENT_CODE[code_a], doubt


def _ref_classify_pair(pos_a_m, vel_a_mps, psi_a_rad, pos_b_m, vel_b_mps, psi_b_rad, *, length_a_m, speed_a_mps,
                       length_b_m, speed_b_mps, params=colregs.DEFAULT_PARAMS):
    pa = np.asarray(pos_a_m, dtype=np.float64).reshape(-1, 2)
    pb = np.asarray(pos_b_m, dtype=np.float64).reshape(-1, 2)
    va = np.asarray(vel_a_mps, dtype=np.float64).reshape(-1, 2)
    vb = np.asarray(vel_b_mps, dtype=np.float64).reshape(-1, 2)
    n = max(pa.shape[0], pb.shape[0], va.shape[0], vb.shape[0])
    pa, pb, va, vb = (np.broadcast_to(a, (n, 2)) for a in (pa, pb, va, vb))
    psi_a = np.broadcast_to(np.asarray(psi_a_rad, dtype=np.float64).reshape(-1), (n,))
    psi_b = np.broadcast_to(np.asarray(psi_b_rad, dtype=np.float64).reshape(-1), (n,))
    tol = params._radians[3]
    rel = pb - pa
    theta_ab = _ref_relative_bearing(rel[:, 0], rel[:, 1], psi_a, tol)
    theta_ba = _ref_relative_bearing(-rel[:, 0], -rel[:, 1], psi_b, tol)
    dcpa, tcpa = cpa_relative(rel, vb - va)
    rng = np.hypot(rel[:, 0], rel[:, 1])
    length, time = _ref_pair_units(length_a_m, speed_a_mps, length_b_m, speed_b_mps)
    length = np.broadcast_to(length.reshape(-1), (n,))
    time = np.broadcast_to(time.reshape(-1), (n,))
    risk = ((tcpa > 0.0) & (tcpa <= params.tcpa_window_nd * time) & (dcpa <= params.dcpa_threshold_L * length)
            & (rng <= params.encounter_range_L * length))
    code_a, code_b, doubt = _ref_pair_codes(theta_ab, theta_ba, psi_a, psi_b, risk, params)
    return dict(code_a=code_a, code_b=code_b, doubt=doubt, theta_ab_rad=theta_ab, theta_ba_rad=theta_ba, range_m=rng,
                dcpa_m=dcpa, tcpa_s=tcpa, risk=risk)


# ---- the comparisons -------------------------------------------------------------------------------------------

FIELDS = ("code_a", "code_b", "doubt", "theta_ab_rad", "theta_ba_rad", "range_m", "dcpa_m", "tcpa_s", "risk")


def _assert_bit_identical(geometry_kwargs, params=colregs.DEFAULT_PARAMS):
    got = colregs.classify_pair(**geometry_kwargs, params=params)
    ref = _ref_classify_pair(**geometry_kwargs, params=params)
    for name in FIELDS:
        a, b = np.asarray(getattr(got, name)), np.asarray(ref[name])
        assert a.dtype.kind == b.dtype.kind, name
        assert a.shape == b.shape, name
        if a.dtype.kind == "f":
            # bit identity: the same doubles, NaN where NaN, the sign of zeros included
            assert np.array_equal(a.view(np.int64), b.view(np.int64)), (name, np.flatnonzero(a != b)[:5])
        else:
            assert np.array_equal(a, b), (name, np.flatnonzero(a != b)[:5])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_compiled_classifier_is_bit_identical_on_random_pairs(seed):
    g = colregs.random_pairs(20000, seed, L, U)
    _assert_bit_identical(g)
    # every situation occurs, so the comparison exercised every branch of the rule
    codes = set(colregs.classify_pair(**g).code_a.tolist())
    assert codes == {NONE, HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING, BEING_OVERTAKEN, UNDECIDED}


def test_compiled_classifier_is_bit_identical_on_wide_random_geometry():
    """Positions over +-200 L, headings decoupled from velocities, unequal lengths and speeds (both time-unit
    branches of the pair's units), and a non-default parameter set."""
    rng = np.random.default_rng(7)
    n = 30000
    g = dict(pos_a_m=rng.uniform(-200, 200, (n, 2)) * L, vel_a_mps=rng.normal(0, U, (n, 2)),
             psi_a_rad=rng.uniform(-4 * np.pi, 4 * np.pi, n), pos_b_m=rng.uniform(-200, 200, (n, 2)) * L,
             vel_b_mps=rng.normal(0, U, (n, 2)), psi_b_rad=rng.uniform(-4 * np.pi, 4 * np.pi, n),
             length_a_m=rng.choice([0.5 * L, L], n), speed_a_mps=rng.uniform(0.5, 1.5, n) * U,
             length_b_m=rng.choice([0.5 * L, L], n), speed_b_mps=rng.uniform(0.5, 1.5, n) * U)
    _assert_bit_identical(g)
    wide = ColregParams(head_on_half_width_deg=10.0, doubt_half_width_deg=30.0, stern_sector_edge_deg=100.0,
                        encounter_range_L=300.0, dcpa_threshold_L=50.0, tcpa_window_nd=500.0)
    _assert_bit_identical(g, wide)


def test_compiled_classifier_is_bit_identical_on_the_rules_edges():
    """Bearings exactly on the sector edges, dead ahead, just below 360 deg, the head-on and doubt band edges,
    reciprocal headings to the last bit, zero relative velocity, coincident ships and NaN."""
    edge = np.radians(112.5)
    rows = []
    for theta in (0.0, 1e-12, -1e-12, 1e-7, -1e-7, edge, -edge, np.pi - edge, np.pi, np.radians(6.0),
                  np.radians(11.25), -np.radians(6.0), np.nextafter(2 * np.pi, 0), np.radians(90.0)):
        for psi_b in (np.pi, np.nextafter(np.pi, 0), np.pi + np.radians(6.0), np.pi - np.radians(11.25), 0.0,
                      np.radians(90.0), -np.radians(90.0)):
            d = 20 * L
            rows.append(((0.0, 0.0), (U, 0.0), 0.0, (d * np.cos(theta), d * np.sin(theta)),
                         (U * np.cos(psi_b), U * np.sin(psi_b)), psi_b))
    rows.append(((0.0, 0.0), (U, 0.0), 0.0, (10 * L, 0.0), (U, 0.0), 0.0))  # no relative motion
    rows.append(((5.0, 5.0), (U, 0.0), 0.0, (5.0, 5.0), (-U, 0.0), np.pi))  # coincident
    rows.append(((0.0, 0.0), (np.nan, 0.0), 0.0, (10 * L, 0.0), (-U, 0.0), np.pi))  # NaN velocity
    rows.append(((0.0, 0.0), (U, 0.0), np.nan, (10 * L, 0.0), (-U, 0.0), np.pi))  # NaN heading
    g = dict(pos_a_m=np.array([r[0] for r in rows]), vel_a_mps=np.array([r[1] for r in rows]),
             psi_a_rad=np.array([r[2] for r in rows]), pos_b_m=np.array([r[3] for r in rows]),
             vel_b_mps=np.array([r[4] for r in rows]), psi_b_rad=np.array([r[5] for r in rows]),
             length_a_m=L, speed_a_mps=U, length_b_m=L, speed_b_mps=U)
    _assert_bit_identical(g)


def test_compiled_pair_codes_match_the_oracle_on_random_angles():
    rng = np.random.default_rng(3)
    n = 50000
    ab, ba = rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n)
    psi_a, psi_b = rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n)
    gate = rng.random(n) < 0.9
    got = colregs.pair_codes(ab, ba, psi_a, psi_b, gate)
    ref = _ref_pair_codes(ab, ba, psi_a, psi_b, gate, colregs.DEFAULT_PARAMS)
    for a, b in zip(got, ref):
        assert np.array_equal(a, b)
    # broadcasting a scalar heading, as the planner does
    got = colregs.pair_codes(ab[:10], ba[:10], psi_a[0], psi_b[:10], True)
    ref = _ref_pair_codes(ab[:10], ba[:10], psi_a[0], psi_b[:10], True, colregs.DEFAULT_PARAMS)
    for a, b in zip(got, ref):
        assert np.array_equal(a, b) and a.shape == b.shape


def test_classify_one_is_callable_from_compiled_code():
    """The scalar core other kernels call (the SB-MPC's roles) gives what classify_pair gives."""
    g = colregs.random_pairs(200, 11, L, U)
    pc = colregs.classify_pair(**g)
    edge, head_on, doubt_w, tol = colregs.DEFAULT_PARAMS._radians
    p = colregs.DEFAULT_PARAMS
    rel = g["pos_b_m"] - g["pos_a_m"]
    bear_ab, bear_ba = colregs.compass_bearings(rel[:, 0], rel[:, 1])
    for k in range(0, 200, 7):
        out = colregs.classify_one(rel[k, 0], rel[k, 1], bear_ab[k], bear_ba[k],
                                   *(g["vel_b_mps"][k] - g["vel_a_mps"][k]), g["psi_a_rad"][k], g["psi_b_rad"][k],
                                   g["length_a_m"][k], U, g["length_b_m"][k], U, edge, head_on, doubt_w, tol,
                                   p.encounter_range_L, p.dcpa_threshold_L, p.tcpa_window_nd)
        assert out[0] == pc.code_a[k] and out[1] == pc.doubt[k] and out[7] == pc.risk[k]
        assert out[2:7] == (pc.theta_ab_rad[k], pc.theta_ba_rad[k], pc.range_m[k], pc.dcpa_m[k], pc.tcpa_s[k])
