"""COLREG-aware collision avoidance: scenario-based MPC (SB-MPC) on top of LOS guidance and the heading autopilot.

Method (Johansen, Perez & Cristofaro 2016, "Ship collision avoidance and COLREGS compliance using simulation-based
control behavior selection with predictive hazard assessment", IEEE T-ITS 17(12):3407-3422): a finite set of control
behaviours -- course offsets chi_ca added to the guidance course, times speed factors P -- is evaluated by predicting
the own ship and every target over a horizon; the behaviour with the lowest hazard is sent to the autopilot, and the
choice is re-made every decision step.  The hazard follows the paper's structure (its eqs. for H, R, C, f, g):

    H(chi_ca, P) = max_i [ max_t C_i R_i(t) + kappa M_i + S_i ] + f(chi_ca, P) + g(chi_ca, P)

* R_i(t) = w(t) (d_safe,i / d_i(t))^p if d_i(t) <= d_cl,i else 0: distance-based collision risk, with the time
  weight w(t) = min(1, (t_w / t)^q) that lets near collisions count more than far ones (the paper uses 1/t^q).
* C_i = k_coll (|v_own - v_i| / U_own)^2: collision cost grows with the relative speed (the paper's C = K |dv|^2).
* M_i in {0, 1}: COLREG violation of the behaviour against target i.  Own ship's role is classified at plan time
  with the legacy version-1 sector test, :func:`marinetraffic.gnc.colregs.planner_sector_codes` (the two-angle scheme of
  Woerner 2016; precedence overtaking, head-on, crossing), under the planner's own risk gate and sector rule
  (:attr:`SbMpcParams.sectors`), from the *nominal* course psi_d rather than the present heading, so that the role
  does not flip once own ship has started to manoeuvre.  Violations: head-on (Rule 14) -- an offset to port, or
  passing the target on own ship's starboard side at close range; crossing give-way (Rule 15/16) -- an offset to
  port, or being ahead of the target (crossing its bow) at close range; crossing stand-on (Rule 17(c)) -- an offset
  to port.
* S_i: stand-on (Rule 17(a)(i)): while own ship is the stand-on vessel (crossing from port, or being overtaken) and
  the TCPA exceeds ``standon_time_nd``, that target's collision term is off and any deviation costs
  k_standon (|chi_ca| / (pi/2) + 1 - P).  Below that TCPA the role becomes "acting" (Rule 17(a)(ii)/(b)), latched,
  and the collision term counts again; a port offset stays a violation (Rule 17(c)).
* f = k_chi chi_ca^2 / (pi/2)^2 with a larger weight for port offsets than for starboard ones, + k_P (1 - P):
  deviation from the nominal plan (the paper's asymmetric k_chi).
* g = k_dchi (chi_ca - chi_last)^2 / (pi/2)^2 + k_dP |P - P_last|: hysteresis against chattering.  Keep k_dchi below
  k_chi_starboard, or the ship never returns to the nominal course.

Not implemented from the paper: the "transitional" cost T_i, multiple prediction scenarios per behaviour, and
grounding (land must reach the planner as circles).

Predictions.  Targets move in straight lines at their present velocities (static obstacles have zero velocity).
Own ship turns from its present course over ground towards psi_d + chi_ca with a first-order, rate-limited course
model, chi_dot = clip((psi_d + chi_ca - chi)/T_chi, -r_max, r_max), at |v_own| P.  T_chi' = 1.5 and r'_max = 0.4 were
measured on KCS under the PID autopilot at the 0.3 L/U decision step (15 deg step: 63 % in 1.5 t'; 60-90 deg steps:
peak r' 0.41-0.43).  The speed loss in hard turns (to 0.72 U in a 90 deg turn) is not modelled.

Speed.  Our ships hold their propeller rpm, so the default grid keeps the speed (``speed_factors=(1.0,)``).  With
more factors the chosen one is in the state (``speed_factor``); a caller that honours it must scale the rpm command.

Measured on KCS (tests/test_avoidance.py; decision step 0.3 L/U, LOS-PID below, predictions with ``path``):
head-on against a ship that holds its track: starboard alteration at 40 L range, port-to-port passing at 7.1 L;
both ships avoiding: port to port at 5.0 L (some see-sawing of the offsets, the known reciprocal effect of
straight-line target predictions); give-way crossing: passes astern at 7.0 L; stand-on with an avoiding give-way
ship: keeps course, 7.0 L; stand-on with a give-way ship that does nothing: holds course, acts to starboard at TCPA
15 t', CPA 3.0 L; static circle of 1 L radius on the track: 3.5 L clear of its edge.  Cost: ~10 ms per plan for
one ship and a few targets; 100 ships all planning against each other, 0.13 s per call spread over 300 L x 300 L
and 0.7 s packed into 100 L x 100 L (the pair broad phase keeps only targets that can come within d_cl).

Units.  :class:`SbMpcParams` is in the own ship's units (lengths in L, times in L/U); the planner converts per own
ship from its length and design speed, so mixed fleets work.  Targets and own ships are in SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .. import geometry
from ..geometry import ssa
from . import colregs
from .risk import cpa

ROLE_NONE = 0
ROLE_HEAD_ON = 1
ROLE_GIVE_WAY = 2  # crossing, target on own starboard side
ROLE_STAND_ON = 3  # crossing, target on own port side
ROLE_OVERTAKING = 4  # own ship overtakes: gives way, either side
ROLE_OVERTAKEN = 5  # own ship is being overtaken: stands on
ROLE_STAND_ON_ACTING = 6  # crossing stand-on, the give-way ship has not acted in time: Rule 17(a)(ii)/(b)
ROLE_OVERTAKEN_ACTING = 7  # being overtaken, the overtaking ship has not acted in time
# Own ship's role from the legacy sector code (index colregs.SECTOR_SITUATIONS): the one place where the two meet.
ROLE_OF_SITUATION = np.array([ROLE_NONE, ROLE_OVERTAKING, ROLE_OVERTAKEN, ROLE_HEAD_ON, ROLE_GIVE_WAY, ROLE_STAND_ON],
                             dtype=np.int64)
# The shared situation names of colregs.Situation (one set of names everywhere); "acting": Rule 17(a)(ii)/(b).
ROLE_NAMES = {ROLE_NONE: "none", ROLE_HEAD_ON: "head-on", ROLE_GIVE_WAY: "crossing-give-way",
              ROLE_STAND_ON: "crossing-stand-on", ROLE_OVERTAKING: "overtaking", ROLE_OVERTAKEN: "being-overtaken",
              ROLE_STAND_ON_ACTING: "crossing-stand-on (acting)", ROLE_OVERTAKEN_ACTING: "being-overtaken (acting)"}

_HALF_PI = 0.5 * math.pi


def _default_offsets() -> tuple[float, ...]:
    return tuple(float(a) for a in range(-90, 91, 15))


@dataclass(frozen=True)
class SbMpcParams:
    """SB-MPC settings in the own ship's units (L, L/U) and degrees for the behaviour grid.

    Distances: ``safety_distance_L`` and ``close_range_L`` are clearances added to the sum of the two radii
    (own ship: ``own_radius`` passed to :meth:`SbMpc.plan`, by default half its length), giving d_safe and d_cl.
    ``encounter_range_L``: targets farther than this get no COLREG role (the collision cost still sees them).
    ``static_speed_U``: targets slower than this are obstacles without a COLREG role.
    ``head_on_half_width_deg``, ``crossing_limit_deg`` (the stern-sector edge) and ``overtaking_limit_deg``: the
    angles of the planner's :attr:`sectors`.
    """

    course_offsets_deg: tuple[float, ...] = field(default_factory=_default_offsets)
    speed_factors: tuple[float, ...] = (1.0,)
    horizon_nd: float = 30.0
    sample_nd: float = 0.5
    course_time_constant_nd: float = 1.5
    max_turn_rate_nd: float = 0.4
    safety_distance_L: float = 2.0
    close_range_L: float = 6.0
    encounter_range_L: float = 50.0
    static_speed_U: float = 0.05
    risk_exponent: float = 1.0  # p
    time_exponent: float = 1.0  # q
    time_weight_nd: float = 10.0  # t_w: full weight up to t_w, then (t_w / t)^q
    k_coll: float = 1.0
    kappa_colreg: float = 3.0
    k_standon: float = 0.5
    k_chi_starboard: float = 1.0
    k_chi_port: float = 3.0
    k_dchi: float = 0.5
    k_speed: float = 2.0
    k_dspeed: float = 0.5
    standon_time_nd: float = 15.0  # stand-on keeps course while TCPA exceeds this (Rule 17(a)(i))
    head_on_half_width_deg: float = 5.0
    crossing_limit_deg: float = 112.5
    overtaking_limit_deg: float = 67.5

    def __post_init__(self):
        if not self.course_offsets_deg or not self.speed_factors:
            raise ValueError("course_offsets_deg and speed_factors must not be empty")
        if 0.0 not in self.course_offsets_deg:
            raise ValueError("course_offsets_deg must contain 0 (the nominal course)")
        if any(not 0.0 < p <= 1.5 for p in self.speed_factors):
            raise ValueError("speed factors must lie in (0, 1.5]")
        if not (self.horizon_nd > 0 and 0 < self.sample_nd <= self.horizon_nd):
            raise ValueError("need 0 < sample_nd <= horizon_nd")
        if not (self.course_time_constant_nd > 0 and self.max_turn_rate_nd > 0):
            raise ValueError("course_time_constant_nd and max_turn_rate_nd must be positive")
        if not 0 <= self.safety_distance_L <= self.close_range_L:
            raise ValueError("need 0 <= safety_distance_L <= close_range_L")
        _ = self.sectors  # building the rule validates the angles

    @cached_property
    def sectors(self) -> colregs.SectorRule:
        """The sector rule the planner classifies with: :data:`marinetraffic.gnc.colregs.SBMPC_SECTORS` with these
        angles."""
        return replace(colregs.SBMPC_SECTORS, head_on_half_width_deg=self.head_on_half_width_deg,
                       stern_sector_edge_deg=self.crossing_limit_deg, overtaking_ahead_deg=self.overtaking_limit_deg)

    @property
    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The behaviour grid flattened: offsets (G,) in rad and speed factors (G,), offsets varying fastest."""
        offsets = np.radians(np.asarray(self.course_offsets_deg, dtype=float))
        factors = np.asarray(self.speed_factors, dtype=float)
        return np.tile(offsets, len(factors)), np.repeat(factors, len(offsets))


