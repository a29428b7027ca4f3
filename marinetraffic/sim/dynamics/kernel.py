"""The MMG 3-DOF kernel: forces, actuators, kinematics and RK4 over an array of vessels.

Implements, per vessel (Yasukawa & Yoshimura 2015, eqs. 1-5, 8-16, 24-40; the IIT Madras KCS model of the seed
paper group for the variant switches described in :mod:`marinetraffic.sim.vessels`):

* hull forces X_H, Y_H, N_H as cubic/quartic polynomials in the drift variable and r';
* propeller thrust X_P = (1 - t_P) rho n^2 D_P^4 K_T(J), with a constant or MMG-standard wake;
* rudder normal force F_N with the hull-rudder interaction (t_R, a_H, x_H) and flow-straightening gamma_R;
* Coriolis and added mass, solved with the coupled sway-yaw mass matrix;
* relative-velocity form for a uniform, constant current: the state's (u, v) are velocities *through the water*,
  forces come from them, and the kinematics add the current over ground.  For an irrotational constant current
  this is exact (Fossen 2021, Property 10.1);
* rudder d delta/dt = clip((delta_c - delta)/T_R, -rate, rate) and propeller speed with the same lag-and-rate form,
  the propeller command clipped to the vessel's [-full astern, full ahead];
* **four-quadrant propeller** (issue 12).  In the first quadrant (n > 0, advance speed >= 0, J up to the fit's zero
  thrust J0) thrust is the vessel's own K_T(J) fit, bit for bit as before.  Everywhere else it is the four-quadrant
  curve of the Wageningen B4-70, P/D 1.0 screw: MARIN's 30-term Fourier series in the advance angle
  beta* = atan2(V_A, 0.7 pi n D), CT* = T / (1/2 rho (V_A^2 + (0.7 pi n D)^2) pi D^2 / 4), as published in Roddy,
  Hess & Faller (2006), "Neural network predictions of the 4-quadrant Wageningen propeller series",
  NSWCCD-50-TR-2006/004, Appendix B, Table B4 (tabulated here every 5 deg of beta*, interpolated linearly).  The
  curve is scaled so that its ahead bollard K_T equals the vessel's k0 (continuity at V_A = 0), and the small
  mismatch at J0 is faded out over the next 20 deg of beta* (continuity at J0).  The thrust deduction (1 - t_P)
  acts only on a positive thrust (the MMG crash-stop practice of t_P = 0 for a reversed screw, e.g. Miyauchi et al.
  2022, J Mar Sci Technol 27, eq. 11), which is also continuous through T = 0.  The wake fraction acts on ahead
  motion only (moving astern the screw meets undisturbed water).
* **rudder inflow in every quadrant**: the MMG u_R formula (written with the open-water thrust, so it has no 1/J^2)
  while the screw pushes water aft over an ahead-moving rudder; moving astern with the screw ahead, the race
  velocity minus the astern inflow; with the screw astern (race thrown forward, away from the rudder) the hull's
  inflow alone, signed, so that a rudder in astern flow turns the ship the other way;
* **low speed and large drift** (vessels with ``low_speed_hull``): the MMG polynomials blended smoothly (C1
  smoothstep weights in speed, drift and r') into a low-speed model in the spirit of Yoshimura, Nakao & Ishibashi
  (2009) "Unified mathematical model for ocean and harbour manoeuvring" (MARSIM 2009): resistance X'0 u|u|, lift
  terms on u (Munk moment and r-lift change sign astern, damping terms keep theirs) and a cross-flow drag
  -1/2 rho d C_D integral (v + x r)|v + x r| dx over the length (and its moment), integrated in closed form.  Every term
  is a polynomial in (u, v, r L) of degree <= 2, so nothing grows as 1/U at rest; the weights are exactly 1 inside
  the MMG range, where the forces are bit for bit the MMG standard's;
* optional **wind and wave forces** (:func:`advance_vessel_env`, an environment row per vessel, layout ``E_*``):
  Blendermann (1994) wind coefficients on the wind relative to the ship's velocity over ground, and the mean
  second-order wave forces of :mod:`marinetraffic.sim.dynamics.weather`.  :func:`advance_vessel` is the same
  integrator without them (no environment: the forces of before, bit for bit).

State per vessel (SI): x_m, y_m, psi_rad, u_mps, v_mps, r_radps, delta_rad, n_rps (indices ``S_*``).
Command per vessel: delta_c_rad, n_c_rps (indices ``C_*``).  Parameters are a packed float64 row per vessel
(indices ``P_*``, built by :func:`marinetraffic.sim.dynamics.params.pack`).

The same source runs compiled (numba) and as plain Python: :func:`load_pure_python` loads a second copy without the
JIT, which the speed benchmark and the tests use as an independent pure-Python loop of the identical model.
"""

from __future__ import annotations

import math

import numpy as np

if globals().get("_PURE_PYTHON"):
    def jit(fn):
        return fn

    jit_inline = jit
    jit_forces = jit
    jit_inline_forces = jit
