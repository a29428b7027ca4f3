"""Vessel parameters: frozen dataclasses and the cited catalogue.

Every vessel carries its principal particulars in SI and its MMG force model in its own non-dimensional ("prime")
units, L = Lpp and U = design speed (forces / (1/2 rho L d U^2), moments / (1/2 rho L^2 d U^2), masses /
(1/2 rho L^2 d), inertia / (1/2 rho L^4 d)).  The model switches say which published variant of the MMG equations a
vessel follows, so that one kernel serves the paper group's KCS model and the MMG standard alike.

Catalogue
---------
``kcs``
    KRISO container ship exactly as in the seed paper group's model (IIT Madras, Deraj et al. 2023; hull
    derivatives from Yoshimura's SIMMAN 2008 analysis): hull forces in the drift-angle form scaled with the
    *design* speed, constant wake, gamma_R switched on beta - x'P r', fixed 115.5 rpm, rudder 5 deg/s with a
    first-order lag T_R' = 0.1.  This is the default ship.
``kcs-mmg-standard``
    The same ship with hull forces scaled by the *instantaneous* speed U^2 and r' = r L / U, as in the MMG standard
    (Yasukawa & Yoshimura 2015).  Nothing else changes, the gamma_R switch included.
``kvlcc2``
    KVLCC2 tanker, full scale (L = 320 m) at 15.5 kn, MMG standard method with its wake and rudder-inflow formulas
    (Yasukawa & Yoshimura 2015, J Mar Sci Technol 20:37-52, Tables 1-4).  Its 105.0 rpm is the straight-run
    self-propulsion point of *these* coefficients at 15.5 kn full scale (thrust = R'0 resistance), without the
    skin-friction correction of the model-scale 17.95 rps (that point belongs to the L7 model and over-propels a
    full-scale simulation).  Steering gear: 35 deg at 2.32 deg/s and nothing else, as in the MMG standard (0.1
    also carried the IITM KCS model's first-order lag T_R' = 0.1, which no KVLCC2 source has; removed in 0.2).
    Engine: full ahead 110 % and full astern 70 % of that rpm (no engine is published: stated assumptions).

    Formulation choices against the ``shipmmg`` package (which implements the same KVLCC2 set and agrees with this
    model to about 1e-7 on turning figures where the formulations coincide):

    * wake fraction: here the MMG-standard form (1 - w_P)/(1 - w_P0) = 1 + (1 - exp(-C1 |beta_P|)) (C2 - 1) with
      C1 = 2.0, C2 = 1.6 / 1.1; shipmmg uses w_P = w_P0 exp(-4 beta_P^2);
    * x'_P = -0.48 (Yasukawa & Yoshimura 2015, Table 4); shipmmg's test fixture uses -0.690;
    * velocities and equations at midship, as in the MMG standard (x_G = 11.2 m forward enters the mass matrix
      and Coriolis); shipmmg writes them at the centre of gravity;
    * r' and the drift in beta_P and beta_R from the instantaneous speed (MMG standard);
    * outside the standard's forward range (issue 12): the four-quadrant propeller and the low-speed hull blend
      described in :mod:`marinetraffic.sim.dynamics.kernel`, which shipmmg does not have.

Envelope
--------
Every entry carries an :class:`Envelope`: the range of steady speeds it is validated for (``service_speed_nd``)
and the instantaneous bounds of speed, drift and r' inside which its forces are documented
(:func:`marinetraffic.sim.dynamics.envelope.envelope_violation` checks a state).  ``kcs`` is the paper group's
model for the paper's own ship: 0.9-1.3 U0 (it scales hull forces with the design speed and has no low-speed or
astern forces).  ``kcs-mmg-standard`` and ``kvlcc2`` add a four-quadrant propeller and a low-speed hull, so their
envelope reaches rest, 0.5 U0 astern and any drift; the rpm command of every ship is limited to
[-rps_astern_max, rps_ahead_max].
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .. import units

HULL_SPEED_DESIGN = 0
"""Hull forces scaled with the design speed (the IITM KCS model)."""
HULL_SPEED_INSTANTANEOUS = 1
"""Hull forces scaled with the instantaneous speed U = |(u, v)| and r' = r L / U (the MMG standard)."""