@dataclass(frozen=True)
class SbMpcState:
    """Planner memory per own ship: the last choice, ``course_offset_rad`` and ``speed_factor`` (N,), and the
    latched COLREG roles ``roles`` (N, M) towards each target (``ROLE_*``).

    A role, once assigned, is kept until that target has been passed (TCPA with the actual velocities <= 0) or is
    beyond the encounter range: otherwise own ship's own manoeuvre would re-classify the encounter (a head-on target
    seen from 4 L to starboard of the track is a crossing from port) and the plan would flip.  Targets must therefore
    keep their order between calls; when their number changes the latched roles are dropped.
    """

    course_offset_rad: np.ndarray
    speed_factor: np.ndarray
    roles: np.ndarray

    @staticmethod
    def initial(n: int, m: int = 0) -> "SbMpcState":
        return SbMpcState(np.zeros(n), np.ones(n), np.zeros((n, m), dtype=np.int64))

    def take(self, index) -> "SbMpcState":
        return SbMpcState(self.course_offset_rad[index], self.speed_factor[index], self.roles[index])


@dataclass(frozen=True)
class Targets:
    """Everything to keep clear of, SI, (M, ...) arrays: ``pos_m`` (M, 2), ``vel_mps`` (M, 2) over ground,
    ``radius_m`` (M,) (ships: a bounding radius such as half the length; static obstacles: zero velocity)."""

    pos_m: np.ndarray
    vel_mps: np.ndarray
    radius_m: np.ndarray

    def __post_init__(self):
        pos = np.asarray(self.pos_m, dtype=float).reshape(-1, 2)
        vel = np.asarray(self.vel_mps, dtype=float).reshape(-1, 2)
        rad = np.asarray(self.radius_m, dtype=float).reshape(-1)
        if not (len(pos) == len(vel) == len(rad)):
            raise ValueError("pos_m, vel_mps and radius_m need the same number of targets")
        object.__setattr__(self, "pos_m", pos)
        object.__setattr__(self, "vel_mps", vel)
        object.__setattr__(self, "radius_m", rad)

    @property
    def m(self) -> int:
        return self.pos_m.shape[0]