else:
    import numba

    jit = numba.njit(cache=True, fastmath=False, nogil=True)
    # Inlined in Numba's IR into its caller.  Every out-of-line call that takes the parameter row costs an NRT
    # incref/decref pair (atomic) per call; on the per-stage path that was the calm kernel's measured slowdown.
    jit_inline = numba.njit(cache=True, fastmath=False, nogil=True, inline="always")
    # The steppers and the derivative (the force model and the derivative inlined into the RK4 loop, which is
    # inlined into the steppers) with numpy's error model:
    # a float division by zero gives inf/NaN (which the integrator's finiteness check turns into a failed step)
    # instead of a branch to a ZeroDivisionError at every division.  Those raise branches kept LLVM's reference-count
    # pruning from pairing the parameter row's increfs with their decrefs: two atomic pairs per stage, measured as the
    # calm kernel's slowdown over version 0.1 (which had one); now none.  Every division there is guarded or by a
    # nonzero vessel constant, so no result changes.
    jit_forces = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
    jit_inline_forces = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy", inline="always")

# ---- state and command layout ----------------------------------------------------------------------------------
S_X, S_Y, S_PSI, S_U, S_V, S_R, S_DELTA, S_N = 0, 1, 2, 3, 4, 5, 6, 7
STATE_SIZE = 8
C_DELTA, C_N = 0, 1
COMMAND_SIZE = 2

# ---- packed parameter layout -----------------------------------------------------------------------------------
(P_L, P_U, P_RHO, P_DRAUGHT,
 P_M, P_MX, P_MY, P_JZ, P_XG, P_IZ,
 P_X0, P_XBB, P_XBR, P_XRR, P_XBBBB,
 P_YB, P_YR, P_YBBB, P_YBBR, P_YBRR, P_YRRR,
 P_NB, P_NR, P_NBBB, P_NBBR, P_NBRR, P_NRRR,
 P_DP, P_K0, P_K1, P_K2, P_TP, P_WP0, P_XP, P_WAKE_CONST, P_C1, P_C2P, P_C2N,
 P_AR, P_FALPHA, P_TR, P_AH, P_XH, P_XR, P_EPS, P_KAPPA, P_ETA, P_LR, P_GPOS, P_GNEG, P_GSW,
 P_HULL_INST, P_DRIFT_SINE, P_RES_U, P_COR_ADDED, P_STD_INFLOW,
 P_DMAX, P_DRATE, P_TRUD_S, P_TN_S, P_NRATE, P_MAXSUB_S,
 P_NMAX, P_NMIN, P_J0, P_FQ_SCALE, P_FQ_BETA, P_FQ_OFFSET,
 P_LOWSPEED, P_CD, P_BU0, P_BU1, P_BB0, P_BB1, P_BR0, P_BR1,
 P_RHO_AIR, P_WAF, P_WAL, P_WXC, P_LOA, P_CDT, P_CDLB, P_CDLS, P_WDELTA,
 P_WDEN_B, P_WDEN_S, P_WQX, P_WQY, P_WQN) = range(90)
WAVE_TABLE_ANGLES = 37
"""Points of the per-vessel mean wave force tables, uniform in cos(chi) from 1 (following seas) to -1 (head seas)."""
P_WAVE_X = 90
P_WAVE_Y = P_WAVE_X + WAVE_TABLE_ANGLES
P_WAVE_N = P_WAVE_Y + WAVE_TABLE_ANGLES
PARAM_SIZE = P_WAVE_N + WAVE_TABLE_ANGLES

# ---- environment row (per vessel, optional) ----------------------------------------------------------------------
(E_WIND_X, E_WIND_Y, E_WAVE_COS, E_WAVE_SIN, E_WAVE_DRIFT, E_AWML_PER_MPS, E_WIND_ON) = range(7)
"""Wind velocity over ground (north, east; the way the air moves) in m/s; cos and sin of the direction the waves
travel *to* (compass); rho g integral S(omega) alpha(omega) d omega of the sea for this hull (N/m); 1 / speed step
of the added-resistance table (s/m); 1 when wind forces apply (then the ship's own motion through still air counts too:
air resistance), 0 for none at all."""
AWML_POINTS = 16
AWML_HEADINGS = 5
E_AWML = 7
"""Motion-induced added resistance (N) of Liu & Papanikolaou (2020) in this sea: AWML_HEADINGS rows (cos chi = -1,
-0.75, ..., 0: head to beam seas) of AWML_POINTS ship speeds 0, du, 2 du, ... (du = 1 / env[E_AWML_PER_MPS])."""
ENV_SIZE = E_AWML + AWML_POINTS * AWML_HEADINGS

# B4-70, P/D 1.0 four-quadrant CT*(beta*), beta* = 0, 5, ..., 360 deg: MARIN's Fourier series (Roddy, Hess &
# Faller 2006, Table B4) evaluated every 5 deg.
_CT_B4_70 = (
    0.2369, 0.2015, 0.1637, 0.1104, 0.0595, 0.0014, -0.0624, -0.1304, -0.2114, -0.2963,
    -0.3956, -0.4993, -0.6044, -0.7023, -0.7817, -0.8480, -0.8692, -0.8340, -0.7719, -0.7329,
    -0.7299, -0.7402, -0.7559, -0.7550, -0.7313, -0.6812, -0.6202, -0.5592, -0.4918, -0.4391,
    -0.3826, -0.3285, -0.2648, -0.1764, -0.1486, -0.1719, -0.1792, -0.1591, -0.1155, -0.0637,
    -0.0129, 0.0354, 0.0987, 0.1739, 0.2585, 0.3471, 0.4375, 0.5381, 0.6283, 0.7310,
    0.8217, 0.9154, 0.9843, 0.8540, 0.6951, 0.6827, 0.6936, 0.7256, 0.7690, 0.8064,
    0.8243, 0.7782, 0.7301, 0.6795, 0.6190, 0.5699, 0.5038, 0.4424, 0.3649, 0.2475,
    0.1988, 0.2356, 0.2369,
)
_CT_B4_70_ARRAY = np.array(_CT_B4_70)
CT_TABLE_STEP_RAD = math.radians(5.0)
CT_FADE_RAD = math.radians(20.0)
"""Angle of beta* over which the mismatch between the vessel's K_T fit and the scaled series at J0 is faded out."""