DRIFT_ANGLE = 0
"""Hull polynomial in the drift angle beta = atan2(-v, u) (IITM form)."""
DRIFT_SINE = 1
"""Hull polynomial in -v' = -v/U = sin(beta) (the MMG standard's v'-form, odd coefficients sign-flipped)."""


@dataclass(frozen=True)
class Envelope:
    """Where a vessel's manoeuvring model is documented to be valid (all in the vessel's design-speed units).

    A state is inside when ``ahead_min_nd <= u/U0 <= ahead_max_nd`` (ahead motion) or ``|u|/U0 <=
    astern_max_nd`` (astern motion, u < 0), ``|drift| <= drift_max_rad`` and ``|r| L / U0 <= yaw_rate_max_nd``;
    :func:`marinetraffic.sim.dynamics.envelope.envelope_violation` says which bound a state breaks."""

    ahead_min_nd: float
    ahead_max_nd: float
    astern_max_nd: float
    drift_max_rad: float
    yaw_rate_max_nd: float
    note: str
    service_speed_nd: tuple[float, float] = (0.0, 1.3)
    """Validated range of steady (approach) speeds over U0: a ship whose motion the model integrates should start
    inside it (``scenario validate`` warns otherwise).  The instantaneous bounds above are wider, because a hard
    turn from a valid approach speed loses speed."""

    @property
    def reaches_rest(self) -> bool:
        """True when the documented envelope includes the ship at rest (needed by a crash-stop test)."""
        return self.ahead_min_nd <= 0.0

    def describe(self, design_speed_mps: float) -> str:
        from .. import units

        lo = units.mps_to_kn(self.ahead_min_nd * design_speed_mps)
        hi = units.mps_to_kn(self.ahead_max_nd * design_speed_mps)
        astern = units.mps_to_kn(self.astern_max_nd * design_speed_mps)
        s_lo, s_hi = self.service_speed_nd
        return (f"steady speeds {s_lo:g}-{s_hi:g} U0 ({units.mps_to_kn(s_lo * design_speed_mps):.1f}-"
                f"{units.mps_to_kn(s_hi * design_speed_mps):.1f} kn); "
                f"ahead {self.ahead_min_nd:g}-{self.ahead_max_nd:g} U0 ({lo:.1f}-{hi:.1f} kn), astern to "
                f"{self.astern_max_nd:g} U0 ({astern:.1f} kn), |drift| <= {math.degrees(self.drift_max_rad):.0f} "
                f"deg, |r'| <= {self.yaw_rate_max_nd:g}")


def cross_flow_cd_matching(vessel_coefficients: tuple[float, float, float], drift_rad: float,
                           drift_variable: int) -> float:
    """The cross-flow drag coefficient C_D at which the low-speed model's side force in pure drift equals the MMG
    polynomial's at ``drift_rad`` (the edge of the blend), so the blend starts without a jump in sway.

    Pure drift beta, r = 0, forces on 1/2 rho L d U^2: MMG Y' = Yb b + Ybbb b^3 (b = beta or sin beta); low-speed
    Y' = Yb sin(beta) cos(beta) + C_D sin^2(beta) (lift on u v, cross-flow drag on v |v|)."""
    yb, ybbb, _ = vessel_coefficients
    b = drift_rad if drift_variable == DRIFT_ANGLE else math.sin(drift_rad)
    mmg = yb * b + ybbb * b ** 3
    s, c = math.sin(drift_rad), math.cos(drift_rad)
    return (mmg - yb * s * c) / (s * s)