@dataclass(frozen=True)
class PathRef:
    """The leg each own ship follows, so that predictions include the LOS guidance (as the paper's do): leg start
    ``start_m`` (N, 2), path angle ``pi_p_rad`` (N,) and lookahead ``lookahead_m`` (N,).  Build it from the guidance
    state: ``PathRef(*marinetraffic.gnc.guidance.leg_reference(gains, los_state, routes))``."""

    start_m: np.ndarray
    pi_p_rad: np.ndarray
    lookahead_m: np.ndarray


@dataclass(frozen=True)
class PlanInfo:
    """Diagnostics of one plan: ``cost`` (N, G) total hazard per behaviour, ``roles`` (N, M) own ship's COLREG role
    per target (``ROLE_*``; -1 where masked), ``choice`` (N,) index into the grid."""

    cost: np.ndarray
    roles: np.ndarray
    choice: np.ndarray


def classify(own_pos_m, own_course_rad, tgt_pos_m, tgt_vel_mps, params: SbMpcParams, risky) -> np.ndarray:
    """Own ship's COLREG role (``ROLE_*``) towards each target, arrays broadcast together: the classifier of
    :mod:`.colregs` under the planner's sector rule (:attr:`SbMpcParams.sectors`), targets heading along their
    velocity.  ``risky`` gates the classification (no risk of collision: ROLE_NONE)."""
    tv = np.asarray(tgt_vel_mps, dtype=float)
    rule = params.sectors
    theta_t, theta_o = colregs.encounter_bearings(own_pos_m, own_course_rad, tgt_pos_m,
                                                  geometry.bearing(tv[..., 0], tv[..., 1]), rule.wrap_tolerance_rad)
    return ROLE_OF_SITUATION[colregs.planner_sector_codes(theta_t, theta_o, rule, risky)]


