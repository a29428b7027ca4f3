"""COLREG encounter classification, version "2": one pair rule, consistent for the two ships by construction.

:func:`classify_pair` looks at a pair of ships (A, B) once and returns both ships' situations.  The roles are
complementary (``overtaking`` <-> ``being-overtaken``, ``crossing-give-way`` <-> ``crossing-stand-on``,
``head-on`` <-> ``head-on``) or both ``undecided``: nothing in the rule depends on which ship is called "own", so
classifying the pair from either ship cannot disagree (version 1 classified each ship alone and disagreed in 21.8 %
of random risky geometries, issue 10).  :func:`classify_many` (own ship against M targets) is a wrapper over it.

Angles.  theta_AB is the bearing of B seen from A relative to A's heading (0 = dead ahead, clockwise, in
[0, 360) deg; values within ``wrap_tolerance_deg`` below 360 read as 0, so a ship dead ahead cannot flip sides
through rounding); theta_BA likewise.  Headings (not courses over ground) are used throughout: the rules speak of
what each ship sees of the other, its lights and aspect, which the heading decides.

Risk gate (no risk of collision: no encounter, internal code NONE).  0 < TCPA <= ``tcpa_window_nd``,
DCPA <= ``dcpa_threshold_L``, range <= ``encounter_range_L``.  DCPA, TCPA and range are symmetric in the pair; the
thresholds are expressed in the *pair's units*: L = the larger ship's length and T = that ship's L/U (on equal
lengths the longer of the two L/U), so the gate is the same seen from either ship.  Version "2" values: 100 L (a
radar watch range, 12.4 NM for KCS), 8 L (about 1 NM for KCS, the usual open-sea passing distance), 64 L/U (20 min
for KCS; every Imazu ship meets at 48 L/U), unchanged from version 1.

The decision, in this order (COLREG 1972; Rule 13(a): overtaking applies "notwithstanding" Rules 14-15):

1. **Overtaking (Rule 13(b))**: a ship "coming up with another vessel from a direction more than 22.5 degrees
   abaft her beam" overtakes.  A is overtaking when it lies in B's stern sector, 112.5 < theta_BA < 247.5 deg
   (``stern_sector_edge_deg``), whatever the speeds; B is then being overtaken.  If each ship lies in the other's
   stern sector (they are closing stern first, e.g. by drift), the rule cannot say who comes up with whom:
   ``undecided``.
2. **Head-on (Rule 14(a), (b))**: "reciprocal or nearly reciprocal courses": both relative bearings within
   +-``head_on_half_width_deg`` of dead ahead *and* the headings within the same band of reciprocal,
   |ssa(psi_A - psi_B - 180)| <= 6 deg.  Version 1 tested the bearings alone at +-5 deg, which admitted ships up to
   10 deg off reciprocal and excluded some near-exact head-ons; 6 deg on all three is about the angle within which
   a ship sees both sidelights of the other and its masthead lights nearly in line (the sidelights' arcs overlap
   by 1-3 deg across the bow, COLREG Annex I 9(a)), with a margin for yaw (the published code uses 5, 13 and
   22.5 deg, reference ``guidance_colregs.md``).  The test is symmetric: the same three quantities from either
   ship.
3. **Rule 14(c) doubt band**: "when a vessel is in any doubt as to whether such a situation exists she shall assume
   that it does exist".  Pairs outside the head-on band but with all three quantities within
   +-``doubt_half_width_deg`` (one point of the compass, 11.25 deg, the customary unit of a "nearly" in bearings)
   are classified ``head-on`` with ``doubt=True``: both ships are expected to alter course to starboard.
4. **Crossing (Rule 15)**: "the vessel which has the other on her own starboard side shall keep out of the way". A
   ship has the other on its starboard side when 0 < theta <= 112.5 deg; dead ahead (within ``wrap_tolerance_deg``
   either side, so that rounding cannot decide) is neither side.  Exactly one of the two with the other to starboard:
   that ship gives way (``crossing-give-way``), the other stands on (``crossing-stand-on``, Rule 17).  Both or
   neither with the other to starboard (outside the head-on bands: e.g. passing starboard to starboard, or two ships
   each seeing the other on its port bow): ``undecided``; the rules give no ship the duty, and the pair is counted
   and published rather than forced into a role.

The Imazu cases of the reference (Sawada, Sato & Majima 2021) keep their published labels under version 2 (tests).
The share of ``undecided`` pairs over random risky geometries is measured by :func:`consistency_survey`
(``benchmarks/colregs_consistency.py``, ``docs/scoring.md``).

Legacy sector test.  The SB-MPC (:mod:`.avoidance`) plans with the version-1 two-angle sector test
(:class:`SectorRule`, :data:`SBMPC_SECTORS`, :func:`planner_sector_codes`), kept bit-identical until its own
revision (issue 11).  It is not used to judge anything.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, fields
from functools import cached_property

import numba
import numpy as np

from .. import geometry, units
from .risk import pair_cpa

_jit = numba.njit(cache=True, nogil=True)
TWO_PI = geometry.TWO_PI


class Situation(str, enum.Enum):
    """A ship's situation with respect to one other ship (the names of every result file and page)."""

    NONE = "none"  # no risk of collision: no encounter (internal, never in results)
    HEAD_ON = "head-on"  # Rule 14: both alter course to starboard
    CROSSING_GIVE_WAY = "crossing-give-way"  # Rule 15: the other is on own starboard side: keep out of the way
    CROSSING_STAND_ON = "crossing-stand-on"  # Rule 17: keep course and speed
    OVERTAKING = "overtaking"  # Rule 13: own ship overtakes: keeps out of the way
    BEING_OVERTAKEN = "being-overtaken"  # Rules 13, 17: stands on
    UNDECIDED = "undecided"  # a risky pair the rules do not settle

    @property
    def own_role(self) -> str | None:
        """``"give-way"``, ``"stand-on"``, ``"both"`` (head-on: both give way to starboard), ``"undecided"`` or
        None (no encounter)."""
        return _ROLES[self]

    @property
    def rule(self) -> int | None:
        """The COLREG rule that assigns own ship's duty (None: none does)."""
        return _RULES[self]

    @property
    def code(self) -> int:
        return _CODES[self]


