"""Training-reward terms for COLREG Rules 14, 15, 17(c) and 8(b), all off by default: a charge on turning to port
while the own ship has a give-way duty (``PPOConfig.port_turn_weight``, :func:`port_turn_charge`), a charge on the
course alteration to port held since a head-on or crossing encounter's onset (``PPOConfig.port_alteration_weight``,
:class:`PortAlterationCharge`: why a second term, in the comment above it), and a charge on a give-way alteration
short of readily apparent (``PPOConfig.apparent_alteration_weight``, :class:`ApparentAlterationCharge`).

Compliance v2 (:mod:`marinetraffic.evaluation.compliance`) fails a head-on (Rule 14) or crossing give-way (Rule 15)
encounter in which the own ship turns to port while the risk persists; the shipped ``ppo`` complies in 18 % of its
public-v3 encounters (SB-MPC 63 %), and the env's reward says nothing of which way to turn.  This term charges
each step ``weight * max(0, -r')`` (r' the observed yaw rate r L / U, negative = turning to port, the compliance
module's sign: course alteration positive to starboard) on the steps where at least one present neighbour puts the
own ship in ``head-on`` or ``crossing-give-way``.  It charges the course change the judge sees, not the rudder
command (the yaw rate lags the rudder by a few steps; the discount carries the charge back).  It is not a drain
that ending the episode stops (the pitfall of a per-step clearance charge, :mod:`.shaping`): holding course or
turning to starboard costs nothing.

The situation is the judge's own classifier, :func:`marinetraffic.gnc.colregs.classify_pair` (version 2: its
sectors, head-on band, Rule 14(c) doubt band and risk gate), applied to what the ``neighbours`` observation holds,
in the observer's body frame (x forward, y starboard, so own heading 0, clockwise angles as the classifier's x
north / y east), in own units (L = 1, U = 1):

* own ship: at the origin, heading 0, velocity (u', v') (the observed body-frame velocity), length 1, speed 1;
* neighbour: position (x_rel, y_rel), velocity (u' + vx_rel, v' + vy_rel); its heading is taken as its course over
  ground (the observation has no heading of other ships; they differ by the drift angle, a few degrees), its length
  as twice its ``size`` (a ship's size is its half length) and its design speed as its present speed (the pair
  units take the larger ship's L / U; a floor of ``MOVING_SPEED_U`` keeps it finite).
* a neighbour slower than ``MOVING_SPEED_U`` over ground is a static body (static circles and the bounding circles
  of polygons are observed with velocity minus the own ship's): no encounter.  Moving circular obstacles (the
  paper's distributions) cannot be told from ships in the observation and are treated as ships; the judge does
  not judge them, so the term errs towards a starboard turn there, which no rule forbids.
"""

from __future__ import annotations

import numpy as np

from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES
from marinetraffic.evaluation.clearance import DEFAULT_BANDS
from marinetraffic.gnc import colregs, rule_thresholds

from .shaping import OWN_HALF_LENGTH_L, neighbour_rows

MOVING_SPEED_U = 0.05
"""Below this speed over ground (in own U) a neighbour is a static body."""
GIVE_WAY_CODES = (colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY)
"""Own-ship situations with a duty to keep out of the way by turning to starboard (Rules 14, 15)."""

_R, _U, _V = (OWN_NAMES.index(c) for c in ("r", "u", "v"))
_X, _Y, _VX, _VY, _SIZE, _PRESENT = (NEIGHBOUR_NAMES.index(c)
                                     for c in ("x_rel", "y_rel", "vx_rel", "vy_rel", "size", "present"))