# A state beyond these bounds is treated as diverged (no ship sails at 20 design speeds or turns 20 L/U a second).
_DIVERGENCE_SPEEDS = 20.0
_TINY = 1e-9
_HALF_PI = 0.5 * math.pi


@jit
def _clip(x, lo, hi):
    return lo if x < lo else (hi if x > hi else x)


@jit
def _smooth(x):
    """C1 smoothstep: 0 for x <= 0, 1 for x >= 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


@jit
def ct_star(beta):
    """CT*(beta*) of the B4-70, P/D 1.0 screw, beta* in rad (any value; wrapped to [0, 2 pi))."""
    b = beta % (2.0 * math.pi)
    x = b / CT_TABLE_STEP_RAD
    k = int(x)
    if k >= 72:
        k = 71
    f = x - k
    return _CT_B4_70_ARRAY[k] + f * (_CT_B4_70_ARRAY[k + 1] - _CT_B4_70_ARRAY[k])


@jit
def open_water_thrust(p, va, n):
    """Open-water thrust (N) of the vessel's screw at advance speed ``va`` (m/s) and ``n`` (rev/s), any signs,
    outside the first-quadrant K_T fit: the scaled four-quadrant CT* curve (module docstring)."""
    return _open_water_thrust(p[P_DP], p[P_RHO], p[P_FQ_SCALE], p[P_FQ_BETA], p[P_FQ_OFFSET], va, n)


# The private helpers below take the parameters they need as floats, not the parameter row: the derivative calls
# them out of line in its rare branches, and every out-of-line call that takes the row costs an NRT incref/decref
# pair in the caller on every call of it (measured: one extra pair per stage over version 0.1's calm kernel).
@jit
def _open_water_thrust(dp, rho, fq_scale, fq_beta, fq_offset, va, n):
    vr = 0.7 * math.pi * n * dp
    beta = math.atan2(va, vr)
    if beta < 0.0:
        beta += 2.0 * math.pi
    ct = fq_scale * ct_star(beta)
    d_beta = beta - fq_beta
    if 0.0 <= d_beta < CT_FADE_RAD:
        ct += fq_offset * (1.0 - d_beta / CT_FADE_RAD)
    return ct * 0.5 * rho * (va * va + vr * vr) * 0.25 * math.pi * dp * dp


@jit
def _cross_flow(a, b):
    """(I, J) = (integral, integral xi) of (a + b xi)|a + b xi| d xi over xi in [-1/2, 1/2], in closed form."""
    if not abs(a) < 0.5 * abs(b):  # no sign change over the length (and NaN: no division)
        sg = 1.0 if a >= 0.0 else -1.0
        return sg * (a * a + b * b / 12.0), sg * a * b / 6.0
    s1 = a - 0.5 * b
    s2 = a + 0.5 * b
    i = (s2 * s2 * abs(s2) - s1 * s1 * abs(s1)) / (3.0 * b)
    j = ((s2 ** 3 * abs(s2) - s1 ** 3 * abs(s1)) / 4.0 - a * (s2 * s2 * abs(s2) - s1 * s1 * abs(s1)) / 3.0) / (b * b)
    return i, j


@jit
def low_speed_hull(p, up, vp, rp):
    """Low-speed / large-drift hull forces (X', Y', N') on 1/2 rho L d U0^2, design-speed prime velocities."""
    return _low_speed_hull(p[P_COR_ADDED], p[P_X0], p[P_MY], p[P_YB], p[P_YR], p[P_CD], p[P_NB], p[P_NR], up, vp, rp)


@jit
def _low_speed_hull(cor_added, x0, my, yb, yr, cd, nb, nr, up, vp, rp):
    folded = 1.0 - cor_added  # added-mass Coriolis folded into the hull coefficients (IITM form)
    au = abs(up)
    xh = x0 * up * au + folded * my * vp * rp
    ci, cj = _cross_flow(vp, rp)
    yh = -yb * vp * au + yr * rp * up - cd * ci
    nh = -nb * vp * up + nr * rp * au - cd * cj
    return xh, yh, nh


@jit
def propeller(p, up_flow, n):
    """(thrust N, rudder inflow u_R m/s) of the screw at advance speed ``up_flow`` (the wake already applied) and
    ``n`` rev/s, in all four quadrants (module docstring)."""
    return _propeller(p[P_RHO], p[P_DP], p[P_TP], p[P_K0], p[P_K1], p[P_K2], p[P_J0], p[P_KAPPA], p[P_EPS], p[P_ETA],
                      p[P_FQ_SCALE], p[P_FQ_BETA], p[P_FQ_OFFSET], up_flow, n)


@jit_inline
def _propeller(rho, dp, tp, k0, k1, k2, j0, kappa, eps, eta, fq_scale, fq_beta, fq_offset, up_flow, n):
    """:func:`propeller` on plain floats, inlined into its callers (the force model calls it with the parameter
    row's values: passing the row itself would cost a reference-count pair per RK4 stage)."""
    nd = n * dp
    j = up_flow / nd if nd > _TINY else 0.0
    if n > 0.0 and nd > _TINY and up_flow >= 0.0 and j <= j0:
        # First quadrant inside the K_T fit: as in the MMG standard.
        kt = k0 + k1 * j + k2 * j * j
        thrust = (1.0 - tp) * rho * n * n * dp ** 4 * kt
        # Rudder inflow.  u_R written without the 1/J^2 of the textbook form, so that J -> 0 (a stopped propeller
        # or ship) stays finite: u_P sqrt(1 + 8 K_T / (pi J^2)) = sqrt(u_P^2 + 8 K_T (n D)^2 / pi).
        slip = math.sqrt(max(up_flow * up_flow + 8.0 * max(kt, 0.0) * nd * nd / math.pi, 0.0))
        wake_term = up_flow + kappa * (slip - up_flow)
        ur = eps * math.sqrt(max(eta * wake_term * wake_term + (1.0 - eta) * up_flow * up_flow, 0.0))
        return thrust, ur
    return _propeller_off_fit(rho, dp, tp, kappa, eps, eta, fq_scale, fq_beta, fq_offset, up_flow, n)


@jit_inline
def _propeller_off_fit(rho, dp, tp, kappa, eps, eta, fq_scale, fq_beta, fq_offset, up_flow, n):
    """:func:`propeller` outside the first-quadrant K_T fit: the four-quadrant curve."""
    t_open = _open_water_thrust(dp, rho, fq_scale, fq_beta, fq_offset, up_flow, n)
    thrust = (1.0 - tp) * t_open if t_open > 0.0 else t_open
    if t_open > 0.0:
        # The screw throws its race aft over the rudder: momentum theory, 8 K_T (n D)^2 / pi = 8 T / (pi rho D^2).
        race2 = 8.0 * t_open / (math.pi * rho * dp * dp)
        if up_flow >= 0.0:
            slip = math.sqrt(up_flow * up_flow + race2)
            wake_term = up_flow + kappa * (slip - up_flow)
            ur = eps * math.sqrt(eta * wake_term * wake_term + (1.0 - eta) * up_flow * up_flow)
        else:
            # Moving astern, screw ahead: the race against the astern inflow (continuous at u_P = 0).
            ur = eps * (math.sqrt(eta) * kappa * math.sqrt(race2) + up_flow)
    else:
        # No race on the rudder (screw reversed, stopped or windmilling): the hull's inflow, signed.
        ur = eps * up_flow
    return thrust, ur


@jit
def hull_weight(p, speed, u, r):
    """Weight of the MMG polynomials in the hull force (1: all MMG, 0: all low-speed model)."""
    return _hull_weight(p[P_LOWSPEED], p[P_U], p[P_L], p[P_BU0], p[P_BU1], p[P_BB0], p[P_BB1], p[P_BR0], p[P_BR1],
                        speed, u, r)


@jit
def _hull_weight(lowspeed, U, L, bu0, bu1, bb0, bb1, br0, br1, speed, u, r):
    if lowspeed < 0.5:
        return 1.0
    # Fast path (no divisions): well inside the MMG range in speed, drift and r'.
    if speed >= bu1 * U and u >= bb0 * speed and abs(r) * L <= br0 * speed:
        return 1.0
    wu = _smooth((speed / U - bu0) / (bu1 - bu0))
    if wu <= 0.0:
        return 0.0
    cb = u / speed
    wb = _smooth((cb - bb1) / (bb0 - bb1))
    if wb <= 0.0:
        return 0.0
    wr = _smooth((br1 - abs(r * L / speed)) / (br1 - br0))
    return wu * wb * wr


@jit
def body_accelerations(p, u, v, r, delta, n):
    """Accelerations (u_dot, v_dot, r_dot) in SI from the MMG forces, velocities through the water."""
    return body_accelerations_ext(p, u, v, r, delta, n, 0.0, 0.0, 0.0, False)


@jit_inline_forces
def body_accelerations_ext(p, u, v, r, delta, n, fx_ext, fy_ext, fn_ext, external):
    """:func:`body_accelerations` with external forces (N, N, N m, body axes, about midship) added when
    ``external``."""
    L = p[P_L]
    U = p[P_U]
    rho = p[P_RHO]
    fscale = 0.5 * rho * L * p[P_DRAUGHT] * U * U

    up = u / U
    vp = v / U
    rp = r * L / U
    speed = math.sqrt(u * u + v * v)
    beta = math.atan2(-v, u) if speed > _TINY else 0.0

    # Hull: design-speed (IITM) or instantaneous-speed (MMG standard) scaling, blended into the low-speed model
    # where the polynomials are not valid (weight w < 1 only for ``low_speed_hull`` vessels).
    if p[P_LOWSPEED] < 0.5:
        w = 1.0
    elif speed > _TINY * U and speed >= p[P_BU1] * U and u >= p[P_BB0] * speed and abs(r) * L <= p[P_BR0] * speed:
        w = 1.0  # the fast path of hull_weight, in line: no call (and no reference counting) per stage
    elif speed > _TINY * U:
        w = _hull_weight(p[P_LOWSPEED], U, L, p[P_BU0], p[P_BU1], p[P_BB0], p[P_BB1], p[P_BR0], p[P_BR1], speed, u, r)
    else:
        w = 0.0
    if w > 0.0:
        if p[P_HULL_INST] > 0.5:
            if speed > _TINY * U:
                scale = (speed / U) ** 2
                rh = r * L / speed
                uh = u / speed
            else:
                scale = 0.0
                rh = 0.0
                uh = 0.0
        else:
            scale = 1.0
            rh = rp
            uh = up
        b = math.sin(beta) if p[P_DRIFT_SINE] > 0.5 else beta
        q = uh * uh if p[P_RES_U] > 0.5 else 1.0
        b2 = b * b
        rh2 = rh * rh
        xh = scale * (p[P_X0] * q + p[P_XBB] * b2 + p[P_XBR] * b * rh + p[P_XRR] * rh2 + p[P_XBBBB] * b2 * b2)
        yh = scale * (p[P_YB] * b + p[P_YR] * rh + p[P_YBBB] * b2 * b + p[P_YBBR] * b2 * rh
                      + p[P_YBRR] * b * rh2 + p[P_YRRR] * rh2 * rh)
        nh = scale * (p[P_NB] * b + p[P_NR] * rh + p[P_NBBB] * b2 * b + p[P_NBBR] * b2 * rh
                      + p[P_NBRR] * b * rh2 + p[P_NRRR] * rh2 * rh)
    else:
        xh = 0.0
        yh = 0.0
        nh = 0.0
    if w < 1.0:
        xl, yl, nl = _low_speed_hull(p[P_COR_ADDED], p[P_X0], p[P_MY], p[P_YB], p[P_YR], p[P_CD], p[P_NB], p[P_NR],
                                     up, vp, rp)
        xh = w * xh + (1.0 - w) * xl
        yh = w * yh + (1.0 - w) * yl
        nh = w * nh + (1.0 - w) * nl

    # r' seen by the propeller wake and the rudder inflow.
    if p[P_STD_INFLOW] > 0.5 and speed > _TINY * U:
        ri = r * L / speed
    else:
        ri = rp

    # Propeller.
    if p[P_WAKE_CONST] > 0.5:
        wp = p[P_WP0]
    else:
        beta_p = beta - p[P_XP] * ri
        c2 = p[P_C2P] if beta_p > 0.0 else p[P_C2N]
        wp = 1.0 - (1.0 - p[P_WP0]) * (1.0 + (1.0 - math.exp(-p[P_C1] * abs(beta_p))) * (c2 - 1.0))
    up_flow = (1.0 - wp) * u if u >= 0.0 else u  # no hull wake ahead of a screw moving astern
    thrust, ur = _propeller(rho, p[P_DP], p[P_TP], p[P_K0], p[P_K1], p[P_K2], p[P_J0], p[P_KAPPA], p[P_EPS],
                            p[P_ETA], p[P_FQ_SCALE], p[P_FQ_BETA], p[P_FQ_OFFSET], up_flow, n)
    gamma = p[P_GPOS] if (beta - p[P_GSW] * ri) > 0.0 else p[P_GNEG]
    if p[P_STD_INFLOW] > 0.5:
        if w >= 1.0:
            vr = gamma * (-speed * beta + p[P_LR] * L * r)  # -U gamma_R beta_R
        else:
            # U beta is the small-drift form of -v: at large drift and astern it would be a spurious inflow.
            vr = gamma * (w * (-speed * beta) + (1.0 - w) * v + p[P_LR] * L * r)
    else:
        vr = gamma * (v + p[P_LR] * L * r)
    alpha_r = delta - math.atan2(-vr, ur)
    fn = 0.5 * rho * p[P_AR] * p[P_FALPHA] * (ur * ur + vr * vr) * math.sin(alpha_r)
    cd = math.cos(delta)
    x_rudder = -(1.0 - p[P_TR]) * fn * math.sin(delta)
    y_rudder = -(1.0 + p[P_AH]) * fn * cd
    n_rudder = -(p[P_XR] + p[P_AH] * p[P_XH]) * L * fn * cd

    # Totals in the vessel's prime units, with Coriolis (added-mass parts folded into the hull in the IITM form).
    m = p[P_M]
    xg = p[P_XG]
    added = p[P_COR_ADDED]
    fx = xh + (thrust + x_rudder) / fscale + (m + added * p[P_MY]) * vp * rp + m * xg * rp * rp
    fy = yh + y_rudder / fscale - (m + added * p[P_MX]) * up * rp
    fn_ = nh + n_rudder / (fscale * L) - m * xg * up * rp
    if external:
        fx += fx_ext / fscale
        fy += fy_ext / fscale
        fn_ += fn_ext / (fscale * L)

    a = m + p[P_MY]
    c = m * xg
    iz = p[P_IZ] + p[P_JZ]
    det = a * iz - c * c
    udot_nd = fx / (m + p[P_MX])
    vdot_nd = (iz * fy - c * fn_) / det
    rdot_nd = (a * fn_ - c * fy) / det
    acc = U * U / L
    return udot_nd * acc, vdot_nd * acc, rdot_nd * acc / L


@jit
def wind_force(p, psi, u, v, cx, cy, wind_x, wind_y):
    """Blendermann (1994) wind force and moment (X N, Y N, N N m about midship, body axes) on a ship with water
    velocities (u, v), heading psi, in a current (cx, cy) and a wind whose air moves over ground at
    (wind_x, wind_y) (north, east).

    Relative wind: the ship's velocity over ground minus the air's, in body axes (u_rw, v_rw); angle of attack
    gamma = -atan2(v_rw, u_rw) (0: wind on the bow, +90 deg: wind from port), Fossen (2021) sec. 10.1:
    CX = -CD_l,AF cos(gamma) / den, CY = CD_t sin(gamma) / den, den = 1 - delta/2 (1 - CD_l / CD_t) sin^2(2 gamma),
    CD_l = CD_l,AF A_F / A_L, CN = (x_c / L_oa - 0.18 (|gamma| - pi/2)) CY; X = q A_F CX, Y = q A_L CY,
    N = q A_L L_oa CN, q = 1/2 rho_air V_rw^2.  CN is written with |gamma| so that it is odd in gamma."""
    return _wind_force(p, math.cos(psi), math.sin(psi), u, v, cx, cy, wind_x, wind_y)


@jit
def _acos(x):
    """arccos to 5e-8 rad without a library call (Abramowitz & Stegun 1964, 4.4.46: sqrt(1 - x) times a degree-7
    polynomial on 0 <= x <= 1, mirrored; its constant term 1.5707963050 taken as pi/2 exactly, so that the curve is
    continuous and symmetric through x = 0), about a third of the cost of ``math.acos`` here."""
    a = abs(x)
    if a > 1.0:
        a = 1.0
    poly = (_HALF_PI + a * (-0.2145988016 + a * (0.0889789874 + a * (-0.0501743046 + a * (
        0.0308918810 + a * (-0.0170881256 + a * (0.0066700901 - 0.0012624911 * a)))))))
    r = math.sqrt(1.0 - a) * poly
    return r if x >= 0.0 else math.pi - r


@jit
def _wind_force(p, c, s, u, v, cx, cy, wind_x, wind_y):
    urw = u + c * (cx - wind_x) + s * (cy - wind_y)
    vrw = v - s * (cx - wind_x) + c * (cy - wind_y)
    v2 = urw * urw + vrw * vrw
    if not v2 > 0.0 or p[P_WQY] <= 0.0:
        return 0.0, 0.0, 0.0
    vr = math.sqrt(v2)
    cg = urw / vr  # cos(gamma)
    sg = -vrw / vr  # sin(gamma)
    # Packed: P_WDEN_* = delta/2 (1 - CD_l / CD_t) bow / stern, P_WQX = 1/2 rho_air A_F, P_WQY = 1/2 rho_air A_L CD_t,
    # P_WQN = P_WQY L_oa.
    if cg >= 0.0:
        cdl_af = p[P_CDLB]
        k = p[P_WDEN_B]
    else:
        cdl_af = p[P_CDLS]
        k = p[P_WDEN_S]
    s2 = 2.0 * sg * cg
    inv = v2 / (1.0 - k * s2 * s2)
    gamma_abs = _acos(cg)  # |gamma| in [0, pi]
    y = p[P_WQY] * sg * inv
    return (-p[P_WQX] * cdl_af * cg * inv, y,
            p[P_WQN] * (p[P_WXC] / p[P_LOA] - 0.18 * (gamma_abs - 0.5 * math.pi)) * sg * inv)


@jit
def wave_force(p, env, psi, u):
    """Mean second-order wave force and moment (X N, Y N, N N m, body axes) in a long-crested sea (the
    environment row ``env``): the drift tables of the vessel (per unit rho g integral S alpha d omega) at the wave
    direction chi relative to the bow, plus the motion-induced added resistance from head to beam seas."""
    return _wave_force(p, env, math.cos(psi), math.sin(psi), u)


@jit
def _wave_force(p, env, c, s, u):
    # cos and sin of chi = (direction the waves travel) - psi, from the row's unit vector: no trigonometry.
    cw = env[E_WAVE_COS]
    sw = env[E_WAVE_SIN]
    cchi = cw * c + sw * s
    schi = sw * c - cw * s
    # Tables are uniform in cos(chi) from +1 (following seas) to -1 (head seas); Y and N are stored over sin(chi),
    # so they come out odd in chi (port-starboard symmetric waterline) and X even.
    x = (1.0 - cchi) * (0.5 * (WAVE_TABLE_ANGLES - 1))
    if x < 0.0:
        x = 0.0
    k = int(x)
    if k >= WAVE_TABLE_ANGLES - 1:
        k = WAVE_TABLE_ANGLES - 2
    f = x - k
    drift = env[E_WAVE_DRIFT]
    gx = p[P_WAVE_X + k] + f * (p[P_WAVE_X + k + 1] - p[P_WAVE_X + k])
    gy = p[P_WAVE_Y + k] + f * (p[P_WAVE_Y + k + 1] - p[P_WAVE_Y + k])
    gn = p[P_WAVE_N + k] + f * (p[P_WAVE_N + k + 1] - p[P_WAVE_N + k])
    fx = drift * gx
    fy = drift * gy * schi
    fn = drift * gn * schi * p[P_L]
    # Motion-induced added resistance, tabulated from head (cos chi = -1) to beam seas (0) and faded out to none
    # at 60 deg off the stern (cos chi = 0.5, a C1 smoothstep): following and quartering seas are neglected.
    per_mps = env[E_AWML_PER_MPS]
    if per_mps > 0.0 and cchi < 0.5:
        ch = (cchi + 1.0) * (AWML_HEADINGS - 1)  # 0 (head) ... 4 (beam)
        weight = 1.0
        if ch > AWML_HEADINGS - 1:
            weight = _smooth(1.0 - cchi * 2.0)
            ch = AWML_HEADINGS - 1.0
        kh = int(ch)
        if kh >= AWML_HEADINGS - 1:
            kh = AWML_HEADINGS - 2
        fh = ch - kh
        xs = max(u, 0.0) * per_mps
        ks = int(xs)
        fs = xs - ks
        if ks >= AWML_POINTS - 1:
            ks = AWML_POINTS - 2
            fs = 1.0
        i0 = E_AWML + kh * AWML_POINTS + ks
        i1 = i0 + AWML_POINTS
        low = env[i0] + fs * (env[i0 + 1] - env[i0])
        high = env[i1] + fs * (env[i1 + 1] - env[i1])
        fx -= weight * (low + fh * (high - low))
    return fx, fy, fn


@jit
def derivative(p, psi, u, v, r, delta, n, delta_c, n_c, current_x, current_y):
    """Time derivative of the full state of one vessel (kinematics over ground, actuators, MMG)."""
    return derivative_env(p, psi, u, v, r, delta, n, delta_c, n_c, current_x, current_y, None, False)


@jit_forces
def derivative_env(p, psi, u, v, r, delta, n, delta_c, n_c, current_x, current_y, env, use_env):
    """:func:`derivative` with the wind and wave forces of the environment row ``env`` when ``use_env``."""
    return _derivative_env(p, psi, u, v, r, delta, n, delta_c, n_c, current_x, current_y, env, use_env)


@jit_inline_forces
def _derivative_env(p, psi, u, v, r, delta, n, delta_c, n_c, current_x, current_y, env, use_env):
    """:func:`derivative_env`'s body, inlined into the RK4 stages (:func:`_rk4`)."""
    cpsi = math.cos(psi)
    spsi = math.sin(psi)
    xdot = u * cpsi - v * spsi + current_x
    ydot = u * spsi + v * cpsi + current_y
    wx = 0.0
    wy = 0.0
    wn = 0.0
    # ``env is None`` (the calm kernel) is pruned at compile time: no environment array is passed per stage, so no
    # reference counting of it either (measured: that pair per stage was a third of the calm kernel's slowdown).
    if env is not None and use_env:
        if env[E_WIND_ON] > 0.5:
            wx, wy, wn = _wind_force(p, cpsi, spsi, u, v, current_x, current_y, env[E_WIND_X], env[E_WIND_Y])
        if env[E_WAVE_DRIFT] != 0.0 or env[E_AWML_PER_MPS] > 0.0:
            gx, gy, gn = _wave_force(p, env, cpsi, spsi, u)
            wx += gx
            wy += gy
            wn += gn
    # One call site, so that the compiler inlines the force model once.
    udot, vdot, rdot = body_accelerations_ext(p, u, v, r, delta, n, wx, wy, wn, use_env)
    dmax = p[P_DMAX]
    target = _clip(delta_c, -dmax, dmax)
    if p[P_TRUD_S] > 0.0:
        ddot = _clip((target - delta) / p[P_TRUD_S], -p[P_DRATE], p[P_DRATE])
    else:
        ddot = 0.0  # a pure rate-limited servo: the integrator moves delta exactly (advance_vessel_env)
    n_target = _clip(n_c, p[P_NMIN], p[P_NMAX])
    ndot = _clip((n_target - n) / p[P_TN_S], -p[P_NRATE], p[P_NRATE])
    return xdot, ydot, r, udot, vdot, rdot, ddot, ndot


@jit_inline
def _rk4(p, x, y, psi, u, v, r, de, n, dc, nc, cx, cy, env, use_env, h, nsub):
    """``nsub`` classical RK4 steps of ``h`` seconds.  With a rudder lag (T_R > 0) delta is integrated as a state
    like the others; with a pure rate-limited servo (T_R = 0, the MMG standard) delta moves towards the command at
    the rate limit exactly, so the stages see delta at their own instants and RK4 meets no stiff mode.  One loop
    for both (a select per stage): four call sites of the derivative, not eight, all inlined with this loop into
    :func:`advance_vessel` and :func:`advance_vessel_env` (no call per stage: the hull's constants stay in registers
    across the stages; measured 2-10 % of the MMG step on the shared machine)."""
    servo = not p[P_TRUD_S] > 0.0
    dmax = p[P_DMAX]
    target = _clip(dc, -dmax, dmax)
    rate_h = h * p[P_DRATE]
    hh = 0.5 * h
    for _ in range(nsub):
        a1, b1, c1, d1, e1, f1, g1, k1 = _derivative_env(p, psi, u, v, r, de, n, dc, nc, cx, cy, env, use_env)
        de2 = de + _clip(target - de, -0.5 * rate_h, 0.5 * rate_h) if servo else de + hh * g1
        a2, b2, c2, d2, e2, f2, g2, k2 = _derivative_env(
            p, psi + hh * c1, u + hh * d1, v + hh * e1, r + hh * f1, de2, n + hh * k1, dc, nc, cx, cy, env, use_env)
        de3 = de2 if servo else de + hh * g2
        a3, b3, c3, d3, e3, f3, g3, k3 = _derivative_env(
            p, psi + hh * c2, u + hh * d2, v + hh * e2, r + hh * f2, de3, n + hh * k2, dc, nc, cx, cy, env, use_env)
        de4 = de + _clip(target - de, -rate_h, rate_h) if servo else de + h * g3
        a4, b4, c4, d4, e4, f4, g4, k4 = _derivative_env(
            p, psi + h * c3, u + h * d3, v + h * e3, r + h * f3, de4, n + h * k3, dc, nc, cx, cy, env, use_env)
        s6 = h / 6.0
        x += s6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        y += s6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        psi += s6 * (c1 + 2.0 * c2 + 2.0 * c3 + c4)
        u += s6 * (d1 + 2.0 * d2 + 2.0 * d3 + d4)
        v += s6 * (e1 + 2.0 * e2 + 2.0 * e3 + e4)
        r += s6 * (f1 + 2.0 * f2 + 2.0 * f3 + f4)
        de = de4 if servo else de + s6 * (g1 + 2.0 * g2 + 2.0 * g3 + g4)
        n += s6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x, y, psi, u, v, r, de, n


@jit_forces
def advance_vessel(p, state, i, dc, nc, cx, cy, dt):
    """Advance vessel ``i`` (row of ``state``, parameters ``p``) by ``dt`` seconds in place with fixed-step RK4,
    commands (dc, nc) held and current (cx, cy).

    The vessel is sub-stepped at most its own ``P_MAXSUB_S`` (0.1 L/U by default), because the rudder lag is the
    stiffest mode and fixed-step RK4 is stable on it only below about 0.28 L/U.  Returns False (and leaves the row
    as it was) if the state became non-finite or diverged.
    """
    return _advance_vessel(p, state, i, dc, nc, cx, cy, None, False, dt)


@jit_forces
def advance_vessel_env(p, state, i, dc, nc, cx, cy, env, use_env, dt):
    """:func:`advance_vessel` in wind and waves: ``env`` is the vessel's environment row (layout ``E_*``, built by
    :func:`marinetraffic.sim.dynamics.weather.environment`), held over the step; ``use_env`` False ignores it."""
    return _advance_vessel(p, state, i, dc, nc, cx, cy, env, use_env, dt)


# Both public steppers inline this body: advance_vessel calling advance_vessel_env out of line cost three more NRT
# refcount pairs per call (its own copies of the row and the state).
@jit_inline
def _advance_vessel(p, state, i, dc, nc, cx, cy, env, use_env, dt):
    nsub = int(math.ceil(dt / p[P_MAXSUB_S] - 1e-9))
    if nsub < 1:
        nsub = 1
    h = dt / nsub
    x = state[i, S_X]
    y = state[i, S_Y]
    psi = state[i, S_PSI]
    u = state[i, S_U]
    v = state[i, S_V]
    r = state[i, S_R]
    de = state[i, S_DELTA]
    n = state[i, S_N]
    x, y, psi, u, v, r, de, n = _rk4(p, x, y, psi, u, v, r, de, n, dc, nc, cx, cy, env, use_env, h, nsub)
    limit = _DIVERGENCE_SPEEDS * p[P_U]
    ok = (math.isfinite(x) and math.isfinite(y) and math.isfinite(psi) and math.isfinite(u)
          and math.isfinite(v) and math.isfinite(r) and math.isfinite(de) and math.isfinite(n)
          and abs(u) < limit and abs(v) < limit and abs(r) * p[P_L] < limit)
    if not ok:
        return False
    state[i, S_X] = x
    state[i, S_Y] = y
    state[i, S_PSI] = psi
    state[i, S_U] = u
    state[i, S_V] = v
    state[i, S_R] = r
    state[i, S_DELTA] = de
    state[i, S_N] = n
    return True


@jit
def advance(params, state, command, current, dt):
    """Advance every vessel by ``dt`` seconds in place (:func:`advance_vessel`).  Returns the index of the first
    vessel whose state became non-finite or diverged (its row is left as it was), or -1."""
    bad = -1
    for i in range(state.shape[0]):
        if not advance_vessel(params[i], state, i, command[i, C_DELTA], command[i, C_N], current[0], current[1],
                              dt):
            if bad < 0:
                bad = i
    return bad


@jit
def advance_env(params, state, command, current, env, dt):
    """:func:`advance` in wind and waves: ``env`` has one environment row per vessel (shape (N, ENV_SIZE))."""
    bad = -1
    for i in range(state.shape[0]):
        if not advance_vessel_env(params[i], state, i, command[i, C_DELTA], command[i, C_N], current[0],
                                  current[1], env[i], True, dt):
            if bad < 0:
                bad = i
    return bad


@jit
def derivatives(params, state, command, current, out):
    """Full state derivative of every vessel into ``out`` (same shape as ``state``)."""
    for i in range(state.shape[0]):
        d = derivative(params[i], state[i, S_PSI], state[i, S_U], state[i, S_V], state[i, S_R],
                       state[i, S_DELTA], state[i, S_N], command[i, C_DELTA], command[i, C_N],
                       current[0], current[1])
        for k in range(STATE_SIZE):
            out[i, k] = d[k]


def load_pure_python():
    """A second, independent copy of this module with the JIT switched off (a per-vessel pure-Python loop)."""
    import importlib.util
    import sys

    name = __name__ + "_pure_python"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, __file__)
    module = importlib.util.module_from_spec(spec)
    module._PURE_PYTHON = True
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module