@dataclass(frozen=True)
class Vessel:
    """One hull with its MMG 3-DOF manoeuvring model.

    Hull coefficients are stored in the drift-variable form b (beta or sin beta, see ``drift_variable``):
    X'H = X0 q + Xbb b^2 + Xbr b r' + Xrr r'^2 + Xbbbb b^4, with q = u'^2 (or 1, ``resistance_on_u``);
    Y'H = Yb b + Yr r' + Ybbb b^3 + Ybbr b^2 r' + Ybrr b r'^2 + Yrrr r'^3; N'H likewise.
    With ``coriolis_added_mass`` False the added-mass Coriolis terms are folded into Xbr and Yr (IITM form).
    """

    name: str
    title: str
    citation: str

    # Principal particulars (SI).
    length_m: float
    beam_m: float
    draught_m: float
    displacement_m3: float
    design_speed_mps: float
    rho_kgpm3: float

    # Mass and added mass (non-dimensional).
    m_nd: float
    mx_nd: float
    my_nd: float
    jz_nd: float
    xg_nd: float
    kzz_nd: float

    # Hull derivatives (see class docstring for the form).
    X0: float
    Xbb: float
    Xbr: float
    Xrr: float
    Xbbbb: float
    Yb: float
    Yr: float
    Ybbb: float
    Ybbr: float
    Ybrr: float
    Yrrr: float
    Nb: float
    Nr: float
    Nbbb: float
    Nbbr: float
    Nbrr: float
    Nrrr: float

    # Propeller: K_T(J) = k0 + k1 J + k2 J^2, X_P = (1 - t_P) rho n^2 D^4 K_T.
    propeller_diameter_m: float
    k0: float
    k1: float
    k2: float
    tp: float
    wp0: float
    xp_nd: float
    design_rps: float
    # MMG-standard wake change in drift (C1, C2 for beta_P > 0 / < 0); wake_constant keeps w_P = w_P0.
    wake_constant: bool
    wake_c1: float
    wake_c2_pos: float
    wake_c2_neg: float

    # Rudder and hull-rudder interaction.
    rudder_area_m2: float
    f_alpha: float
    tr: float
    ah: float
    xh_nd: float
    xr_nd: float
    epsilon: float
    kappa: float
    eta: float
    lr_nd: float
    gamma_pos: float
    gamma_neg: float
    gamma_switch_x_nd: float
    """gamma_R = gamma_pos if beta - gamma_switch_x_nd r' > 0 else gamma_neg (IITM: x'P; MMG standard: l'R)."""

    # Model switches (see module constants).
    hull_speed_scaling: int
    drift_variable: int
    resistance_on_u: bool
    coriolis_added_mass: bool
    standard_inflow: bool
    """True: MMG-standard rudder inflow v_R = U gamma_R beta_R and r' = rL/U in beta_P, beta_R; False: IITM
    v'_R = gamma_R (v' + l'R r') with design-speed r'."""

    # Actuators.
    rudder_max_rad: float
    rudder_rate_max_radps: float
    rudder_time_constant_nd: float
    rpm_time_constant_s: float
    rpm_rate_max_rpsps: float

    # ---- the operating envelope (issue 12); defaults keep a model without them as it was --------------------
    rps_ahead_max: float = math.inf
    """Largest propeller command (rev/s, full ahead); commands are clipped to [-rps_astern_max, rps_ahead_max]."""
    rps_astern_max: float = math.inf
    """Largest astern propeller command (rev/s, a positive number: full astern is -rps_astern_max)."""
    low_speed_hull: bool = False
    """True: below ``low_speed_blend_nd`` (speed / design speed), beyond ``drift_blend_rad`` and beyond
    ``yaw_blend_nd`` the MMG polynomials are blended into a cross-flow low-speed model (see
    :mod:`marinetraffic.sim.dynamics.kernel`), which is finite and physical at rest, astern and at drift +-pi."""
    cross_flow_cd: float = 0.0
    """Sectional cross-flow drag coefficient of the low-speed hull model (on 1/2 rho d |v + x r| (v + x r) dx)."""
    low_speed_blend_nd: tuple[float, float] = (0.10, 0.25)
    """Speed (over the design speed) below which the hull is all low-speed model / above which all MMG."""
    drift_blend_rad: tuple[float, float] = (math.radians(30.0), math.radians(45.0))
    """|drift| up to which the hull is all MMG / from which all low-speed model."""
    yaw_blend_nd: tuple[float, float] = (1.0, 1.6)
    """|r'| = |r| L / U (instantaneous) up to which the hull is all MMG / from which all low-speed model."""
    envelope: "Envelope | None" = None
    """Where the model is documented to be valid; None: nowhere stated (treated as the design point)."""

    # ---- wind (Blendermann 1994) and waves (Faltinsen 1980 drift; Liu & Papanikolaou 2020 added resistance) ---
    length_overall_m: float = 0.0
    wind_area_front_m2: float = 0.0
    wind_area_lateral_m2: float = 0.0
    wind_centroid_x_m: float = 0.0
    """Longitudinal position of the centroid of the lateral wind area, from midship, positive forward."""
    wind_coefficients: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """Blendermann (1994) (CD_t, CD_l,AF bow, CD_l,AF stern, delta) of the ship type."""
    block_coefficient: float = 0.0
    waterplane_exponent: float = 0.0
    """Half-breadth of the model waterline y(x) = B/2 (1 - |2x/L|^p) with this p (C_WP = p / (p + 1))."""
    pitch_gyradius_nd: float = 0.25
    """k_yy / L, for the motion-induced added resistance (Liu & Papanikolaou 2020)."""

    @property
    def time_scale_s(self) -> float:
        """L / U: one unit of non-dimensional time in seconds."""
        return self.length_m / self.design_speed_mps

    @property
    def design_rpm(self) -> float:
        return units.rps_to_rpm(self.design_rps)

    def replace(self, **changes) -> "Vessel":
        """A copy with some parameters changed (e.g. a slower rudder)."""
        return dataclasses.replace(self, **changes)