SITUATIONS = (Situation.NONE, Situation.HEAD_ON, Situation.CROSSING_GIVE_WAY, Situation.CROSSING_STAND_ON,
              Situation.OVERTAKING, Situation.BEING_OVERTAKEN, Situation.UNDECIDED)
"""Situations by integer code (the vectorised results hold codes)."""
NONE, HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING, BEING_OVERTAKEN, UNDECIDED = range(7)
_CODES = {s: i for i, s in enumerate(SITUATIONS)}
_ROLES = {Situation.NONE: None, Situation.HEAD_ON: "both", Situation.CROSSING_GIVE_WAY: "give-way",
          Situation.CROSSING_STAND_ON: "stand-on", Situation.OVERTAKING: "give-way",
          Situation.BEING_OVERTAKEN: "stand-on", Situation.UNDECIDED: "undecided"}
_RULES = {Situation.NONE: None, Situation.HEAD_ON: 14, Situation.CROSSING_GIVE_WAY: 15,
          Situation.CROSSING_STAND_ON: 17, Situation.OVERTAKING: 13, Situation.BEING_OVERTAKEN: 17,
          Situation.UNDECIDED: None}
COMPLEMENT_CODE = np.array([NONE, HEAD_ON, CROSSING_STAND_ON, CROSSING_GIVE_WAY, BEING_OVERTAKEN, OVERTAKING,
                            UNDECIDED], dtype=np.int64)
"""The other ship's situation code for each code (the pair rule's invariant)."""


def complement(situation: Situation) -> Situation:
    """The other ship's situation when one ship's is ``situation``."""
    return SITUATIONS[int(COMPLEMENT_CODE[situation.code])]


def situation(name: str) -> Situation:
    """The :class:`Situation` of a name as results write it (``"head-on"``, ...); a clear error otherwise."""
    try:
        return Situation(name)
    except ValueError:
        raise ValueError(f"unknown situation {name!r}; known: {[s.value for s in SITUATIONS[1:]]}") from None


@dataclass(frozen=True)
class ColregParams:
    """Classification thresholds.  A changed default is a new ``version``; results carry the version they used.

    Angles in degrees; distances in the pair's L, times in the pair's L/U (module docstring: the larger ship's).
    Version "2" defaults and their sources are in the module docstring and ``docs/scoring.md``.
    """

    version: str = "2"
    head_on_half_width_deg: float = 6.0
    doubt_half_width_deg: float = 11.25
    stern_sector_edge_deg: float = 112.5  # 22.5 deg abaft the beam (Rule 13(b)); stern sector (edge, 360 - edge)
    encounter_range_L: float = 100.0
    dcpa_threshold_L: float = 8.0
    tcpa_window_nd: float = 64.0
    wrap_tolerance_deg: float = 1e-6

    def __post_init__(self):
        if not 0.0 <= self.head_on_half_width_deg <= self.doubt_half_width_deg < 45.0:
            raise ValueError("need 0 <= head_on_half_width_deg <= doubt_half_width_deg < 45")
        if not 90.0 <= self.stern_sector_edge_deg < 180.0:
            raise ValueError("stern_sector_edge_deg must be in [90, 180)")
        if not 0.0 <= self.wrap_tolerance_deg < 1.0:
            raise ValueError("wrap_tolerance_deg must be in [0, 1)")
        for f in ("encounter_range_L", "dcpa_threshold_L", "tcpa_window_nd"):
            if not getattr(self, f) > 0.0:
                raise ValueError(f"{f} must be positive")

    @cached_property
    def _radians(self) -> tuple[float, float, float, float]:
        return (units.deg_to_rad(self.stern_sector_edge_deg), units.deg_to_rad(self.head_on_half_width_deg),
                units.deg_to_rad(self.doubt_half_width_deg), units.deg_to_rad(self.wrap_tolerance_deg))

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


