"""Four-quadrant propeller and rpm limits (issue 12): first quadrant bit for bit the K_T fit, thrust signs in every
quadrant, continuity at the quadrant boundaries, rudder inflow astern, and a crash-astern order that decelerates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.sim import dynamics, vessels
from marinetraffic.sim.dynamics import kernel, mmg

HULLS = [vessels.KCS, vessels.KCS_MMG_STANDARD, vessels.KVLCC2]


def _thrust(vessel, va, n, module=kernel):
    return module.propeller(mmg.pack_vessel(vessel), va, n)[0]


@pytest.mark.parametrize("vessel", HULLS, ids=lambda v: v.name)
def test_first_quadrant_is_the_kt_fit_bit_for_bit(vessel):
    n = vessel.design_rps
    d = vessel.propeller_diameter_m
    j0 = mmg.kt_zero_j(vessel)
    for j in np.linspace(0.0, j0, 23):
        va = j * n * d
        jj = va / (n * d)
        kt = vessel.k0 + vessel.k1 * jj + vessel.k2 * jj * jj
        expected = (1.0 - vessel.tp) * vessel.rho_kgpm3 * n * n * d ** 4 * kt
        # The same source run as plain Python evaluates the same expression, so it must agree to the bit; the
        # compiled kernel may round d**4 differently (refcheck holds it to today's trajectories).
        assert _thrust(vessel, va, n, kernel.load_pure_python()) == expected
        assert _thrust(vessel, va, n) == pytest.approx(expected, rel=1e-15, abs=1e-9)


def test_kt_zero_is_where_the_fit_gives_no_thrust():
    for vessel in HULLS:
        j0 = mmg.kt_zero_j(vessel)
        assert vessel.k0 + vessel.k1 * j0 + vessel.k2 * j0 * j0 == pytest.approx(0.0, abs=1e-12)
    assert mmg.kt_zero_j(vessels.KCS) == pytest.approx(1.0407, abs=1e-4)  # hand: (-0.439 + sqrt(0.3201)) / 0.1218


@pytest.mark.parametrize("vessel", HULLS, ids=lambda v: v.name)
def test_thrust_signs_in_the_four_quadrants(vessel):
    n = vessel.design_rps
    u = 0.5 * vessel.design_speed_mps
    assert _thrust(vessel, u, n) > 0          # 1st: ahead, screw ahead
    assert _thrust(vessel, u, -n) < 0         # 2nd: crash-back, screw astern while moving ahead
    assert _thrust(vessel, -u, -n) < 0        # 3rd: backing
    assert _thrust(vessel, -u, n) > 0         # 4th: screw ahead while moving astern
    assert _thrust(vessel, 0.0, -n) < 0       # astern bollard pull
    assert _thrust(vessel, u, 0.0) < 0        # a locked screw is a drag
    assert _thrust(vessel, -u, 0.0) > 0       # ... against the motion either way


@pytest.mark.parametrize("vessel", HULLS, ids=lambda v: v.name)
def test_thrust_is_continuous_at_the_quadrant_boundaries(vessel):
    n = vessel.design_rps
    d = vessel.propeller_diameter_m
    u = 0.5 * vessel.design_speed_mps
    scale = vessel.rho_kgpm3 * n * n * d ** 4 * vessel.k0  # bollard thrust
    eps = 1e-7
    j0 = mmg.kt_zero_j(vessel)
    pairs = [
        ((eps, n), (-eps, n)),                      # V_A = 0, screw ahead (1st / 4th)
        ((eps, -n), (-eps, -n)),                    # V_A = 0, screw astern (2nd / 3rd)
        ((u, eps), (u, -eps)),                      # n = 0 moving ahead
        ((-u, eps), (-u, -eps)),                    # n = 0 moving astern
        ((j0 * n * d * (1 - 1e-9), n), (j0 * n * d * (1 + 1e-9), n)),  # end of the K_T fit
    ]
    for a, b in pairs:
        assert _thrust(vessel, *a) == pytest.approx(_thrust(vessel, *b), abs=1e-5 * scale), (a, b)
    # The ahead bollard pull of the four-quadrant curve is the fit's k0 (the scaling), seen from the 4th quadrant.
    assert _thrust(vessel, -eps, n) == pytest.approx((1 - vessel.tp) * scale, rel=1e-6)


def test_ct_star_table_matches_the_published_locked_and_bollard_values():
    # Roddy, Hess & Faller (2006) B4-70 P/D 1.0: CT*(90 deg) = -0.7719 (locked screw; Tabaczek & Bugalski 2014
    # Table 1 give the same), ahead bollard K_T = CT*(0) pi/8 (0.7 pi)^2 = 0.450.
    assert kernel.ct_star(math.radians(90.0)) == pytest.approx(-0.7719, abs=1e-12)
    assert kernel.ct_star(0.0) * math.pi / 8 * (0.7 * math.pi) ** 2 == pytest.approx(0.450, abs=1e-3)
    assert kernel.ct_star(math.radians(92.5)) == pytest.approx(0.5 * (-0.7719 - 0.7329), abs=1e-12)
    assert kernel.ct_star(2 * math.pi) == pytest.approx(kernel.ct_star(0.0), abs=1e-12)


def test_rpm_command_is_limited_to_the_ships_range():
    vessel = vessels.KCS
    params = dynamics.pack([vessel])
    state = dynamics.straight_run_state([vessel], x_m=0.0, y_m=0.0, psi_rad=0.0, speed_mps=vessel.design_speed_mps)
    command = dynamics.hold_course_command(state)
    command[0, dynamics.C_N] = 3.0 * vessel.design_rps
    for _ in range(200):
        dynamics.step(params, state, command, 2.0)
    assert state[0, dynamics.S_N] == pytest.approx(vessel.rps_ahead_max, rel=1e-6)
    assert vessel.rps_ahead_max == pytest.approx(1.1 * vessel.design_rps)
    assert vessels.KVLCC2.rps_astern_max == pytest.approx(0.7 * vessels.KVLCC2.design_rps)
    assert vessels.KVLCC2.rps_ahead_max == pytest.approx(1.1 * vessels.KVLCC2.design_rps)


def test_crash_astern_decelerates_kcs():
    # Issue 12: with n < 0 the thrust used to go as n^2 with J = 0 and sped KCS up to 1.38 U.
    vessel = vessels.KCS
    params = dynamics.pack([vessel])
    state = dynamics.straight_run_state([vessel], x_m=0.0, y_m=0.0, psi_rad=0.0, speed_mps=vessel.design_speed_mps)
    command = dynamics.hold_course_command(state)
    command[0, dynamics.C_N] = -10.0 * vessel.design_rps  # clipped to full astern
    speeds = []
    for _ in range(120):
        dynamics.step(params, state, command, 2.0)
        speeds.append(state[0, dynamics.S_U])
    assert max(speeds) <= vessel.design_speed_mps * (1 + 1e-6)
    assert np.all(np.diff(speeds) < 0)
    assert speeds[-1] < 0.5 * vessel.design_speed_mps
    assert -vessel.rps_astern_max <= state[0, dynamics.S_N] < -0.95 * vessel.rps_astern_max


@pytest.mark.parametrize("vessel", [vessels.KCS_MMG_STANDARD, vessels.KVLCC2], ids=lambda v: v.name)
def test_rudder_in_astern_flow_turns_the_other_way(vessel):
    # Moving astern with the screw stopped, the rudder meets flow from aft: starboard rudder gives the opposite
    # yaw acceleration to the same rudder moving ahead.
    params = dynamics.pack([vessel])
    u = 0.3 * vessel.design_speed_mps
    ahead = np.zeros((1, dynamics.STATE_SIZE))
    ahead[0, dynamics.S_U] = u
    ahead[0, dynamics.S_DELTA] = math.radians(20)
    astern = ahead.copy()
    astern[0, dynamics.S_U] = -u
    cmd = np.array([[math.radians(20), 0.0]])
    r_ahead = dynamics.state_derivative(params, ahead, cmd)[0, dynamics.S_R]
    r_astern = dynamics.state_derivative(params, astern, cmd)[0, dynamics.S_R]
    assert r_ahead > 0 and r_astern < 0