def observed_situations(obs: np.ndarray, *, persisting_only: bool = False) -> np.ndarray:
    """(n, k) own-ship situation codes (:data:`marinetraffic.gnc.colregs.SITUATIONS` indices) against each
    neighbour row of (n, 7 + 7 k) ``neighbours`` observations, by :func:`colregs.classify_pair` on the observed
    geometry (module docstring); ``colregs.NONE`` for padding rows and static bodies.  ``persisting_only``: also
    ``NONE`` where the risk no longer persists in the judge's sense (compliance v2: closing, TCPA > 0, with a
    predicted clearance DCPA - both half lengths below the preferred passing distance, 4 L)."""
    rows = neighbour_rows(obs)
    obs = np.asarray(obs, dtype=np.float64)
    n, k, _ = rows.shape
    own_vel = np.stack([obs[:, _U], obs[:, _V]], axis=1)  # (n, 2)
    pos_b = rows[:, :, [_X, _Y]]
    vel_b = own_vel[:, None, :] + rows[:, :, [_VX, _VY]]
    speed_b = np.hypot(vel_b[..., 0], vel_b[..., 1])
    moving = (rows[:, :, _PRESENT] > 0.5) & (speed_b >= MOVING_SPEED_U)
    codes = np.full((n, k), colregs.NONE, dtype=np.int64)
    if not moving.any():
        return codes
    own_vel_k = np.broadcast_to(own_vel[:, None, :], (n, k, 2))[moving]
    result = colregs.classify_pair(
        np.zeros_like(own_vel_k), own_vel_k, 0.0, pos_b[moving], vel_b[moving],
        np.arctan2(vel_b[..., 1], vel_b[..., 0])[moving],
        length_a_m=1.0, speed_a_mps=1.0, length_b_m=np.maximum(2.0 * rows[:, :, _SIZE][moving], 1e-6),
        speed_b_mps=np.maximum(speed_b[moving], MOVING_SPEED_U))
    code = result.code_a
    if persisting_only:
        predicted_L = result.dcpa_m - OWN_HALF_LENGTH_L - rows[:, :, _SIZE][moving]
        persists = (result.tcpa_s > 0.0) & (predicted_L < DEFAULT_BANDS.preferred_L)
        code = np.where(persists, code, colregs.NONE)
    codes[moving] = code
    return codes


def give_way_duty(obs: np.ndarray, codes: np.ndarray | None = None) -> np.ndarray:
    """(n,) bool: some neighbour puts the own ship in ``head-on`` or ``crossing-give-way`` while the risk
    persists (``observed_situations(..., persisting_only=True)``; pass ``codes`` if already computed)."""
    if codes is None:
        codes = observed_situations(obs, persisting_only=True)
    return np.isin(codes, GIVE_WAY_CODES).any(axis=1)


def port_turn_charge(obs: np.ndarray, weight: float, duty: np.ndarray | None = None) -> np.ndarray:
    """(n,) the term subtracted from each copy's reward for the step that produced ``obs``:
    ``weight * max(0, -r')`` where :func:`give_way_duty` holds (pass ``duty`` if already computed), else 0."""
    obs = np.asarray(obs, dtype=np.float64)
    if duty is None:
        duty = give_way_duty(obs)
    return np.where(duty, float(weight) * np.maximum(0.0, -obs[:, _R]), 0.0)


# ---- the port alteration held from an encounter's onset (``PPOConfig.port_alteration_weight``) ---------------------
#
# Why a second term.  The judge fails Rules 14, 15 and 17(c) on the course *alteration* to port, measured from the
# own heading when the encounter began (compliance v2: dpsi <= -5 deg at a sample where the risk persists, or
# persisted when that swing began), not on the yaw rate.  The rate charge above stops as soon as a port turn has
# opened the predicted passing beyond 4 L (its gate is "risk persists", which the turn itself ends), so a port swing
# made early costs a few steps' charge and is then free to hold; and a slow drift (r' about -0.05) costs almost
# nothing.  Measured on the shipped ppo-v4 network (model card): in head-on-v2 the gate was on for 7 % of the steps
# while the judge's 12 deg port alteration began at t = 28 s, and over crossing-give-way-v1 the whole charge was
# 19.8 against an episode return of -643.
#
# This term charges each step ``weight * max(0, a - 5 deg)`` (a in rad), a the own course alteration to port since
# the onset of the copy's encounter: the onset is the first step at which some neighbour puts the own ship in
# head-on, crossing give-way or crossing stand-on while the risk persists (Rules 14 and 15 forbid a port turn to
# the give-way ship, 17(c) to the stand-on ship acting for a vessel on its port side, which a crossing stand-on
# ship always has); the encounter is held (latched) while any moving neighbour is still closing (TCPA > 0), and
# ends when none is, when the leg changes or when the episode ends.  Holding course or any alteration to starboard
# costs nothing, and so does coming back to the onset course after a starboard pass.
#
# The course is read from the observation: the course over ground relative to the current leg is
# chi_e - asin(d_c / d_wp) (chi_e is measured against the bearing to the waypoint, which lies asin(d_c / d_wp) off
# the leg's direction for a ship d_c beside the leg; d_c > 0 to starboard).  It differs from the heading the judge
# unwraps by the drift angle, a few degrees at most for these hulls.

ALTERATION_CODES = (colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY, colregs.CROSSING_STAND_ON)
"""Own-ship situations in which a course alteration to port is a violation (Rules 14, 15, 17(c))."""
FREE_ALTERATION_RAD = float(np.radians(rule_thresholds.TURN_DETECT_DEG))
"""A port alteration up to the judge's detection threshold (5 deg) is free."""
LEG_SWITCH_JUMP_L = 1.0
"""A rise of d_wp by more than this in one step is a new leg (the next waypoint), which ends a held encounter."""