CLASSIFICATION_VERSION = "2"
PARAMETER_SETS = {"2": ColregParams()}
"""Published parameter sets by version (version 1, the per-ship two-angle scheme, is retired)."""
DEFAULT_PARAMS = PARAMETER_SETS[CLASSIFICATION_VERSION]


def parameters(version: str = CLASSIFICATION_VERSION) -> ColregParams:
    """The published parameter set of a version."""
    try:
        return PARAMETER_SETS[version]
    except KeyError:
        raise ValueError(f"unknown COLREG parameter version {version!r}; known: {sorted(PARAMETER_SETS)}") from None


def relative_bearing(dx_m, dy_m, heading_rad, tolerance_rad: float = 0.0):
    """Bearing of (dx north, dy east) relative to a heading, clockwise, in [0, 2 pi); within ``tolerance_rad``
    below 2 pi reads as 0."""
    theta = geometry.wrap_2pi(np.asarray(geometry.bearing(dx_m, dy_m) - heading_rad, dtype=np.float64))
    return np.where(theta >= geometry.TWO_PI - tolerance_rad, 0.0, theta)


def encounter_bearings(own_pos_m, own_psi_rad, target_pos_m, target_psi_rad, tolerance_rad: float = 0.0):
    """The two relative bearings, (theta_T, theta_O) in [0, 2 pi), for positions (..., 2) and headings (...)
    broadcast together: the target seen from own ship relative to own heading, own ship seen from the target
    relative to the target's heading."""
    own = np.asarray(own_pos_m, dtype=np.float64)
    tgt = np.asarray(target_pos_m, dtype=np.float64)
    dx, dy = tgt[..., 0] - own[..., 0], tgt[..., 1] - own[..., 1]
    return (relative_bearing(dx, dy, own_psi_rad, tolerance_rad),
            relative_bearing(-dx, -dy, target_psi_rad, tolerance_rad))


def pair_units(length_a_m, speed_a_mps, length_b_m, speed_b_mps) -> tuple[np.ndarray, np.ndarray]:
    """The pair's length L (m) and time unit T = L/U (s): the larger ship's; on equal lengths the longer L/U.
    Symmetric in (A, B) by construction."""
    la, lb = np.asarray(length_a_m, dtype=np.float64), np.asarray(length_b_m, dtype=np.float64)
    ta = la / np.asarray(speed_a_mps, dtype=np.float64)
    tb = lb / np.asarray(speed_b_mps, dtype=np.float64)
    length = np.maximum(la, lb)
    time = np.where(la > lb, ta, np.where(lb > la, tb, np.maximum(ta, tb)))
    return length, time


def pair_codes(theta_ab_rad, theta_ba_rad, psi_a_rad, psi_b_rad, gate, params: ColregParams = DEFAULT_PARAMS):
    """The pair rule on angles: ``(code_a, code_b, doubt)`` (codes index :data:`SITUATIONS`), arrays broadcast
    together.  ``gate`` False (no risk of collision): NONE for both.  ``code_b == COMPLEMENT_CODE[code_a]`` always
    (module docstring).  Compiled: :func:`pair_code_one` per pair."""
    ab = np.asarray(theta_ab_rad, dtype=np.float64)
    ba = np.asarray(theta_ba_rad, dtype=np.float64)
    ab, ba, psi_a, psi_b, gate = np.broadcast_arrays(ab, ba, np.asarray(psi_a_rad, dtype=np.float64),
                                                     np.asarray(psi_b_rad, dtype=np.float64),
                                                     np.asarray(gate, dtype=bool))
    shape = ab.shape
    code_a = np.empty(ab.size, dtype=np.int64)
    doubt = np.empty(ab.size, dtype=np.bool_)
    edge, head_on, doubt_w, tol = params._radians
    _pair_codes_flat(np.ascontiguousarray(ab).reshape(-1), np.ascontiguousarray(ba).reshape(-1),
                     np.ascontiguousarray(psi_a).reshape(-1), np.ascontiguousarray(psi_b).reshape(-1),
                     np.ascontiguousarray(gate).reshape(-1), edge, head_on, doubt_w, tol, code_a, doubt)
    code_a = code_a.reshape(shape)
    return code_a, COMPLEMENT_CODE[code_a], doubt.reshape(shape)


# ---- the compiled core: the pair rule of one pair (numba; callable from other kernels, e.g. the SB-MPC's) --------