class SbMpc:
    """Scenario-based MPC collision avoidance over a fleet of own ships.

    >>> planner = SbMpc()
    >>> state = planner.initial_state(n)
    >>> offset, state = planner.plan(state, own_pos_m, own_vel_mps, psi_d_rad, own_length_m, own_speed_ref_mps,
    ...                              Targets(pos, vel, radius), target_mask=mask)
    >>> psi_command = ssa(psi_d_rad + offset)   # to the heading autopilot

    Call it every decision step with the LOS course psi_d; it returns the course offset to add and the new state.
    """

    def __init__(self, params: SbMpcParams | None = None):
        self.params = params if params is not None else SbMpcParams()
        self._offsets, self._factors = self.params.grid
        n_samples = int(round(self.params.horizon_nd / self.params.sample_nd))
        self._t_nd = self.params.sample_nd * np.arange(1, n_samples + 1)

    def initial_state(self, n: int, m: int = 0) -> SbMpcState:
        return SbMpcState.initial(n, m)

    # -- own-ship prediction ------------------------------------------------------------------------------------
    def predict_own(self, own_pos_m, own_vel_mps, psi_d_rad, time_scale_s, path: PathRef | None = None):
        """Own-ship trajectories for every behaviour: positions (N, G, K, 2) and courses (N, G, K).

        Without ``path`` the commanded course is psi_d + chi_ca for the whole horizon; with it, the command is
        the LOS course of the predicted position, pi_p - atan(y_e / Delta) + chi_ca, so that the prediction sees
        the guidance pulling the ship back to its leg (an offset then means a lateral shift Delta tan(chi_ca)).
        """
        p = self.params
        pos0 = np.asarray(own_pos_m, dtype=float).reshape(-1, 2)
        vel0 = np.asarray(own_vel_mps, dtype=float).reshape(-1, 2)
        n = pos0.shape[0]
        scale = np.asarray(time_scale_s, dtype=float).reshape(n)[:, None]
        chi0 = geometry.bearing(vel0[:, 0], vel0[:, 1])
        speed = np.hypot(vel0[:, 0], vel0[:, 1])[:, None] * self._factors[None, :]  # (N, G)
        offsets = self._offsets[None, :]
        fixed_command = np.asarray(psi_d_rad, dtype=float).reshape(n)[:, None] + offsets
        h = p.sample_nd * scale  # step in s, (N, 1)
        r_max_step = p.max_turn_rate_nd / scale * h
        decay = 1.0 - np.exp(-h / (p.course_time_constant_nd * scale))
        if path is not None:
            sx = np.asarray(path.start_m, float).reshape(n, 2)[:, 0:1]
            sy = np.asarray(path.start_m, float).reshape(n, 2)[:, 1:2]
            pi_p = np.asarray(path.pi_p_rad, float).reshape(n, 1)
            lookahead = np.asarray(path.lookahead_m, float).reshape(n, 1)
        k = self._t_nd.shape[0]
        g = self._offsets.shape[0]
        chi = np.broadcast_to(chi0[:, None], (n, g)).copy()
        x = np.broadcast_to(pos0[:, None, 0], (n, g)).copy()
        y = np.broadcast_to(pos0[:, None, 1], (n, g)).copy()
        courses = np.empty((n, g, k))
        positions = np.empty((n, g, k, 2))
        # Exact first-order step when not rate limited, the limit applied to the step's change; the position uses
        # the mid-step course (second order in h).
        for i in range(k):
            if path is None:
                command = fixed_command
            else:
                # Cross-track error: the offset from the leg's start in the path-tangential frame (Fossen 2021,
                # Sec. 12.4), rotated by the path angle since PathRef carries the angle rather than the leg's end.
                y_e = geometry.earth_to_body(x - sx, y - sy, pi_p)[1]
                command = pi_p - np.arctan(y_e / lookahead) + offsets
            dchi = np.clip(ssa(command - chi) * decay, -r_max_step, r_max_step)
            mid = chi + 0.5 * dchi
            x = x + h * speed * np.cos(mid)
            y = y + h * speed * np.sin(mid)
            chi = chi + dchi
            courses[:, :, i] = chi
            positions[:, :, i, 0] = x
            positions[:, :, i, 1] = y
        return positions, courses

    # -- planning -----------------------------------------------------------------------------------------------
    def plan(self, state: SbMpcState, own_pos_m, own_vel_mps, psi_d_rad, own_length_m, own_speed_ref_mps,
             targets: Targets, *, path: PathRef | None = None, own_radius_m=None, target_mask=None,
             return_info: bool = False):
        """Choose a behaviour for every own ship.

        ``own_pos_m`` (N, 2), ``own_vel_mps`` (N, 2) over ground (earth frame), ``psi_d_rad`` (N,) nominal course
        from the guidance, ``own_length_m`` and ``own_speed_ref_mps`` (N,) (design speed: the time unit L/U of the
        parameters), ``targets`` shared by all own ships, ``own_radius_m`` (N,) (default half the length),
        ``target_mask`` (N, M) bool: which targets each own ship considers (exclude the own ship itself when it is in
        the target list).  ``path``: the own ships' legs, to predict with the LOS guidance in the loop and to
        classify COLREG roles from the path angle (recommended; without it psi_d is held).  Returns
        ``(course_offset_rad (N,), new_state)``, plus a :class:`PlanInfo` when
        ``return_info``.
        """
        p = self.params
        pos = np.asarray(own_pos_m, dtype=float).reshape(-1, 2)
        vel = np.asarray(own_vel_mps, dtype=float).reshape(-1, 2)
        n = pos.shape[0]
        length = np.broadcast_to(np.asarray(own_length_m, dtype=float), (n,))
        u_ref = np.broadcast_to(np.asarray(own_speed_ref_mps, dtype=float), (n,))
        time_scale = length / u_ref
        own_r = 0.5 * length if own_radius_m is None else np.broadcast_to(np.asarray(own_radius_m, float), (n,))
        psi_d = np.asarray(psi_d_rad, dtype=float).reshape(n)
        m = targets.m
        mask = np.ones((n, m), dtype=bool) if target_mask is None else np.asarray(target_mask, dtype=bool)
        if mask.shape != (n, m):
            raise ValueError(f"target_mask must have shape ({n}, {m}), got {mask.shape}")
        g = self._offsets.shape[0]
        t_s = self._t_nd[None, :] * time_scale[:, None]  # (N, K)
        horizon_s = p.horizon_nd * time_scale

        # Broad phase: pairs that can come within d_cl inside the horizon.
        rel0 = targets.pos_m[None, :, :] - pos[:, None, :]  # (N, M, 2)
        range0 = np.hypot(rel0[..., 0], rel0[..., 1])
        own_speed = np.hypot(vel[:, 0], vel[:, 1])
        tgt_speed = np.hypot(targets.vel_mps[:, 0], targets.vel_mps[:, 1])
        radii = own_r[:, None] + targets.radius_m[None, :]
        d_cl = radii + p.close_range_L * length[:, None]
        # Own ship can be anywhere within |v| P_max t of its start at time t; a target whose straight-line track
        # never comes within d_cl of that growing disc cannot matter to any behaviour.  Checked on the sample grid
        # (plus t = 0), in chunks of own ships to bound the memory.
        reach_speed = own_speed * max(self._factors.max(), 1.0)
        candidate = np.zeros((n, m), dtype=bool)
        if m:
            t_grid = np.concatenate([np.zeros((n, 1)), t_s], axis=1)  # (N, K + 1)
            chunk = max(1, 2_000_000 // max(m * t_grid.shape[1], 1))
            for lo in range(0, n, chunk):
                hi = min(n, lo + chunk)
                tt = t_grid[lo:hi, None, :, None]  # (n, 1, K+1, 1)
                future = rel0[lo:hi, :, None, :] + targets.vel_mps[None, :, None, :] * tt
                gap = np.hypot(future[..., 0], future[..., 1]) - reach_speed[lo:hi, None, None] * tt[..., 0]
                candidate[lo:hi] = mask[lo:hi] & (gap.min(axis=2) <= d_cl[lo:hi])

        # COLREG roles from the nominal course (see module docstring), gated by a risk of collision.
        nominal = psi_d if path is None else np.asarray(path.pi_p_rad, dtype=float).reshape(n)
        nominal_vel = own_speed[:, None] * np.stack([np.cos(nominal), np.sin(nominal)], axis=1)  # (N, 2)
        dcpa, tcpa = cpa(pos, nominal_vel, targets.pos_m, targets.vel_mps)  # (N, M)
        moving = tgt_speed[None, :] > p.static_speed_U * u_ref[:, None]
        risky = (candidate & moving & (tcpa > 0) & (tcpa <= horizon_s[:, None]) & (dcpa <= d_cl)
                 & (range0 <= p.encounter_range_L * length[:, None]))
        fresh = classify(pos[:, None, :], nominal[:, None], targets.pos_m[None, :, :], targets.vel_mps[None, :, :],
                         p, risky)
        # Latching (see SbMpcState): keep an earlier role until the target is passed or out of range.
        closing = cpa(pos, vel, targets.pos_m, targets.vel_mps)[1] > 0.0  # TCPA > 0 with the actual velocities
        keep = closing & (range0 <= p.encounter_range_L * length[:, None]) & mask
        latched = state.roles if state.roles.shape == (n, m) else np.zeros((n, m), dtype=np.int64)
        roles = np.where((latched != ROLE_NONE) & keep, latched, fresh)
        # Rule 17(a)(ii)/(b): once the TCPA of a stand-on encounter falls below standon_time_nd, own ship may and
        # must act; the switch is latched too (own ship's first move raises the nominal TCPA again, and falling
        # back to "keep course" half-way through a manoeuvre is what causes collisions).
        due = tcpa <= p.standon_time_nd * time_scale[:, None]
        roles = np.where((roles == ROLE_STAND_ON) & due, ROLE_STAND_ON_ACTING, roles)
        roles = np.where((roles == ROLE_OVERTAKEN) & due, ROLE_OVERTAKEN_ACTING, roles)

        # Behaviour costs f + g.
        off = self._offsets[None, :]
        fac = self._factors[None, :]
        k_chi = np.where(off < 0, p.k_chi_port, p.k_chi_starboard)
        f = k_chi * (off / _HALF_PI) ** 2 + p.k_speed * (1.0 - fac)
        g_cost = (p.k_dchi * (ssa(off - state.course_offset_rad[:, None]) / _HALF_PI) ** 2
                  + p.k_dspeed * np.abs(fac - state.speed_factor[:, None]))
        hazard = np.zeros((n, g))

        pn, pm = np.nonzero(candidate)
        if pn.size:
            own_xy, own_chi = self.predict_own(pos, vel, psi_d, time_scale, path)
            # Target positions at own ship's sample times, (P, 1, K, 2).
            tgt_xy = targets.pos_m[pm][:, None, None, :] + targets.vel_mps[pm][:, None, None, :] * t_s[pn][:, None, :,
                                                                                                               None]
            rel = tgt_xy - own_xy[pn]  # target relative to own, (P, G, K, 2)
            dist = np.hypot(rel[..., 0], rel[..., 1])
            d_safe = (radii + p.safety_distance_L * length[:, None])[pn, pm][:, None, None]
            close = dist <= d_cl[pn, pm][:, None, None]
            weight = np.minimum(1.0, (p.time_weight_nd / self._t_nd) ** p.time_exponent)[None, None, :]
            ratio = d_safe / np.maximum(dist, 1e-3 * d_safe)
            risk = np.where(close, weight * ratio ** p.risk_exponent, 0.0)  # (P, G, K)
            # Rule 17(a)(i): the stand-on ship keeps course and speed while the give-way ship has time to act, so a
            # stand-on target's risk counts only once the role has become "acting" (TCPA below standon_time_nd).
            role_p = roles[pn, pm]
            waiting = (role_p == ROLE_STAND_ON) | (role_p == ROLE_OVERTAKEN)
            risk = np.where(waiting[:, None, None], 0.0, risk)
            # C = k_coll |v_target - v_own(t)|^2 / U_own^2 along the predicted course.
            own_speed_pg = own_speed[pn][:, None, None] * fac[:, :, None]
            dvx = targets.vel_mps[pm][:, None, None, 0] - own_speed_pg * np.cos(own_chi[pn])
            dvy = targets.vel_mps[pm][:, None, None, 1] - own_speed_pg * np.sin(own_chi[pn])
            coll = p.k_coll * (dvx**2 + dvy**2) / np.maximum(own_speed[pn] ** 2, 1e-12)[:, None, None]
            cost = (coll * risk).max(axis=2)  # (P, G)

            role = role_p[:, None]
            port = off < -1e-9
            # Passing side at close range, in own ship's predicted course frame: starboard if the target is right.
            starboard = (np.cos(own_chi[pn]) * rel[..., 1] - np.sin(own_chi[pn]) * rel[..., 0]) > 0.0
            tv = targets.vel_mps[pm]
            tv_hat = tv / np.maximum(np.hypot(tv[:, 0], tv[:, 1]), 1e-12)[:, None]
            own_ahead = (-(rel[..., 0] * tv_hat[:, None, None, 0] + rel[..., 1] * tv_hat[:, None, None, 1])) > 0.0
            violation = np.zeros(cost.shape, dtype=bool)
            violation |= (role == ROLE_HEAD_ON) & (port | (close & starboard).any(axis=2))
            violation |= (role == ROLE_GIVE_WAY) & (port | (close & own_ahead).any(axis=2))
            violation |= ((role == ROLE_STAND_ON) | (role == ROLE_STAND_ON_ACTING)) & port
            cost = (cost + p.kappa_colreg * violation
                    + waiting[:, None] * p.k_standon * (np.abs(off) / _HALF_PI + (1.0 - fac)))
            np.maximum.at(hazard, pn, cost)

        total = hazard + f + g_cost
        choice = np.argmin(total, axis=1)
        offset = self._offsets[choice]
        new_state = SbMpcState(offset.copy(), self._factors[choice].copy(), roles)
        if return_info:
            roles_out = np.where(mask, roles, -1)
            return offset, new_state, PlanInfo(total, roles_out, choice)
        return offset, new_state