_D_C, _CHI_E, _D_WP = (OWN_NAMES.index(c) for c in ("d_c", "chi_e", "d_wp"))


def course_to_leg(obs: np.ndarray) -> np.ndarray:
    """(n,) rad: the own course over ground relative to the current leg's direction, + to starboard, read from
    (n, 7 + 7 k) ``neighbours`` observations (the comment above)."""
    obs = np.asarray(obs, dtype=np.float64)
    ratio = np.clip(obs[:, _D_C] / np.maximum(obs[:, _D_WP], 1e-9), -1.0, 1.0)
    return obs[:, _CHI_E] - np.arcsin(ratio)


def closing_neighbour(obs: np.ndarray) -> np.ndarray:
    """(n,) bool: some present neighbour moving over ground (``MOVING_SPEED_U``) is closing (TCPA > 0)."""
    rows = neighbour_rows(obs)
    obs = np.asarray(obs, dtype=np.float64)
    own = np.stack([obs[:, _U], obs[:, _V]], axis=1)
    moving = np.hypot(own[:, None, 0] + rows[:, :, _VX], own[:, None, 1] + rows[:, :, _VY]) >= MOVING_SPEED_U
    closing = rows[:, :, _X] * rows[:, :, _VX] + rows[:, :, _Y] * rows[:, :, _VY] < 0.0
    return ((rows[:, :, _PRESENT] > 0.5) & moving & closing).any(axis=1)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


class _HeldEncounter:
    """The encounter both course-alteration terms hold per copy: the course at its onset (NaN: none held), held
    while any moving neighbour still closes, ended when none does, on a new leg or with the episode; and the
    term's weight."""

    def __init__(self, n_copies: int, weight: float, what: str):
        if not (np.isfinite(weight) and weight >= 0.0):
            raise ValueError(f"the {what} weight must be a finite number >= 0, got {weight}")
        self.weight = float(weight)
        self.onset_course = np.full(int(n_copies), np.nan)
        self._last_d_wp = np.full(int(n_copies), np.nan)

    @property
    def held(self) -> np.ndarray:
        """(n,) bool: the copies with an encounter held."""
        return np.isfinite(self.onset_course)

    def _over(self, obs: np.ndarray) -> np.ndarray:
        """(n,) bool: where a held encounter is over before this step's onsets (a new leg, or nothing closes)."""
        new_leg = obs[:, _D_WP] > self._last_d_wp + LEG_SWITCH_JUMP_L  # False where the last is nan
        return new_leg | ~closing_neighbour(obs)

    def _remember(self, obs: np.ndarray, ended: np.ndarray) -> None:
        """After the step: its d_wp, to tell the next step's new leg (none across an episode's end)."""
        self._last_d_wp = np.where(ended, np.nan, obs[:, _D_WP])


class PortAlterationCharge(_HeldEncounter):
    """The per-copy state of the term (the course at each held encounter's onset) and its charge.

    ``step(obs, ended, codes=None)`` takes the observation each copy's step produced (an ended copy's final
    observation), the copies whose episode ended on it and, if already computed, ``observed_situations(obs,
    persisting_only=True)``; returns the (n,) charge to subtract from the step's reward."""

    def __init__(self, n_copies: int, weight: float):
        super().__init__(n_copies, weight, "port alteration")

    def step(self, obs: np.ndarray, ended: np.ndarray, codes: np.ndarray | None = None) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        ended = np.asarray(ended, dtype=bool)
        self.onset_course[self._over(obs)] = np.nan
        course = course_to_leg(obs)
        if codes is None:
            codes = observed_situations(obs, persisting_only=True)
        onset = np.isin(codes, ALTERATION_CODES).any(axis=1) & ~self.held
        self.onset_course[onset] = course[onset]
        to_port = _wrap(self.onset_course - course)  # nan where nothing is held
        charge = np.where(self.held, self.weight * np.maximum(0.0, np.nan_to_num(to_port) - FREE_ALTERATION_RAD), 0.0)
        self._remember(obs, ended)
        self.onset_course[ended] = np.nan
        return charge