@_jit
def _ssa_one(a):
    # the arithmetic of geometry.ssa on arrays (np.mod(a + pi, 2 pi) - pi), which the numpy classifier used
    return (a + math.pi) % TWO_PI - math.pi


@_jit
def _maximum(a, b):
    # np.maximum: NaN if either is NaN
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


@_jit
def relative_bearing_one(bearing_rad, heading_rad, tolerance_rad):
    """:func:`relative_bearing` of one compass bearing (compiled, the same arithmetic).  The bearing itself comes
    from numpy's ``arctan2`` (:func:`compass_bearings`): numpy's vectorised atan2 and the C library's (what compiled
    code calls) differ in the last bit on about 7 % of inputs, and the classifier must give the judge's results of
    before it was compiled, bit for bit."""
    theta = (bearing_rad - heading_rad) % TWO_PI
    return 0.0 if theta >= TWO_PI - tolerance_rad else theta


def compass_bearings(rel_x_m, rel_y_m) -> tuple[np.ndarray, np.ndarray]:
    """Compass bearings of B from A and of A from B for relative positions (B - A), by numpy's ``arctan2`` (the
    input of :func:`classify_one`)."""
    return np.arctan2(rel_y_m, rel_x_m), np.arctan2(-rel_y_m, -rel_x_m)


@_jit
def pair_code_one(ab, ba, psi_a, psi_b, gate, edge, head_on, doubt_w, tol):
    """The pair rule of one pair (module docstring, in its order): ``(code_a, doubt)``; angles in rad
    (``edge, head_on, doubt_w, tol`` = :attr:`ColregParams._radians`)."""
    if not gate:
        return NONE, False
    a_astern_of_b = ba > edge and ba < TWO_PI - edge  # A in B's stern sector: A overtakes B
    b_astern_of_a = ab > edge and ab < TWO_PI - edge
    if a_astern_of_b and b_astern_of_a:
        return UNDECIDED, False
    if a_astern_of_b:
        return OVERTAKING, False
    if b_astern_of_a:
        return BEING_OVERTAKEN, False
    off_ahead = _maximum(abs(_ssa_one(ab)), abs(_ssa_one(ba)))
    off = _maximum(off_ahead, abs(_ssa_one(psi_a - psi_b - math.pi)))
    if off <= head_on:
        return HEAD_ON, False
    if off <= doubt_w:
        return HEAD_ON, True
    a_sees_b_starboard = ab > tol and ab <= edge  # dead ahead (within the tolerance) is neither side
    b_sees_a_starboard = ba > tol and ba <= edge
    if a_sees_b_starboard and not b_sees_a_starboard:
        return CROSSING_GIVE_WAY, False
    if b_sees_a_starboard and not a_sees_b_starboard:
        return CROSSING_STAND_ON, False
    return UNDECIDED, False


@_jit
def pair_units_one(length_a_m, speed_a_mps, length_b_m, speed_b_mps):
    """:func:`pair_units` of one pair: (L, T)."""
    ta = length_a_m / speed_a_mps
    tb = length_b_m / speed_b_mps
    length = _maximum(length_a_m, length_b_m)
    if length_a_m > length_b_m:
        return length, ta
    if length_b_m > length_a_m:
        return length, tb
    return length, _maximum(ta, tb)


@_jit
def classify_one(rx, ry, bearing_ab, bearing_ba, rvx, rvy, psi_a, psi_b, length_a_m, speed_a_mps, length_b_m,
                 speed_b_mps, edge, head_on, doubt_w, tol, range_L, dcpa_L, tcpa_nd):
    """:func:`classify_pair` of one pair: ``(code_a, doubt, theta_ab, theta_ba, range, dcpa, tcpa, risk)``.

    ``rx, ry``: B's position relative to A; ``bearing_ab, bearing_ba``: :func:`compass_bearings` of it;
    ``rvx, rvy``: B's velocity relative to A; ``edge, head_on, doubt_w, tol``: :attr:`ColregParams._radians`;
    ``range_L, dcpa_L, tcpa_nd``: the gate of :class:`ColregParams`."""
    theta_ab = relative_bearing_one(bearing_ab, psi_a, tol)
    theta_ba = relative_bearing_one(bearing_ba, psi_b, tol)
    dcpa, tcpa = pair_cpa(rx, ry, rvx, rvy)
    rng = math.hypot(rx, ry)
    length, time = pair_units_one(length_a_m, speed_a_mps, length_b_m, speed_b_mps)
    risk = tcpa > 0.0 and tcpa <= tcpa_nd * time and dcpa <= dcpa_L * length and rng <= range_L * length
    code, doubt = pair_code_one(theta_ab, theta_ba, psi_a, psi_b, risk, edge, head_on, doubt_w, tol)
    return code, doubt, theta_ab, theta_ba, rng, dcpa, tcpa, risk