_KCS_LENGTH = 230.0
_KCS_SPEED = units.froude_speed_mps(0.26, _KCS_LENGTH)

# Wind and wave particulars of KCS.  L_oa = 243.0 m and depth 19.0 m are the SIMMAN 2008 / Tokyo 2015 KCS
# particulars; the projected wind areas are *estimates* from them (no published value): freeboard 8.2 m over
# L_oa, five tiers of containers (13 m) over 0.8 Lpp, a deckhouse 25 m long and 20 m wide rising 15 m above the
# stack: A_L = 243 x 8.2 + 0.8 x 230 x 13 + 25 x 15 = 4760 m^2, A_F = 32.2 x (8.2 + 13) + 20 x 15 = 980 m^2,
# lateral centroid about 1 m abaft midship.  Blendermann (1994, Table 2; Fossen 2021 Table 10.2) "container ship,
# loaded": CD_t 0.90, CD_l,AF 0.55 bow and stern, delta 0.40.  Waterline: C_WP ~ 0.80 (p = 4).
_KCS_WEATHER = dict(
    length_overall_m=243.0, wind_area_front_m2=980.0, wind_area_lateral_m2=4760.0, wind_centroid_x_m=-1.0,
    wind_coefficients=(0.90, 0.55, 0.55, 0.40), block_coefficient=0.651, waterplane_exponent=4.0,
    pitch_gyradius_nd=0.25,
)