# ---- a readily apparent alteration in a give-way encounter (``PPOConfig.apparent_alteration_weight``) -------------
#
# Why.  Rule 8(b) asks that a give-way ship's action be readily apparent: compliance v2 fails an encounter whose
# largest course alteration before the CPA stays below 30 deg (and whose speed stays above half), severity 0.2-0.5
# by the shortfall.  It is the shipped network's most frequent violation on public-v3 (100 of its 378 violations,
# in 290 encounters of 68 agents: alterations that stop at what clears the other ship), and the env's reward, which
# charges every degree off the waypoint's bearing (r2), pulls the other way.
#
# The term is owed in full at an encounter's onset (the first step at which some neighbour puts the own ship in
# head-on, crossing give-way or overtaking while the risk persists) and refunded as the alteration grows:
# ``weight * (min(1, a / 30 deg) - the credit refunded so far)`` on each step that raises it, a the alteration
# since the onset (to starboard in head-on and crossing give-way, where Rules 14 and 15 want it; either way when
# overtaking), so that an encounter costs ``weight * max(0, 1 - a_max / 30 deg)`` over its course, a_max its
# largest alteration, and the step that turns is the step paid.  Like the port-alteration term the encounter is
# held while any moving neighbour still closes, and ends when none does, on a new leg or with the episode; a
# refund is never taken back, as the judge takes the largest alteration, not the last.
#
# The alteration that earns the whole refund is ``alteration_deg`` (``PPOConfig.apparent_alteration_deg``), 30 deg
# by default, the judge's own threshold.  With 30 deg the network's give-way alterations stopped short of it: the
# 42 "not readily apparent" failures of the speed network (session 15, public-v3) had largest alterations of
# 5-30 deg, 31 of them 20-30 deg, while the closed encounters' credit averaged 79-90 % in training; a linear refund
# pays most of the weight for most of the turn, so the trade against r2 settles below the threshold.  A larger
# ``alteration_deg`` moves the full refund past the judge's line.

APPARENT_CODES = (colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY, colregs.OVERTAKING)
"""Own-ship situations with a duty to keep out of the way, whose action Rule 8(b) wants readily apparent."""
STARBOARD_CODES = (colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY)
"""Of those, the ones whose alteration counts to starboard only (Rules 14 and 15)."""
APPARENT_ALTERATION_DEG = 30.0
"""The judge's readily apparent course alteration (``compliance.ComplianceParams.apparent_course_change_deg``):
the term's default full-refund alteration."""


def check_full_refund_deg(alteration_deg: float) -> float:
    """``alteration_deg`` if it is a full-refund alteration the term accepts (more than 0, at most a right angle),
    else ValueError; the term and the trainer's CLI both ask here."""
    if not (np.isfinite(alteration_deg) and 0.0 < alteration_deg <= 90.0):
        raise ValueError(f"the apparent alteration must be more than 0 and at most 90 deg, got {alteration_deg}")
    return float(alteration_deg)


class ApparentAlterationCharge(_HeldEncounter):
    """The per-copy state of the term (each held encounter's onset course, side and credit) and its charge.

    ``step(obs, ended, codes=None)`` as :meth:`PortAlterationCharge.step`; returns the (n,) charge to subtract from
    the step's reward (negative: a refund).  ``closed_credits`` lists the final credit of every encounter that
    ended since the last :meth:`take_closed` (for the log)."""

    def __init__(self, n_copies: int, weight: float, alteration_deg: float = APPARENT_ALTERATION_DEG):
        super().__init__(n_copies, weight, "apparent alteration")
        self.full_refund_rad = float(np.radians(check_full_refund_deg(alteration_deg)))
        self.starboard_only = np.zeros(int(n_copies), dtype=bool)
        self.credit = np.zeros(int(n_copies))
        self.closed_credits: list[float] = []

    def _close(self, which: np.ndarray) -> None:
        which = which & self.held
        self.closed_credits.extend(self.credit[which].tolist())
        self.onset_course[which] = np.nan
        self.credit[which] = 0.0

    def take_closed(self) -> list[float]:
        closed, self.closed_credits = self.closed_credits, []
        return closed

    def step(self, obs: np.ndarray, ended: np.ndarray, codes: np.ndarray | None = None) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        ended = np.asarray(ended, dtype=bool)
        self._close(self._over(obs))
        course = course_to_leg(obs)
        if codes is None:
            codes = observed_situations(obs, persisting_only=True)
        onset = np.isin(codes, APPARENT_CODES).any(axis=1) & ~self.held
        self.onset_course[onset] = course[onset]
        self.starboard_only[onset] = np.isin(codes[onset], STARBOARD_CODES).any(axis=1)
        alteration = _wrap(course - self.onset_course)  # + to starboard; nan where nothing is held
        alteration = np.where(self.starboard_only, alteration, np.abs(alteration))
        credit = np.where(self.held, np.clip(np.nan_to_num(alteration) / self.full_refund_rad, 0.0, 1.0), 0.0)
        refund = np.maximum(credit - self.credit, 0.0)
        self.credit = np.maximum(self.credit, credit)
        self._remember(obs, ended)
        self._close(ended)
        return self.weight * (onset.astype(np.float64) - refund)
