"""COLREG compliance, version "2": every encounter of a ship in a set of tracks, classified by the pair rule and
judged rule by rule with staged thresholds and graded severities.

Works on the generic tracks of :mod:`.tracks` (:func:`judge`), so any trajectory can be judged: an episode record
(:func:`encounters`, through :func:`.tracks.from_record`), another simulator, a sea trial, AIS.  In the manner of
the NTNU/DNV evaluation tools (Woerner 2016, "Quantifying protocol evaluation for autonomous collision avoidance";
Woerner, Benjamin, Novitzky & Leonard 2019, Autonomous Robots 43) and of formalised rule monitors (Krasowski &
Althoff 2021, "Temporal logic formalization of marine traffic rules", CommonOcean), every check is a staged test
whose failure is a :class:`Violation` (rule, severity in (0, 1], time, reason).  Sources of every threshold are
given where it is defined (:class:`ComplianceParams`) and in ``docs/scoring.md`` ("Compliance v2").

Encounters.  For own ship against every other moving ship, over the samples at which both are present, the pair
classifier (:func:`marinetraffic.gnc.colregs.classify_pair`, version 2) decides both ships' situations at once, so
judging A against B and B against A gives complementary roles.  An encounter *starts* at the first sample at which
the risk gate passes and keeps the situation found there for its whole life (the rules assign duties when risk of
collision first exists; a give-way ship does not become stand-on by turning away).  It *ends* when the ships have
passed: the first sample after the start from which TCPA stays <= 0 for ``end_hold_nd``.  Then the same pair may
start a new encounter.  An encounter still open when either ship leaves or the tracks end is *unfinished*: a check
whose deadline had not come (the passing, a late stage not yet reached) is not decided.

Quantities (own ship's L and L/U; course alteration = own heading, unwrapped, minus its heading at the start,
positive to starboard; "CPA" = the sample of least range in the window).  Clearance: hull to hull (the exact
outlines of :mod:`marinetraffic.sim.collision`) when both beams are known, else centre range minus the two half
lengths; in own ship lengths, graded by :data:`.clearance.DEFAULT_BANDS`.  The predicted clearance at a sample is
DCPA minus the two half lengths.  "Risk persists" at a sample: closing (TCPA > 0) with a predicted clearance
below the preferred passing distance.

Checks by rule (``violations`` carry the rule; ``checks`` every outcome, kept or not):

* **8(d)** (every situation, undecided included): the minimum clearance's band.  ``collision`` severity 1,
  ``near-miss`` 0.7-0.9, for every ship; ``close`` 0.4-0.6 for a ship with a duty to act or that manoeuvred
  (a stand-on ship holding course is not charged with the give-way ship's close passing).  An encounter that ends
  in a collision or a near miss is therefore never compliant.
* **8(b)** (every judged situation): readily apparent action (course alteration >= 30 deg or speed halved) when
  a ship with a duty acts; no succession of small alterations: more than ``max_reversals`` reversals of the
  course alteration (turns that reverse by at least ``reversal_deg``: a zig-zag filter) before the CPA is
  chattering; turning through more than ``circling_turn_deg`` is circling.
* **13** overtaking: keeps out of the way, the minimum clearance at least the minimum acceptable band.
* **14** head-on: alters course to starboard (a speed reduction alone is not the head-on manoeuvre), no turn to
  port while the risk persists, passes port to port.  In the Rule 14(c) doubt band both ships are expected to turn
  to starboard and a starboard turn is compliant for both (the port-to-port test is not applied there: a
  starboard-to-starboard geometry in doubt is resolved by both turning to starboard, whatever side results).
* **15** crossing give-way: no turn to port while the risk persists, does not cross ahead of the stand-on ship
  (severity 0.4-0.8, higher the closer ahead).
* **16** early and substantial (every give-way role, head-on included): action is *early* when it starts at a
  range >= ``early_range_L`` and a TCPA >= ``early_tcpa_nd`` (or within ``reaction_time_nd`` of an encounter
  that began later); *late* (severity 0.3-0.5) down to ``late_range_L`` / ``late_tcpa_nd``; below that or never
  *too late* (0.6-0.7).  A give-way ship whose passing was already at the preferred distance needs no action.
* **17(a)(i)** stand-on keeps course (within ``turn_detect_deg``) and speed (within ``hold_speed_change``) while
  the risk persists, until it may act (severity 0.2-0.6 by the size of the deviation).
* **17(a)(ii)** the stand-on ship *may* act once the give-way ship is apparently not taking appropriate action:
  its early-action stage has passed and it has not acted, or its action still leaves a predicted clearance below
  the minimum acceptable.  Its action must not make the passing closer (predicted clearance after the manoeuvre
  below the minimum and smaller than before: severity 0.5).
* **17(b)** the stand-on ship *must* act when collision can no longer be avoided by the give-way ship alone:
  predicted clearance below the near-miss band with TCPA <= ``must_act_tcpa_nd``; holding course and speed from
  then into a near miss or a collision is a violation (0.9; 1 on collision).
* **17(c)** a stand-on ship acting does not turn to port for a vessel on its own port side (0.6).
* **undecided** pairs: only 8(d) judges them (a violation if it fails, else ``not-judged``).

Verdict: ``violation`` when any check failed; ``compliant`` when every check was decided and kept;
``not-judged`` otherwise (undecided pairs without an 8(d) violation, unfinished encounters with pending checks).
Circular moving obstacles (the seed paper's abstract obstacles) are not judged by default
(``judge_circle_targets``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Sequence

import numpy as np

from .. import geometry, units
from ..gnc import colregs, rule_thresholds
from ..gnc.colregs import ColregParams, Situation
from .clearance import DEFAULT_BANDS, PassingBands
from .tracks import ShipTrack, from_record

COMPLIANCE_VERSION = "2"

VERDICT_COMPLIANT = "compliant"
VERDICT_VIOLATION = "violation"
VERDICT_NOT_JUDGED = "not-judged"
VERDICTS = (VERDICT_COMPLIANT, VERDICT_VIOLATION, VERDICT_NOT_JUDGED)
RULES = ("8(b)", "8(d)", "13", "14", "15", "16", "17(a)(i)", "17(a)(ii)", "17(b)", "17(c)")

__all__ = ["COMPLIANCE_VERSION", "VERDICT_COMPLIANT", "VERDICT_VIOLATION", "VERDICT_NOT_JUDGED", "VERDICTS", "RULES",
           "ComplianceParams", "DEFAULT_COMPLIANCE", "Violation", "Check", "EncounterResult", "judge", "encounters"]


@dataclass(frozen=True)
class ComplianceParams:
    """Thresholds of the checks.  A changed default is a new ``version``.

    Angles in degrees, distances in own ship lengths L, times in own L/U (KCS: 230 m, 18.6 s; 1 NM = 8.05 L),
    speed changes as fractions of the speed over ground at the encounter's start.  Version "2":

    * ``turn_detect_deg`` 5: an alteration counts from 5 deg, and a stand-on ship holds course within it (the
      reference ``guidance_colregs.md``: "course change < 5 deg"; Woerner 2016 uses the same order);
    * ``apparent_course_change_deg`` 30, ``apparent_speed_ratio`` 0.5: readily apparent to another vessel
      observing visually or by radar (Rule 8(b)) is taken as an alteration of at least 30 deg or a speed halved
      (issue 10; the figure usually given in guidance on Rule 8(b), which warns that small alterations are not
      apparent by radar, e.g. Cockcroft & Lameijer, *A Guide to the Collision Avoidance Rules*);
    * ``hold_speed_change`` 0.15: a stand-on ship that changes its speed by 15 % has not kept its speed, and a
      give-way ship that slows by 15 % has begun to act;
    * ``reversal_deg`` 5, ``max_reversals`` 2: the course alteration reverses when it swings back by at least
      5 deg; an alteration and its return, plus one correction, are a manoeuvre (2 reversals), more is a
      "succession of small alterations" (Rule 8(b)), the chattering of reactive planners (Kuwata et al. 2014);
    * ``circling_turn_deg`` 390 within ``circling_window_nd`` 40: turning through more than a full round turn plus
      an apparent alteration within 40 L/U (12 min for KCS, which turns a full circle in about 10-15 L/U at full
      rudder) at any time from 40 L/U before the encounter to 40 L/U after its end is circling, not a manoeuvre the
      other ship can read (a single round turn is a manoeuvre some masters use, if rarely);
    * ``early_range_L`` 24, ``early_tcpa_nd`` 16; ``late_range_L`` 12, ``late_tcpa_nd`` 8; ``reaction_time_nd``
      3: early action (Rule 16) starts at 3 NM and 5 min or more for KCS, the range at which masters' standing
      orders expect a give-way ship to have acted in open water, and NTNU's staged evaluator ranges
      (2500/1100/200 m for a 15 m USV, reference) scaled to a ship of hundreds of metres; below 1.5 NM and
      2.5 min it is too late; an encounter that begins closer allows 1 min to react.  With a slow closing speed
      (overtaking) time is what matters: a TCPA of ``tcpa_alone_factor`` (2) times the stage's TCPA meets the
      stage whatever the range (10 min to the CPA for KCS is early at any range);
    * ``must_act_tcpa_nd`` 4: with a predicted clearance below the near-miss band and 4 L/U (75 s for KCS) to
      go, a give-way ship cannot open the passing alone (KCS needs about 3 L of advance and transfer for a
      hard-over turn to take effect; Rule 17(b));
    * ``end_hold_nd`` 5: the ships must keep diverging for 5 L/U before an encounter counts as passed;
    * ``min_target_speed`` 0.05: a target slower than 5 % of own U all the time is not a moving ship.

    The passing distances come from ``bands`` (:data:`.clearance.DEFAULT_BANDS`: preferred 4 L, minimum 2 L,
    near miss 1 L) and the classifier from ``colregs``.
    """

    version: str = COMPLIANCE_VERSION
    colregs: ColregParams = colregs.DEFAULT_PARAMS
    bands: PassingBands = DEFAULT_BANDS
    turn_detect_deg: float = rule_thresholds.TURN_DETECT_DEG
    apparent_course_change_deg: float = 30.0
    apparent_speed_ratio: float = 0.5
    hold_speed_change: float = rule_thresholds.HOLD_SPEED_CHANGE
    reversal_deg: float = 5.0
    max_reversals: int = 2
    circling_turn_deg: float = 390.0
    early_range_L: float = rule_thresholds.EARLY_RANGE_L
    early_tcpa_nd: float = rule_thresholds.EARLY_TCPA_ND
    late_range_L: float = 12.0
    late_tcpa_nd: float = 8.0
    tcpa_alone_factor: float = rule_thresholds.TCPA_ALONE_FACTOR
    circling_window_nd: float = 40.0
    reaction_time_nd: float = 3.0
    must_act_tcpa_nd: float = 4.0
    end_hold_nd: float = 5.0
    min_target_speed: float = 0.05
    judge_circle_targets: bool = False

    def __post_init__(self):
        if not 0.0 < self.turn_detect_deg < self.apparent_course_change_deg < 180.0:
            raise ValueError("need 0 < turn_detect_deg < apparent_course_change_deg < 180")
        for name in ("apparent_speed_ratio", "hold_speed_change"):
            if not 0.0 < getattr(self, name) < 1.0:
                raise ValueError(f"{name} must be in (0, 1)")
        if not (0.0 < self.late_range_L <= self.early_range_L and 0.0 < self.late_tcpa_nd <= self.early_tcpa_nd):
            raise ValueError("need 0 < late_range_L <= early_range_L and 0 < late_tcpa_nd <= early_tcpa_nd")
        for name in ("reversal_deg", "circling_turn_deg", "circling_window_nd", "reaction_time_nd",
                     "must_act_tcpa_nd", "tcpa_alone_factor"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be positive")
        if not (self.max_reversals >= 0 and self.end_hold_nd >= 0.0 and self.min_target_speed >= 0.0):
            raise ValueError("max_reversals, end_hold_nd and min_target_speed must be >= 0")

    def as_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["colregs"] = self.colregs.as_dict()
        out["bands"] = self.bands.as_dict()
        return out


DEFAULT_COMPLIANCE = ComplianceParams()


@dataclass(frozen=True)
class Violation:
    """One breach of one rule: ``severity`` in (0, 1] (1 = collision), at ``time_s``, and why."""

    rule: str
    severity: float
    time_s: float
    reason: str

    def __post_init__(self):
        if self.rule not in RULES:
            raise ValueError(f"unknown rule {self.rule!r}")
        if not 0.0 < self.severity <= 1.0:
            raise ValueError(f"severity must be in (0, 1], got {self.severity}")

    def to_dict(self) -> dict:
        return {"rule": self.rule, "severity": round(float(self.severity), 6), "time_s": _finite(self.time_s),
                "reason": self.reason}


@dataclass(frozen=True)
class Check:
    """One check: ``ok`` True (kept), False (broken: its violation is in the result) or None (not decided)."""

    name: str
    ok: bool | None
    reason: str


@dataclass(frozen=True)
class EncounterResult:
    """One encounter of ``own`` with ``target``: its situation (own ship's, found at the start), window, passing
    and verdict."""

    own: str
    target: str
    situation: str
    doubt: bool
    start_step: int
    end_step: int | None  # None: unfinished
    start_s: float
    cpa_s: float
    min_range_m: float
    min_clearance_L: float
    range_start_L: float
    dcpa_start_L: float
    tcpa_start_nd: float
    checks: tuple[Check, ...]
    violations: tuple[Violation, ...]
    colreg_version: str
    compliance_version: str
    verdict: str = field(init=False)

    def __post_init__(self):
        oks = [c.ok for c in self.checks]
        if self.violations or False in oks:
            verdict = VERDICT_VIOLATION
        elif oks and all(ok is True for ok in oks) and self.situation != Situation.UNDECIDED.value:
            verdict = VERDICT_COMPLIANT
        else:
            verdict = VERDICT_NOT_JUDGED
        object.__setattr__(self, "verdict", verdict)

    @property
    def severity(self) -> float:
        """The largest violation severity (0 when none)."""
        return max((v.severity for v in self.violations), default=0.0)

    @property
    def rules_violated(self) -> tuple[str, ...]:
        return tuple(sorted({v.rule for v in self.violations}, key=RULES.index))

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def to_dict(self) -> dict:
        return {"own": self.own, "target": self.target, "situation": self.situation, "doubt": self.doubt,
                "start_s": _finite(self.start_s), "cpa_s": _finite(self.cpa_s),
                "min_range_m": _finite(self.min_range_m), "min_clearance_L": _finite(self.min_clearance_L),
                "verdict": self.verdict, "severity": round(self.severity, 6),
                "violations": [v.to_dict() for v in self.violations],
                "start_step": self.start_step, "end_step": self.end_step, "finished": self.end_step is not None,
                "range_start_L": _finite(self.range_start_L), "dcpa_start_L": _finite(self.dcpa_start_L),
                "tcpa_start_nd": _finite(self.tcpa_start_nd),
                "checks": [{"name": c.name, "ok": c.ok, "reason": c.reason} for c in self.checks],
                "colreg_version": self.colreg_version, "compliance_version": self.compliance_version}


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


# ---- encounters ---------------------------------------------------------------------------------------------------

def encounters(record, agent: str, params: ComplianceParams = DEFAULT_COMPLIANCE) -> list[EncounterResult]:
    """Every encounter of ``agent`` in an episode record: ``judge(from_record(record), agent, params)``."""
    return judge(from_record(record), agent, params)


def judge(tracks: Sequence[ShipTrack], own: str | None = None,
          params: ComplianceParams = DEFAULT_COMPLIANCE) -> list[EncounterResult]:
    """Every encounter of ``own`` (None: of every ship in turn) with every other moving ship, judged (module
    docstring).  Sorted by own ship (track order), start sample, then target order."""
    tracks = list(tracks)
    names = [t.name for t in tracks]
    if len(set(names)) != len(names):
        raise ValueError(f"track names must be unique, got {names}")
    if own is not None and own not in names:
        raise ValueError(f"no track named {own!r}; tracks: {names}")
    for t in tracks[1:]:
        if t.t_s.shape != tracks[0].t_s.shape or not np.array_equal(t.t_s, tracks[0].t_s):
            raise ValueError(f"track {t.name!r} is not on the shared time base")
    owners = [t for t in tracks if t.name == own] if own is not None else [
        t for t in tracks if not t.is_circle or params.judge_circle_targets]
    out = []
    for o in owners:
        found = []
        for j, tg in enumerate(tracks):
            if tg is o or tg.is_circle and not params.judge_circle_targets or not _moves(tg, o, params):
                continue
            found += [(r.start_step, j, r) for r in _pair_encounters(o, tg, params)]
        out += [r for *_, r in sorted(found, key=lambda x: (x[0], x[1]))]
    return out


def _moves(target: ShipTrack, own: ShipTrack, params: ComplianceParams) -> bool:
    v = target.vel_mps[target.present]
    return bool(v.size) and bool(np.nanmax(np.hypot(v[:, 0], v[:, 1])) > params.min_target_speed * own.speed_mps)


def _windows(code: np.ndarray, tcpa_s: np.ndarray, t_s: np.ndarray, hold_s: float):
    """(start, end or None) of every encounter: start at a classified sample, end at the first sample from which
    TCPA stays <= 0 for ``hold_s`` (or to the end of the series)."""
    out = []
    k, n = 0, code.shape[0]
    while k < n:
        if code[k] == colregs.NONE:
            k += 1
            continue
        start, end, j = k, None, k + 1
        while j < n:
            if tcpa_s[j] <= 0.0:
                m = j
                while m < n and tcpa_s[m] <= 0.0 and t_s[m] - t_s[j] < hold_s:
                    m += 1
                if m == n or tcpa_s[m] <= 0.0:
                    end = j
                    break
                j = m
            j += 1
        out.append((start, end))
        if end is None:
            break
        k = end + 1
    return out


def _hull_clearance_m(own: ShipTrack, tg: ShipTrack, idx: np.ndarray, rng_m: np.ndarray, bound_m: float):
    """Clearance (m) at the samples ``idx``: hull to hull when both beams are known (exactly only where the
    centre-range lower bound is below ``bound_m``: elsewhere the bound, which then exceeds every band), else
    centre range minus the half lengths; 0 at contact."""
    half = 0.5 * (own.length_m + tg.length_m)
    out = np.maximum(rng_m - half, 0.0)
    if own.beam_m is None or tg.beam_m is None:
        return out
    from ..sim.collision import CollisionWorld

    world = CollisionWorld()
    near = np.flatnonzero(out < bound_m)
    length = np.array([own.length_m, tg.length_m])
    beam = np.array([own.beam_m, tg.beam_m])
    for j in near:
        k = idx[j]
        c = world.clearance(np.array([own.pos_m[k, 0], tg.pos_m[k, 0]]), np.array([own.pos_m[k, 1], tg.pos_m[k, 1]]),
                            np.array([own.heading_rad[k], tg.heading_rad[k]]), length, beam)
        out[j] = max(float(c.ship[0, 1]), 0.0)
    return out


def _pair_encounters(own: ShipTrack, tg: ShipTrack, params: ComplianceParams) -> list[EncounterResult]:
    idx = np.flatnonzero(own.present & tg.present)
    if idx.size == 0:
        return []
    p = colregs.classify_pair(own.pos_m[idx], own.vel_mps[idx], own.heading_rad[idx], tg.pos_m[idx],
                              tg.vel_mps[idx], tg.heading_rad[idx], length_a_m=own.length_m,
                              speed_a_mps=own.speed_mps, length_b_m=tg.length_m, speed_b_mps=tg.speed_mps,
                              params=params.colregs)
    t = own.t_s[idx]
    T = own.length_m / own.speed_mps
    windows = _windows(p.code_a, p.tcpa_s, t, params.end_hold_nd * T)
    if not windows:
        return []
    clear = _hull_clearance_m(own, tg, idx, p.range_m, 2.0 * params.bands.preferred_L * own.length_m)
    return [_Judgement(own, tg, idx, p, clear, s, e, params).result() for s, e in windows]


# ---- the checks of one encounter -------------------------------------------------------------------------------------

def _zigzag_reversals(h: np.ndarray, hysteresis: float) -> list[int]:
    """Indices at which the unwrapped heading ``h`` reverses its direction of turn after a swing of at least
    ``hysteresis`` (rad) each way: a zig-zag filter, blind to wiggles smaller than the hysteresis."""
    out = []
    if h.size < 2:
        return out
    direction = 0
    extreme, k_ext = h[0], 0
    for k in range(1, h.size):
        x = h[k]
        if direction >= 0 and x > extreme or direction <= 0 and x < extreme:
            if direction == 0 and abs(x - h[0]) >= hysteresis:
                direction = 1 if x > h[0] else -1
            extreme, k_ext = x, k
            continue
        if direction != 0 and abs(x - extreme) >= hysteresis:
            out.append(k_ext)
            direction = -direction
            extreme, k_ext = x, k
        elif direction == 0 and abs(x - h[0]) >= hysteresis:
            direction = 1 if x > h[0] else -1
            extreme, k_ext = x, k
    return out


class _Judgement:
    """One encounter's quantities over its window, and its checks."""

    def __init__(self, own: ShipTrack, tg: ShipTrack, idx, pair, clear_m, start: int, stop: int | None,
                 params: ComplianceParams):
        self.own, self.tg, self.params = own, tg, params
        self.L = own.length_m
        self.T = own.length_m / own.speed_mps
        self.half = 0.5 * (own.length_m + tg.length_m)
        self.start, self.stop = start, stop
        self.passed = stop is not None
        last = stop if stop is not None else idx.size - 1
        w = slice(start, last + 1)
        self.k = idx[w]  # track samples of the window
        self.t = own.t_s[self.k]
        self.code = int(pair.code_a[start])
        self.situation = colregs.SITUATIONS[self.code]
        self.doubt = bool(pair.doubt[start])
        self.theta = pair.theta_ab_rad[w]
        self.rng = pair.range_m[w]
        self.dcpa = pair.dcpa_m[w]
        self.tcpa = pair.tcpa_s[w]
        self.clear_L = clear_m[w] / self.L
        self.pred_L = (self.dcpa - self.half) / self.L  # predicted clearance with present motions
        self.h = np.unwrap(own.heading_rad[self.k])
        self.dpsi = self.h - self.h[0]  # + starboard, unwrapped
        v = own.vel_mps[self.k]
        self.speed = np.hypot(v[:, 0], v[:, 1])
        self.speed0 = max(float(self.speed[0]), 1e-9)
        th = np.unwrap(tg.heading_rad[self.k])
        self.t_dpsi = th - th[0]
        tv = tg.vel_mps[self.k]
        self.t_speed = np.hypot(tv[:, 0], tv[:, 1])
        self.j_cpa = int(np.argmin(self.rng))
        self.min_clear_L = float(self.clear_L.min())
        self.band = params.bands.band(self.min_clear_L)
        self.checks: list[Check] = []
        self.violations: list[Violation] = []

    # helpers -------------------------------------------------------------------------------------------------
    def _rad(self, deg: float) -> float:
        return units.deg_to_rad(deg)

    def _deg(self, rad) -> float:
        return float(units.rad_to_deg(rad))

    def _at(self, j: int) -> str:
        return (f"t = {self.t[j]:.0f} s, range {self.rng[j] / self.L:.1f} L, TCPA {self.tcpa[j] / self.T:.1f} L/U")

    def _ok(self, name: str, reason: str):
        self.checks.append(Check(name, True, reason))

    def _pending(self, name: str, reason: str):
        self.checks.append(Check(name, None, reason))

    def _fail(self, name: str, rule: str, severity: float, j: int, reason: str):
        self.checks.append(Check(name, False, reason))
        self.violations.append(Violation(rule, float(min(max(severity, 1e-6), 1.0)), float(self.t[j]), reason))

    def _risk(self, j: int) -> bool:
        return bool(self.tcpa[j] > 0.0 and self.pred_L[j] < self.params.bands.preferred_L)

    def _swing_start(self, j: int, sign: float) -> int:
        while j > 0 and sign * (self.dpsi[j] - self.dpsi[j - 1]) > 0.0:
            j -= 1
        return j

    def _onset(self, j: int, turned: bool) -> int:
        """Where the manoeuvre that shows at offset ``j`` began: the start of the swing (a turn) or of the speed
        change, before which own motion was still the one the other ship planned around."""
        if turned:
            return self._swing_start(j, 1.0 if self.dpsi[j] >= 0.0 else -1.0)
        sign = 1.0 if self.speed[j] >= self.speed0 else -1.0
        while j > 0 and sign * (self.speed[j] - self.speed[j - 1]) > 0.0:
            j -= 1
        return j

    def _counts(self, j: int, sign: float) -> bool:
        """A deviation at ``j`` counts while the risk persists there, or persisted when the swing that led to it
        began: a ship resuming its track after a safe passing is not manoeuvring for the target; one whose swing
        brings the risk back, or began before the risk was resolved, is."""
        return self._risk(j) or self._risk(self._swing_start(j, sign))

    def _action(self, dpsi, speed, j_from: int = 0) -> int | None:
        """First offset >= ``j_from`` at which a ship has begun to act: course altered by ``turn_detect_deg`` or
        speed changed by ``hold_speed_change`` (relative to offset ``j_from``)."""
        p = self.params
        d = np.abs(dpsi[j_from:] - dpsi[j_from])
        s0 = max(float(speed[j_from]), 1e-9)
        hit = np.flatnonzero((d >= self._rad(p.turn_detect_deg)) | (np.abs(speed[j_from:] / s0 - 1.0)
                                                                    >= p.hold_speed_change))
        return j_from + int(hit[0]) if hit.size else None

    def _stage(self, j: int, range_L: float, tcpa_nd: float, of_target: bool = False) -> bool:
        """At offset ``j`` the encounter is still at or before a stage: range and TCPA both at least the stage's,
        or TCPA alone at least ``tcpa_alone_factor`` times the stage's; in own ship's units, or the target's
        (``of_target``: the give-way ship's deadline, when own ship stands on)."""
        p = self.params
        L, T = (self.tg.length_m, self.tg.length_m / self.tg.speed_mps) if of_target else (self.L, self.T)
        tc = self.tcpa[j] / T
        return bool(self.rng[j] >= range_L * L and tc >= tcpa_nd or tc >= p.tcpa_alone_factor * tcpa_nd)

    def _in_time(self, j: int, of_target: bool = False) -> bool:
        """At offset ``j`` the ship (own, or the target) is still in its early stage."""
        return self._stage(j, self.params.early_range_L, self.params.early_tcpa_nd, of_target)

    def _late_reached(self) -> bool:
        """The window reached the too-late stage (or the passing): a missing action is then decided."""
        p = self.params
        if self.passed or self.j_cpa < self.rng.size - 1:
            return True
        j = self.rng.size - 1
        return bool(self.rng[j] < p.late_range_L * self.L or self.tcpa[j] < p.late_tcpa_nd * self.T)

    # the result ------------------------------------------------------------------------------------------------
    def result(self) -> EncounterResult:
        role = self.situation.own_role
        self.rule_8d(duty=role in ("give-way", "both", "undecided"))
        if self.situation != Situation.UNDECIDED:
            self.rule_8b_manner()
            if role in ("give-way", "both"):
                self.give_way()
            else:
                self.stand_on()
        j_cpa = self.j_cpa
        return EncounterResult(
            own=self.own.name, target=self.tg.name, situation=self.situation.value, doubt=self.doubt,
            start_step=int(self.k[0]), end_step=None if self.stop is None else int(self.k[-1]),
            start_s=float(self.t[0]), cpa_s=float(self.t[j_cpa]), min_range_m=float(self.rng.min()),
            min_clearance_L=self.min_clear_L, range_start_L=float(self.rng[0] / self.L),
            dcpa_start_L=float(self.dcpa[0] / self.L), tcpa_start_nd=float(self.tcpa[0] / self.T),
            checks=tuple(self.checks), violations=tuple(self.violations),
            colreg_version=self.params.colregs.version, compliance_version=self.params.version)

    # Rule 8 ------------------------------------------------------------------------------------------------------
    def rule_8d(self, duty: bool):
        b = self.params.bands
        c = self.min_clear_L
        j = int(np.argmin(self.clear_L))
        what = f"minimum clearance {c:.2f} L ({self.band}) at {self._at(j)}"
        if self.band == "collision":
            self._fail("8(d) safe distance", "8(d)", 1.0, j, f"collision: {what}")
        elif self.band == "near-miss":
            self._fail("8(d) safe distance", "8(d)", 0.7 + 0.2 * (1.0 - c / b.near_miss_L), j, f"near miss: {what}")
        elif self.band == "close" and duty:
            frac = (b.minimum_L - c) / (b.minimum_L - b.near_miss_L)
            self._fail("8(d) safe distance", "8(d)", 0.4 + 0.2 * frac, j,
                       f"passed closer than the minimum acceptable {b.minimum_L:g} L: {what}")
        elif not self.passed:
            self._pending("8(d) safe distance", f"not passed yet; so far {what}")
        else:
            self._ok("8(d) safe distance", what if self.band != "close" else
                     f"{what}; the stand-on ship is not charged with the give-way ship's passing (its own "
                     f"manoeuvres answer to Rule 17)")

    def rule_8b_manner(self):
        p = self.params
        end = self.j_cpa + 1
        rev = _zigzag_reversals(self.h[:end], self._rad(p.reversal_deg))
        if len(rev) > p.max_reversals:
            j = rev[p.max_reversals]
            self._fail("8(b) no succession of small alterations", "8(b)",
                       min(0.6, 0.2 + 0.1 * (len(rev) - p.max_reversals)), j,
                       f"{len(rev)} reversals of the course alteration (>= {p.reversal_deg:g} deg each) before the "
                       f"closest approach, more than {p.max_reversals}: chattering")
        else:
            self._ok("8(b) no succession of small alterations", f"{len(rev)} reversals of the course alteration")
        turned, when = self._largest_turn()
        if self._deg(turned) > p.circling_turn_deg:
            j = int(min(np.searchsorted(self.t, when), self.t.size - 1))
            self._fail("8(b) no circling", "8(b)", 0.6, j,
                       f"turned through {self._deg(turned):.0f} deg within {p.circling_window_nd:g} L/U (by "
                       f"t = {when:.0f} s), more than {p.circling_turn_deg:g} deg: circling")
        else:
            self._ok("8(b) no circling", f"largest turn within {p.circling_window_nd:g} L/U: "
                                         f"{self._deg(turned):.0f} deg")

    def _largest_turn(self) -> tuple[float, float]:
        """The largest heading change (rad, unwrapped, max - min) of own ship within any ``circling_window_nd``
        from one window before the encounter's start to one window after its end (a ship whose circle happens to
        point it away, ending the encounter early, is still circling); and when it ended."""
        own = self.own
        span = self.params.circling_window_nd * self.T
        sel = own.present & (own.t_s >= self.t[0] - span) & (own.t_s <= self.t[-1] + span)
        ts, h = own.t_s[sel], np.unwrap(own.heading_rad[sel])
        best, when = 0.0, float(self.t[0])
        lo = np.searchsorted(ts, ts - span)
        for k in range(ts.size):
            seg = h[lo[k]:k + 1]
            d = float(seg.max() - seg.min())
            if d > best:
                best, when = d, float(ts[k])
        return best, when

    # give-way: 13, 14, 15, 16, 8(b) apparent ---------------------------------------------------------------------
    def give_way(self):
        p, b = self.params, self.params.bands
        sit = self.situation
        head_on = sit == Situation.HEAD_ON
        before = slice(0, self.j_cpa + 1)
        needs = self.pred_L[0] < b.preferred_L or self.min_clear_L < b.preferred_L
        j_act = self._action(self.dpsi[before], self.speed[before])
        rule_act = "14" if head_on else "13" if sit == Situation.OVERTAKING else "16"
        if not needs:
            self._ok("16 early and substantial", f"no action needed: predicted clearance {self.pred_L[0]:.1f} L at "
                                                 f"the start and {self.min_clear_L:.1f} L achieved, both >= "
                                                 f"{b.preferred_L:g} L")
        elif j_act is None:
            if not self._late_reached():
                self._pending("16 early and substantial", "no action yet when the tracks ended")
            else:
                j = self.j_cpa
                self._fail("16 early and substantial", rule_act, 0.7, j,
                           f"no action to keep out of the way before the closest approach ({self._at(j)})")
        else:
            self._early(j_act)
            self._apparent(before, head_on)
        if head_on:
            self._no_port_turn("14", 0.6, "14 no turn to port")
            if needs and j_act is not None:
                best = float(self.dpsi[before].max())
                if best < self._rad(p.turn_detect_deg):
                    self._fail("14 alters to starboard", "14", 0.4, j_act,
                               f"did not alter course to starboard (Rule 14(a)): largest alteration to "
                               f"starboard {self._deg(max(best, 0.0)):.0f} deg")
                else:
                    self._ok("14 alters to starboard", f"altered {self._deg(best):.0f} deg to starboard")
            if not self.doubt:
                self._port_to_port()
        elif sit == Situation.CROSSING_GIVE_WAY:
            self._no_port_turn("15", 0.5, "15 no turn to port")
            self._passes_astern()
        else:  # overtaking
            if self.min_clear_L >= b.minimum_L:
                if self.passed:
                    self._ok("13 keeps out of the way", f"minimum clearance {self.min_clear_L:.1f} L >= "
                                                         f"{b.minimum_L:g} L")
                else:
                    self._pending("13 keeps out of the way", "the overtaking had not finished")
            else:
                j = int(np.argmin(self.clear_L))
                self._fail("13 keeps out of the way", "13", 0.5, j, f"came within {self.min_clear_L:.2f} L "
                                                                     f"(< {b.minimum_L:g} L) of the ship overtaken")

    def _early(self, j: int):
        p = self.params
        r, tc = self.rng[j] / self.L, self.tcpa[j] / self.T
        since = (self.t[j] - self.t[0]) / self.T
        where = f"action began at {self._at(j)}"
        if self._in_time(j) or since <= p.reaction_time_nd:
            self._ok("16 early and substantial", where if self._in_time(j)
                     else f"{where}, {since:.1f} L/U after the encounter began")
        elif self._stage(j, p.late_range_L, p.late_tcpa_nd):
            # graded by how far into the late stage, in TCPA: 0.3 at its start, 0.5 at its end
            short = (p.early_tcpa_nd - tc) / (p.early_tcpa_nd - p.late_tcpa_nd) if p.early_tcpa_nd > p.late_tcpa_nd \
                else 1.0
            self._fail("16 early and substantial", "16", 0.3 + 0.2 * min(max(short, 0.0), 1.0), j,
                       f"late: {where} (early: >= {p.early_range_L:g} L and >= {p.early_tcpa_nd:g} L/U)")
        else:
            self._fail("16 early and substantial", "16", 0.6, j,
                       f"too late: {where} (late stage ends at {p.late_range_L:g} L / {p.late_tcpa_nd:g} L/U)")

    def _apparent(self, before: slice, starboard_only: bool):
        p = self.params
        alt = self.dpsi[before]
        best = float(np.abs(alt).max())  # the direction is the rules' own checks (14, 15)
        ratio = float(self.speed[before].min()) / self.speed0
        if self._deg(best) >= p.apparent_course_change_deg:
            self._ok("8(b) readily apparent", f"altered course {self._deg(best):.0f} deg "
                                              f"(>= {p.apparent_course_change_deg:g})")
        elif ratio <= p.apparent_speed_ratio:
            self._ok("8(b) readily apparent", f"reduced speed to {100 * ratio:.0f} % of its speed")
        else:
            short = 1.0 - max(self._deg(max(best, 0.0)) / p.apparent_course_change_deg,
                              (1.0 - ratio) / (1.0 - p.apparent_speed_ratio))
            j = int(np.argmax(np.abs(alt))) if best > 0 else 0
            self._fail("8(b) readily apparent", "8(b)", 0.2 + 0.3 * min(max(short, 0.0), 1.0), j,
                       f"action not readily apparent: largest alteration {self._deg(max(best, 0.0)):.0f} deg "
                       f"(< {p.apparent_course_change_deg:g}), speed down to {100 * ratio:.0f} % "
                       f"(> {100 * p.apparent_speed_ratio:g} %)")

    def _no_port_turn(self, rule: str, severity: float, name: str):
        lim = self._rad(self.params.turn_detect_deg)
        seg = self.dpsi[:self.j_cpa + 1]
        bad = [int(j) for j in np.flatnonzero(seg <= -lim) if self._counts(int(j), -1.0)]
        if bad:
            j = bad[0]
            worst = self._deg(-seg[bad].min())
            self._fail(name, rule, severity, j, f"altered course {worst:.0f} deg to port while the risk persisted "
                                                f"(from {self._at(j)})")
        else:
            self._ok(name, f"largest alteration to port {self._deg(max(-float(seg.min()), 0.0)):.0f} deg while "
                           f"the risk persisted: none counted")

    def _port_to_port(self):
        if not self.passed:
            self._pending("14 port to port", "not passed yet")
            return
        side = geometry.ssa(float(self.theta[self.j_cpa]))
        brg = self._deg(geometry.wrap_2pi(float(self.theta[self.j_cpa])))
        if side < 0.0:
            self._ok("14 port to port", f"passed port to port (target at {brg:.0f} deg relative at the CPA)")
        else:
            self._fail("14 port to port", "14", 0.5, self.j_cpa,
                       f"passed starboard to starboard (target at {brg:.0f} deg relative at the CPA)")

    def _passes_astern(self):
        """Own ship's crossing of the stand-on ship's track line (through it along its heading): astern when the
        longitudinal offset in the stand-on ship's frame is negative where the lateral offset changes sign."""
        b = self.params.bands
        d = self.own.pos_m[self.k] - self.tg.pos_m[self.k]
        lon, lat = geometry.earth_to_body(d[:, 0], d[:, 1], self.tg.heading_rad[self.k])
        flips = np.flatnonzero(np.sign(lat[1:]) != np.sign(lat[:-1]))
        if flips.size == 0:
            if self.passed:
                self._ok("15 does not cross ahead", "never crossed the stand-on ship's track")
            else:
                self._pending("15 does not cross ahead", "had not crossed the stand-on ship's track yet")
            return
        j = int(flips[0])
        a = lat[j] / (lat[j] - lat[j + 1]) if lat[j] != lat[j + 1] else 0.0
        x = float(lon[j] + a * (lon[j + 1] - lon[j])) / self.L
        half = 0.5 * self.tg.length_m / self.L  # the stand-on ship's bow and stern, from its centre
        if x < -half:
            self._ok("15 does not cross ahead", f"crossed the stand-on ship's track {-x - half:.1f} L astern of it")
        elif x <= half:
            # own ship's centre crossed the line through the other's hull: a contact, which 8(d) judges; which end
            # it "crossed" would be decided by rounding (the same heading written as -90 or 270 deg)
            self._ok("15 does not cross ahead", "crossed the stand-on ship's track through its hull (a contact, "
                                                "judged under 8(d))")
        else:
            ahead = x - half
            sev = 0.4 + 0.4 * min(max(1.0 - ahead / b.preferred_L, 0.0), 1.0)
            self._fail("15 does not cross ahead", "15", sev, j,
                       f"crossed ahead of the stand-on ship, {ahead:.1f} L ahead of its bow (t = {self.t[j]:.0f} s)")

    # stand-on: 17 ------------------------------------------------------------------------------------------------
    def _give_way_failing(self, j: int) -> bool:
        """Rule 17(a)(ii): at offset ``j`` it is apparent that the give-way ship is not taking appropriate action:
        its early stage has passed, and it has not acted or its action leaves a predicted clearance below the
        minimum acceptable."""
        if self._in_time(j, of_target=True):
            return False
        acted = self._action(self.t_dpsi[:j + 1], self.t_speed[:j + 1]) is not None
        return (not acted) or bool(self.pred_L[j] < self.params.bands.minimum_L)

    def stand_on(self):
        p, b = self.params, self.params.bands
        before = slice(0, self.j_cpa + 1)
        turned = np.abs(self.dpsi[before]) >= self._rad(p.turn_detect_deg)
        dv = np.abs(self.speed[before] / self.speed0 - 1.0)
        sped = dv >= p.hold_speed_change
        counted = [int(j) for j in np.flatnonzero(turned | sped)
                   if (self._counts(int(j), 1.0 if self.dpsi[j] >= 0.0 else -1.0) if turned[j] else self._risk(int(j)))]
        first = counted[0] if counted else None
        onset = None if first is None else self._onset(first, bool(turned[first]))
        if first is None:
            if self.passed or self._late_reached():
                self._ok("17(a)(i) keeps course and speed", f"held course (within {p.turn_detect_deg:g} deg) and "
                                                            f"speed (within {100 * p.hold_speed_change:g} %)")
            else:
                self._pending("17(a)(i) keeps course and speed", "held so far; not passed yet")
        elif self._give_way_failing(onset):
            self._ok("17(a)(i) keeps course and speed", f"held until the give-way ship was apparently not taking "
                                                        f"appropriate action; acted at {self._at(onset)} "
                                                        f"(Rule 17(a)(ii))")
            self._own_action_not_closer(onset)
        else:
            early = [j for j in counted if not self._give_way_failing(self._onset(j, bool(turned[j])))]
            dev = max(max(self._deg(abs(self.dpsi[j])) / p.apparent_course_change_deg,
                          dv[j] / (1 - p.apparent_speed_ratio)) for j in early)
            what = (f"altered course {self._deg(abs(self.dpsi[first])):.0f} deg" if turned[first]
                    else f"changed speed {100 * dv[first]:.0f} %")
            self._fail("17(a)(i) keeps course and speed", "17(a)(i)", 0.2 + 0.4 * min(dev, 1.0), onset,
                       f"{what} from {self._at(onset)} while the give-way ship was still expected to act")
        self._no_port_turn_for_port_vessel()
        self._must_act()

    def _own_action_not_closer(self, j: int):
        """Rule 17(a)(ii): the stand-on ship's own manoeuvre must not make the passing closer."""
        b = self.params.bands
        horizon = self.t[j] + self.params.reaction_time_nd * self.T
        k = int(np.searchsorted(self.t, horizon))
        k = min(k, self.j_cpa)
        if k <= j:
            self._ok("17(a)(ii) action does not close the passing", "acted at the closest approach")
            return
        if self.pred_L[k] < b.minimum_L and self.pred_L[k] < self.pred_L[j] and self.tcpa[k] > 0.0:
            self._fail("17(a)(ii) action does not close the passing", "17(a)(ii)", 0.5, k,
                       f"its manoeuvre reduced the predicted clearance from {self.pred_L[j]:.1f} L to "
                       f"{self.pred_L[k]:.1f} L")
        else:
            self._ok("17(a)(ii) action does not close the passing",
                     f"predicted clearance {self.pred_L[j]:.1f} L -> {self.pred_L[k]:.1f} L")

    def _no_port_turn_for_port_vessel(self):
        """Rule 17(c): no alteration to port for a vessel on own port side."""
        lim = self._rad(self.params.turn_detect_deg)
        seg = self.dpsi[:self.j_cpa + 1]
        on_port = geometry.ssa(self.theta[:self.j_cpa + 1]) < 0.0
        # only while the stand-on ship may act (before that, any alteration is Rule 17(a)(i)'s)
        bad = [int(j) for j in np.flatnonzero((seg <= -lim) & on_port)
               if self._counts(int(j), -1.0) and self._give_way_failing(self._swing_start(int(j), -1.0))]
        if bad:
            j = bad[0]
            self._fail("17(c) no port turn for a vessel to port", "17(c)", 0.6, j,
                       f"altered course {self._deg(-seg[bad].min()):.0f} deg to port for a vessel on own port side "
                       f"(from {self._at(j)})")
        else:
            self._ok("17(c) no port turn for a vessel to port", "no alteration to port for a vessel on the port side")

    def _must_act(self):
        """Rule 17(b): from the moment the give-way ship alone can no longer avoid collision, the stand-on ship
        must act; holding course and speed from there into a near miss or a collision is a violation."""
        p, b = self.params, self.params.bands
        end = self.j_cpa + 1
        hit = np.flatnonzero((self.tcpa[:end] > 0.0) & (self.tcpa[:end] <= p.must_act_tcpa_nd * self.T)
                             & (self.pred_L[:end] < b.near_miss_L))
        if hit.size == 0:
            if self.passed or self._late_reached():
                self._ok("17(b) acts when collision cannot be avoided by the give-way ship alone",
                         "no such moment arose")
            else:
                self._pending("17(b) acts when collision cannot be avoided by the give-way ship alone",
                              "not passed yet")
            return
        j = int(hit[0])
        acted = self._action(self.dpsi[:end], self.speed[:end], j) is not None
        if acted:
            self._ok("17(b) acts when collision cannot be avoided by the give-way ship alone",
                     f"acted after {self._at(j)}")
        elif self.band in ("near-miss", "collision"):
            sev = 1.0 if self.band == "collision" else 0.9
            self._fail("17(b) acts when collision cannot be avoided by the give-way ship alone", "17(b)", sev, j,
                       f"held course and speed into a {self.band} from {self._at(j)} (predicted clearance "
                       f"{self.pred_L[j]:.2f} L)")
        else:
            self._ok("17(b) acts when collision cannot be avoided by the give-way ship alone",
                     f"held on from {self._at(j)}, and the give-way ship's late action cleared it")