@_jit
def _pair_codes_flat(ab, ba, psi_a, psi_b, gate, edge, head_on, doubt_w, tol, code_out, doubt_out):
    for k in range(ab.shape[0]):
        code_out[k], doubt_out[k] = pair_code_one(ab[k], ba[k], psi_a[k], psi_b[k], gate[k], edge, head_on,
                                                  doubt_w, tol)


@_jit
def _classify_flat(rel, bear_ab, bear_ba, va, vb, psi_a, psi_b, la, ua, lb, ub, edge, head_on, doubt_w, tol,
                   range_L, dcpa_L, tcpa_nd, code_out, doubt_out, ab_out, ba_out, rng_out, dcpa_out, tcpa_out,
                   risk_out):
    for k in range(rel.shape[0]):
        (code_out[k], doubt_out[k], ab_out[k], ba_out[k], rng_out[k], dcpa_out[k], tcpa_out[k],
         risk_out[k]) = classify_one(rel[k, 0], rel[k, 1], bear_ab[k], bear_ba[k], vb[k, 0] - va[k, 0],
                                     vb[k, 1] - va[k, 1], psi_a[k], psi_b[k], la[k], ua[k], lb[k], ub[k], edge,
                                     head_on, doubt_w, tol, range_L, dcpa_L, tcpa_nd)


@dataclass(frozen=True)
class PairClassification:
    """N pairs (A_i, B_i) classified: both ships' situation codes, the Rule 14(c) doubt flag, and what they were
    decided from (bearings, range, DCPA, TCPA, the gate in the pair's units)."""

    code_a: np.ndarray  # (N,) int, index SITUATIONS
    code_b: np.ndarray
    doubt: np.ndarray  # (N,) bool: head-on by the Rule 14(c) doubt band
    theta_ab_rad: np.ndarray
    theta_ba_rad: np.ndarray
    range_m: np.ndarray
    dcpa_m: np.ndarray
    tcpa_s: np.ndarray
    risk: np.ndarray  # (N,) bool
    params_version: str

    def __len__(self) -> int:
        return int(self.code_a.shape[0])


def classify_pair(pos_a_m, vel_a_mps, psi_a_rad, pos_b_m, vel_b_mps, psi_b_rad, *, length_a_m, speed_a_mps,
                  length_b_m, speed_b_mps, params: ColregParams = DEFAULT_PARAMS) -> PairClassification:
    """Classify pairs of ships (the pair rule of the module docstring).

    ``pos_*_m``, ``vel_*_mps``: (..., 2) positions (x north, y east) and velocities over ground; ``psi_*_rad``:
    (...) headings; ``length_*_m``, ``speed_*_mps``: each ship's L and design speed U (scalars or (...)), from which
    the pair's units come (:func:`pair_units`).  Everything broadcasts to N pairs (the result is flattened).
    Compiled: :func:`classify_one` per pair."""
    pa = np.asarray(pos_a_m, dtype=np.float64).reshape(-1, 2)
    pb = np.asarray(pos_b_m, dtype=np.float64).reshape(-1, 2)
    va = np.asarray(vel_a_mps, dtype=np.float64).reshape(-1, 2)
    vb = np.asarray(vel_b_mps, dtype=np.float64).reshape(-1, 2)
    n = max(pa.shape[0], pb.shape[0], va.shape[0], vb.shape[0])
    pa, pb, va, vb = (np.ascontiguousarray(np.broadcast_to(a, (n, 2))) for a in (pa, pb, va, vb))
    psi_a, psi_b, la, ua, lb, ub = (_flat_n(x, n) for x in (psi_a_rad, psi_b_rad, length_a_m, speed_a_mps,
                                                            length_b_m, speed_b_mps))
    code_a = np.empty(n, dtype=np.int64)
    doubt = np.empty(n, dtype=np.bool_)
    risk = np.empty(n, dtype=np.bool_)
    theta_ab, theta_ba, rng, dcpa, tcpa = (np.empty(n) for _ in range(5))
    edge, head_on, doubt_w, tol = params._radians
    rel = pb - pa
    bear_ab, bear_ba = compass_bearings(rel[:, 0], rel[:, 1])
    _classify_flat(rel, bear_ab, bear_ba, va, vb, psi_a, psi_b, la, ua, lb, ub, edge, head_on, doubt_w, tol,
                   float(params.encounter_range_L), float(params.dcpa_threshold_L), float(params.tcpa_window_nd),
                   code_a, doubt, theta_ab, theta_ba, rng, dcpa, tcpa, risk)
    return PairClassification(code_a=code_a, code_b=COMPLEMENT_CODE[code_a], doubt=doubt, theta_ab_rad=theta_ab,
                              theta_ba_rad=theta_ba, range_m=rng, dcpa_m=dcpa, tcpa_s=tcpa, risk=risk,
                              params_version=params.version)