KCS = Vessel(
    name="kcs",
    title="KRISO container ship (KCS), IIT Madras MMG model of the seed paper",
    citation=(
        "Deraj et al. (2023), IIT Madras KCS MMG model (MarineAutonomy/Deep-Reinforcement-Learning-Based-Control-"
        "for-Ship-Navigation, src/kcs/kcs.py); hull derivatives from Yoshimura, SIMMAN 2008; particulars from "
        "SIMMAN 2008 KCS; Alam, Ramkumar Sudha & Somayajula, 'AI on the Water' (seed paper)."
    ),
    length_m=_KCS_LENGTH,
    beam_m=32.2,
    draught_m=10.8,
    displacement_m3=52030.0,
    design_speed_mps=_KCS_SPEED,
    rho_kgpm3=units.SEAWATER_DENSITY_KGPM3,
    m_nd=0.18228,
    mx_nd=0.00627,
    my_nd=0.15516,
    jz_nd=0.00927,
    xg_nd=-0.0148,
    kzz_nd=0.25,
    X0=-0.0167,
    Xbb=-0.0549,
    Xbr=-0.1084,  # (X'br - m'y), added-mass Coriolis folded in
    Xrr=-0.0120,
    Xbbbb=-0.0417,
    Yb=0.2252,
    Yr=0.0398,  # (Y'r - m'x), folded likewise
    Ybbb=1.7179,
    Ybbr=-0.4832,
    Ybrr=0.8341,
    Yrrr=-0.0050,
    Nb=0.1111,
    Nr=-0.0465,
    Nbbb=0.1752,
    Nbbr=-0.6168,
    Nbrr=0.0512,
    Nrrr=-0.0387,
    propeller_diameter_m=7.9,
    k0=0.5228,
    k1=-0.4390,
    k2=-0.0609,
    tp=0.207,
    wp0=0.355,
    xp_nd=-0.4565,
    design_rps=units.rpm_to_rps(115.5),
    wake_constant=True,
    wake_c1=0.0,
    wake_c2_pos=1.0,
    wake_c2_neg=1.0,
    rudder_area_m2=_KCS_LENGTH * 10.8 / 54.86,
    f_alpha=6.13 * 2.164 / (2.164 + 2.25),
    tr=0.258,
    ah=0.361,
    xh_nd=-0.436,
    xr_nd=-0.5,
    epsilon=0.956,
    kappa=0.633,
    eta=0.7979,
    lr_nd=-0.755,
    gamma_pos=0.492,
    gamma_neg=0.338,
    gamma_switch_x_nd=-0.4565,
    hull_speed_scaling=HULL_SPEED_DESIGN,
    drift_variable=DRIFT_ANGLE,
    resistance_on_u=True,
    coriolis_added_mass=False,
    standard_inflow=False,
    rudder_max_rad=math.radians(35.0),
    rudder_rate_max_radps=math.radians(5.0),
    rudder_time_constant_nd=0.1,
    # The paper's ship runs at a fixed rpm; a lag of a few tens of seconds is typical of a slow two-stroke
    # diesel answering the telegraph and only matters when a scenario changes the rpm under way.
    rpm_time_constant_s=20.0,
    rpm_rate_max_rpsps=units.rpm_to_rps(1.0),  # 1 rpm per second
    # KCS is a hull without an engine: no maximum continuous rating is published.  Full ahead is taken as 110 %
    # of the 115.5 rpm design point (so that every library speed up to 1 U stays inside) and full astern as 70 %
    # of it, the usual astern capability of a reversible slow-speed diesel (an assumption, not a KCS datum).
    rps_ahead_max=1.10 * units.rpm_to_rps(115.5),
    rps_astern_max=0.70 * units.rpm_to_rps(115.5),
    envelope=Envelope(
        ahead_min_nd=0.45, ahead_max_nd=1.3, astern_max_nd=0.0, drift_max_rad=math.radians(30.0),
        yaw_rate_max_nd=1.0, service_speed_nd=(0.9, 1.3),
        note=("the paper group's model scales hull forces with the design speed: validated at 24 kn only; its 35 "
              "deg steady turning diameter is 3.11 / 2.97 / 2.82 L for approach speeds of 0.9 / 1.0 / 1.3 U0 where "
              "the MMG standard gives 2.99 L at every speed (+4 % to -6 %; 3.20 L at 0.85 U0, 3.67 L at 0.7 U0); in "
              "a hard turn the speed may fall to 0.45 U0; no astern, low-speed or large-drift forces")),
    **_KCS_WEATHER,
)