def _flat_n(value, n: int) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(value, dtype=np.float64).reshape(-1), (n,)))


@dataclass(frozen=True)
class Encounters:
    """Own ship against M targets: own ship's situation codes (index :data:`SITUATIONS`) and what they were
    decided from."""

    code: np.ndarray  # (M,) int
    doubt: np.ndarray  # (M,) bool
    theta_t_rad: np.ndarray
    theta_o_rad: np.ndarray
    range_m: np.ndarray
    dcpa_m: np.ndarray
    tcpa_s: np.ndarray
    risk: np.ndarray  # (M,) bool: the risk-of-collision gate passed
    params_version: str

    @property
    def situations(self) -> list[Situation]:
        return [SITUATIONS[c] for c in self.code.tolist()]

    def __getitem__(self, k: int) -> Encounter:
        return Encounter(SITUATIONS[int(self.code[k])], bool(self.doubt[k]), float(self.theta_t_rad[k]),
                         float(self.theta_o_rad[k]), float(self.range_m[k]), float(self.dcpa_m[k]),
                         float(self.tcpa_s[k]), bool(self.risk[k]), self.params_version)

    def __len__(self) -> int:
        return int(self.code.shape[0])


@dataclass(frozen=True)
class Encounter:
    """One own ship / target classification."""

    situation: Situation
    doubt: bool
    theta_t_rad: float
    theta_o_rad: float
    range_m: float
    dcpa_m: float
    tcpa_s: float
    risk: bool
    params_version: str


def classify_many(own_pos_m, own_vel_mps, own_psi_rad, target_pos_m, target_vel_mps, target_psi_rad, *,
                  length_m: float, speed_mps: float, target_length_m=None, target_speed_mps=None,
                  params: ColregParams = DEFAULT_PARAMS) -> Encounters:
    """Own ship's situation towards M targets: :func:`classify_pair` with own ship as A.

    ``own_pos_m``, ``own_vel_mps``: (2,); ``own_psi_rad``: heading; ``target_pos_m``, ``target_vel_mps``: (M, 2);
    ``target_psi_rad``: (M,).  ``length_m``, ``speed_mps``: own ship's L and U; ``target_length_m``,
    ``target_speed_mps`` (scalar or (M,)): the targets' (default: own ship's), for the pair's units."""
    pt = np.asarray(target_pos_m, dtype=np.float64).reshape(-1, 2)
    m = pt.shape[0]
    lt = length_m if target_length_m is None else target_length_m
    ut = speed_mps if target_speed_mps is None else target_speed_mps
    p = classify_pair(np.reshape(own_pos_m, (1, 2)), np.reshape(own_vel_mps, (1, 2)), own_psi_rad, pt,
                      np.reshape(target_vel_mps, (-1, 2)), np.broadcast_to(target_psi_rad, (m,)), length_a_m=length_m,
                      speed_a_mps=speed_mps, length_b_m=np.broadcast_to(lt, (m,)),
                      speed_b_mps=np.broadcast_to(ut, (m,)), params=params)
    return Encounters(code=p.code_a, doubt=p.doubt, theta_t_rad=p.theta_ab_rad, theta_o_rad=p.theta_ba_rad,
                      range_m=p.range_m, dcpa_m=p.dcpa_m, tcpa_s=p.tcpa_s, risk=p.risk, params_version=p.params_version)


def classify(own_pos_m, own_vel_mps, own_psi_rad, target_pos_m, target_vel_mps, target_psi_rad, *,
             length_m: float, speed_mps: float, params: ColregParams = DEFAULT_PARAMS, **target_units) -> Encounter:
    """Classify one target against own ship (see :func:`classify_many`)."""
    return classify_many(own_pos_m, own_vel_mps, own_psi_rad, np.reshape(target_pos_m, (1, 2)),
                         np.reshape(target_vel_mps, (1, 2)), np.reshape(target_psi_rad, (1,)), length_m=length_m,
                         speed_mps=speed_mps, params=params, **target_units)[0]


@dataclass(frozen=True)
class Survey:
    """:func:`consistency_survey`'s figures: pairs drawn, risky pairs, inconsistent pairs (0 by construction),
    undecided pairs and their share of the risky ones, and the count of every situation of ship A."""

    pairs: int
    risky: int
    inconsistent: int
    undecided: int
    undecided_share: float
    by_situation: dict[str, int]


def random_pairs(n: int, seed: int, length_m: float, speed_mps: float) -> dict:
    """``n`` seeded random pair geometries in the manner of issue 10's measurement: ship A at the origin, B placed
    so that the two would meet within 2-60 L/U with a miss distance of up to 6 L, both on random headings and
    speeds (0.3-1.5 U), each velocity off its heading by a drift of up to 10 deg; lengths 0.5-1 of ``length_m``."""
    rng = np.random.default_rng(seed)
    psi_a = rng.uniform(-np.pi, np.pi, n)
    psi_b = rng.uniform(-np.pi, np.pi, n)
    speed_a = rng.uniform(0.3, 1.5, n) * speed_mps
    speed_b = rng.uniform(0.3, 1.5, n) * speed_mps
    drift_a, drift_b = (np.radians(rng.uniform(-10.0, 10.0, n)) for _ in range(2))
    vel_a = speed_a[:, None] * np.column_stack([np.cos(psi_a + drift_a), np.sin(psi_a + drift_a)])
    vel_b = speed_b[:, None] * np.column_stack([np.cos(psi_b + drift_b), np.sin(psi_b + drift_b)])
    t_meet = rng.uniform(2.0, 60.0, n) * length_m / speed_mps
    miss = rng.uniform(-6.0, 6.0, (n, 2)) * length_m
    pos_b = (vel_a - vel_b) * t_meet[:, None] + miss  # B at the meeting point minus its travel, plus a miss
    return dict(pos_a_m=np.zeros((n, 2)), vel_a_mps=vel_a, psi_a_rad=psi_a, pos_b_m=pos_b, vel_b_mps=vel_b,
                psi_b_rad=psi_b, length_a_m=rng.uniform(0.5, 1.0, n) * length_m, speed_a_mps=speed_mps,
                length_b_m=rng.uniform(0.5, 1.0, n) * length_m, speed_b_mps=speed_mps)


def consistency_survey(n: int = 5000, seed: int = 0, *, length_m: float = 230.0, speed_mps: float = 12.35,
                       params: ColregParams = DEFAULT_PARAMS) -> Survey:
    """Classify ``n`` random pairs (:func:`random_pairs`) from A's side and, independently, from B's side (the
    arguments swapped), and count pairs whose two answers are not complementary, and the undecided ones."""
    g = random_pairs(n, seed, length_m, speed_mps)
    ab = classify_pair(**g, params=params)
    ba = classify_pair(pos_a_m=g["pos_b_m"], vel_a_mps=g["vel_b_mps"], psi_a_rad=g["psi_b_rad"],
                       pos_b_m=g["pos_a_m"], vel_b_mps=g["vel_a_mps"], psi_b_rad=g["psi_a_rad"],
                       length_a_m=g["length_b_m"], speed_a_mps=g["speed_b_mps"], length_b_m=g["length_a_m"],
                       speed_b_mps=g["speed_a_mps"], params=params)
    risky = ab.risk | ba.risk
    inconsistent = int(np.count_nonzero(risky & ((ab.code_a != COMPLEMENT_CODE[ba.code_a]) | (ab.code_b != ba.code_a)
                                                 | (ab.doubt != ba.doubt))))
    undecided = int(np.count_nonzero(ab.code_a[risky] == UNDECIDED))
    n_risky = int(np.count_nonzero(risky))
    counts = {SITUATIONS[c].value: int(np.count_nonzero(ab.code_a[risky] == c)) for c in range(1, len(SITUATIONS))}
    return Survey(pairs=n, risky=n_risky, inconsistent=inconsistent, undecided=undecided,
                  undecided_share=undecided / n_risky if n_risky else 0.0, by_situation=counts)


# ---- legacy: the version-1 sector test the SB-MPC plans with (until issue 11) --------------------------------------

SECTOR_NONE, SECTOR_OVERTAKING, SECTOR_BEING_OVERTAKEN, SECTOR_HEAD_ON, SECTOR_GIVE_WAY, SECTOR_STAND_ON = range(6)
SECTOR_SITUATIONS = (Situation.NONE, Situation.OVERTAKING, Situation.BEING_OVERTAKEN, Situation.HEAD_ON,
                     Situation.CROSSING_GIVE_WAY, Situation.CROSSING_STAND_ON)
"""The situation each legacy sector code (:func:`planner_sector_codes`) stands for."""

OPEN_REGION_COMPLEMENT = "complement"
OPEN_REGION_NONE = "none"
OPEN_REGION_RULES = (OPEN_REGION_COMPLEMENT, OPEN_REGION_NONE)