KCS_MMG_STANDARD = KCS.replace(
    name="kcs-mmg-standard",
    title="KRISO container ship (KCS), hull forces scaled by the instantaneous speed (MMG standard)",
    hull_speed_scaling=HULL_SPEED_INSTANTANEOUS,
    low_speed_hull=True,
    cross_flow_cd=cross_flow_cd_matching((KCS.Yb, KCS.Ybbb, 0.0), math.radians(30.0), DRIFT_ANGLE),
    envelope=Envelope(
        ahead_min_nd=0.0, ahead_max_nd=1.3, astern_max_nd=0.5, drift_max_rad=math.pi, yaw_rate_max_nd=2.0,
        service_speed_nd=(0.0, 1.3),
        note=("MMG hull polynomials (instantaneous-speed scaling) above 0.25 U0 and |drift| < 30 deg, blended into a "
              "cross-flow low-speed model below 0.10 U0 or beyond 45 deg drift; four-quadrant propeller")),
)

_KVLCC2_LENGTH = 320.0
_KVLCC2_SCALE = _KVLCC2_LENGTH / 7.0  # full scale / L7 model, for the rudder height

KVLCC2 = Vessel(
    name="kvlcc2",
    title="KVLCC2 tanker, full scale, MMG standard method",
    citation=(
        "Yasukawa, H. & Yoshimura, Y. (2015). Introduction of MMG standard method for ship maneuvering predictions."
        " J Mar Sci Technol 20:37-52 (KVLCC2 L7 coefficients, full-scale particulars)."
    ),
    length_m=_KVLCC2_LENGTH,
    beam_m=58.0,
    draught_m=20.8,
    displacement_m3=312600.0,
    design_speed_mps=units.kn_to_mps(15.5),
    rho_kgpm3=units.SEAWATER_DENSITY_KGPM3,
    m_nd=2.0 * 312600.0 / (_KVLCC2_LENGTH**2 * 20.8),
    mx_nd=0.022,
    my_nd=0.223,
    jz_nd=0.011,
    xg_nd=11.2 / _KVLCC2_LENGTH,
    kzz_nd=0.25,
    # MMG-standard v'-form converted to the sin(beta) = -v' form: odd powers of v' flip sign.
    X0=-0.022,  # -R'0
    Xbb=-0.040,
    Xbr=-0.002,
    Xrr=0.011,
    Xbbbb=0.771,
    Yb=0.315,
    Yr=0.083,
    Ybbb=1.607,
    Ybbr=0.379,
    Ybrr=0.391,
    Yrrr=0.008,
    Nb=0.137,
    Nr=-0.049,
    Nbbb=0.030,
    Nbbr=-0.294,
    Nbrr=-0.055,
    Nrrr=-0.013,
    propeller_diameter_m=9.86,
    k0=0.2931,
    k1=-0.2753,
    k2=-0.1385,
    tp=0.220,
    wp0=0.40,
    xp_nd=-0.48,
    # The straight-run propeller equilibrium at 15.5 kn (:func:`marinetraffic.sim.dynamics.steady_rps`, 105.01 rpm),
    # stored rather than computed so that the catalogue does not import the force model; a test keeps it exact.
    design_rps=1.750244082586394,
    wake_constant=False,
    wake_c1=2.0,
    wake_c2_pos=1.6,
    wake_c2_neg=1.1,
    rudder_area_m2=112.5,
    f_alpha=2.747,
    tr=0.387,
    ah=0.312,
    xh_nd=-0.464,
    xr_nd=-0.5,
    epsilon=1.09,
    kappa=0.50,
    eta=9.86 / (0.345 * _KVLCC2_SCALE),
    lr_nd=-0.710,
    gamma_pos=0.640,
    gamma_neg=0.395,
    gamma_switch_x_nd=-0.710,
    hull_speed_scaling=HULL_SPEED_INSTANTANEOUS,
    drift_variable=DRIFT_SINE,
    resistance_on_u=False,
    coriolis_added_mass=True,
    standard_inflow=True,
    rudder_max_rad=math.radians(35.0),
    rudder_rate_max_radps=math.radians(2.32),
    # The MMG standard (Yasukawa & Yoshimura 2015) and shipmmg model the steering gear by its rate alone:
    # T_R' = 0 selects the kernel's exact rate-limited servo.  0.1 carried the IITM KCS model's first-order lag
    # T_R' = 0.1 here, which no KVLCC2 source has (10/10 overshoots 5.30 / 14.58 deg with it, 5.02 / 13.96 without).
    rudder_time_constant_nd=0.0,
    rpm_time_constant_s=30.0,
    rpm_rate_max_rpsps=0.01,
    # No engine is published for KVLCC2: full ahead 110 % (as for KCS) and full astern 70 % of the 15.5 kn
    # self-propulsion rpm, stated assumptions (0.1 had no bound; 0.2's first part 200 %).
    rps_ahead_max=0.0,  # set below with design_rps
    rps_astern_max=0.0,
    low_speed_hull=True,
    cross_flow_cd=cross_flow_cd_matching((0.315, 1.607, 0.0), math.radians(30.0), DRIFT_SINE),
    envelope=Envelope(
        ahead_min_nd=0.0, ahead_max_nd=1.3, astern_max_nd=0.5, drift_max_rad=math.pi, yaw_rate_max_nd=2.0,
        note=("MMG standard above 0.25 U0 and |drift| < 30 deg, blended into a cross-flow low-speed model below "
              "0.10 U0 or beyond 45 deg drift; four-quadrant propeller")),
    # L_oa 325.5 m and depth 30.0 m: KVLCC2 particulars (SIMMAN 2008).  Wind areas are estimates: freeboard 9.2 m
    # over L_oa plus an aft deckhouse 40 m long, 45 m wide and 25 m high: A_L = 325.5 x 9.2 + 40 x 25 = 4000 m^2,
    # A_F = 58 x 9.2 + 45 x 25 = 1660 m^2, lateral centroid (2995 m^2 at +5 m, 1000 m^2 at -135 m) 30 m abaft
    # midship.  Blendermann (1994) "tanker, loaded": CD_t 0.70, CD_l,AF 0.90 bow / 0.55 stern, delta 0.40.
    # Waterline C_WP ~ 0.90 (p = 9), C_B 0.810.
    length_overall_m=325.5, wind_area_front_m2=1660.0, wind_area_lateral_m2=4000.0, wind_centroid_x_m=-30.0,
    wind_coefficients=(0.70, 0.90, 0.55, 0.40), block_coefficient=0.810, waterplane_exponent=9.0,
    pitch_gyradius_nd=0.25,
)


KVLCC2 = KVLCC2.replace(rps_ahead_max=1.10 * KVLCC2.design_rps, rps_astern_max=0.70 * KVLCC2.design_rps)

CATALOGUE: dict[str, Vessel] = {v.name: v for v in (KCS, KCS_MMG_STANDARD, KVLCC2)}
"""Every built-in vessel type by name (the names scenario files use)."""


def get_vessel(name: str) -> Vessel:
    """The catalogue entry for ``name``; a clear error lists the known types."""
    try:
        return CATALOGUE[name]
    except KeyError:
        from ..names import did_you_mean

        known = ", ".join(sorted(CATALOGUE))
        close = did_you_mean(name, CATALOGUE)
        raise KeyError(f"unknown vessel type {name!r}; {close + ' ' if close else ''}known types: {known}") from None