@dataclass(frozen=True)
class SectorRule:
    """The version-1 two-angle sector test (legacy, the SB-MPC's planning rule until issue 11): which pair of
    bearings (theta_T, theta_O) is which legacy sector code.

    Angles in degrees.  ``closed_edges``: True (the judge's rule) makes the five sectors a partition of the circle,
    a bearing on an edge belonging to the head-on or crossing side (0 <= theta_T <= edge is a starboard crossing);
    False (the SB-MPC's rule) makes every edge strict (0 < theta_T < edge, head-on strictly within the half-width),
    so that a target exactly dead ahead that is neither head-on nor overtaken gets NONE.  ``open_region``:
    ``"complement"`` gives the open region of the reference's table the complement of the target's crossing role
    (the target abaft own beam, own ship not ahead of it: own ship takes the complement of the
    target's crossing role), ``"none"`` leaves it NONE.  ``wrap_tolerance_deg``: bearings this close below 360 deg read
    as 0 (:func:`relative_bearing`).
    """

    head_on_half_width_deg: float = 5.0
    stern_sector_edge_deg: float = 112.5
    overtaking_ahead_deg: float = 67.5
    wrap_tolerance_deg: float = 1e-6
    closed_edges: bool = True
    open_region: str = OPEN_REGION_COMPLEMENT

    def __post_init__(self):
        if not 0.0 <= self.head_on_half_width_deg < 90.0:
            raise ValueError("head_on_half_width_deg must be in [0, 90)")
        if not 90.0 <= self.stern_sector_edge_deg < 180.0:
            raise ValueError("stern_sector_edge_deg must be in [90, 180)")
        if not 0.0 < self.overtaking_ahead_deg <= 90.0:
            raise ValueError("overtaking_ahead_deg must be in (0, 90]")
        if not 0.0 <= self.wrap_tolerance_deg < 1.0:
            raise ValueError("wrap_tolerance_deg must be in [0, 1)")
        if self.open_region not in OPEN_REGION_RULES:
            raise ValueError(f"open_region must be one of {OPEN_REGION_RULES}, got {self.open_region!r}")

    @property
    def wrap_tolerance_rad(self) -> float:
        return units.deg_to_rad(self.wrap_tolerance_deg)

    @cached_property
    def _radians(self) -> tuple[float, float, float]:
        return (units.deg_to_rad(self.stern_sector_edge_deg), units.deg_to_rad(self.overtaking_ahead_deg),
                units.deg_to_rad(self.head_on_half_width_deg))


SBMPC_SECTORS = SectorRule(wrap_tolerance_deg=1e-9, closed_edges=False, open_region=OPEN_REGION_NONE)
"""The rule the SB-MPC plans with (its angles come from :class:`~marinetraffic.gnc.avoidance.SbMpcParams`)."""


def planner_sector_codes(theta_t_rad, theta_o_rad, rule: SectorRule, gate=True) -> np.ndarray:
    """The version-1 two-angle sector test the SB-MPC plans with: legacy sector codes (index
    :data:`SECTOR_SITUATIONS`) from the two bearings (theta_T, theta_O) of :func:`encounter_bearings`, precedence
    overtaking, being overtaken, (open region), head-on, crossing (reference ``guidance_colregs.md``, the two-angle
    table).  Per ship, not pairwise consistent: the planner's rule only, never used to judge.  ``gate`` (bool,
    broadcast): where False the code is SECTOR_NONE."""
    theta_t = np.asarray(theta_t_rad, dtype=np.float64)
    theta_o = np.asarray(theta_o_rad, dtype=np.float64)
    gate = np.asarray(gate, dtype=bool)
    if not theta_t.shape == theta_o.shape == gate.shape:
        theta_t, theta_o, gate = np.broadcast_arrays(theta_t, theta_o, gate)
    edge, ahead, head_on = rule._radians
    two_pi = geometry.TWO_PI

    def stern(theta):
        return (theta > edge) & (theta < two_pi - edge)

    def forward(theta):
        return (theta <= ahead) | (theta >= two_pi - ahead)

    if rule.closed_edges:
        def near_ahead(theta):
            return np.abs(geometry.ssa(theta)) <= head_on

        starboard = theta_t <= edge
        port = theta_t >= two_pi - edge
    else:
        def near_ahead(theta):
            return np.abs(geometry.ssa(theta)) < head_on

        starboard = (theta_t > 0.0) & (theta_t < edge)
        port = theta_t > two_pi - edge
    rules = [(stern(theta_o) & forward(theta_t), SECTOR_OVERTAKING),
             (stern(theta_t) & forward(theta_o), SECTOR_BEING_OVERTAKEN)]
    if rule.open_region == OPEN_REGION_COMPLEMENT:
        # The open region: target abaft own beam, own ship not ahead of it -> the complement of the target's
        # crossing role (see the module docstring).
        rules += [(stern(theta_t) & (theta_o <= edge), SECTOR_STAND_ON),
                  (stern(theta_t), SECTOR_GIVE_WAY)]
    rules += [(near_ahead(theta_t) & near_ahead(theta_o), SECTOR_HEAD_ON),
              (starboard, SECTOR_GIVE_WAY),
              (port, SECTOR_STAND_ON)]
    code = np.full(theta_t.shape, SECTOR_NONE, dtype=np.int64)
    undecided = gate.copy()
    for cond, label in rules:
        hit = undecided & cond
        code[hit] = label
        undecided &= ~hit
    return code
