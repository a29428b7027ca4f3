"""The MMG kernel: equilibria, symmetry, convergence order, current, actuators, divergence errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.sim import dynamics, vessels
from marinetraffic.sim.dynamics import kernel

ALL_VESSELS = [vessels.KCS, vessels.KCS_MMG_STANDARD, vessels.KVLCC2]


def _start(vessel, speed_mps=None, rudder_rad=0.0, max_substep_nd=dynamics.DEFAULT_MAX_SUBSTEP_ND):
    speed = vessel.design_speed_mps if speed_mps is None else speed_mps
    params = dynamics.pack([vessel], max_substep_nd)
    state = dynamics.straight_run_state([vessel], x_m=0.0, y_m=0.0, psi_rad=0.0, speed_mps=speed)
    command = dynamics.hold_course_command(state)
    command[:, dynamics.C_DELTA] = rudder_rad
    return params, state, command


def _run(params, state, command, dt_s, steps, current=(0.0, 0.0)):
    for k in range(steps):
        dynamics.step(params, state, command, dt_s, current, step_index=k)
    return state


@pytest.mark.parametrize("vessel", ALL_VESSELS, ids=lambda v: v.name)
def test_straight_run_holds_design_speed(vessel):
    params, state, command = _start(vessel)
    dt = 0.3 * vessel.time_scale_s
    for _ in range(200):  # 60 L/U
        dynamics.step(params, state, command, dt)
        assert state[0, dynamics.S_U] / vessel.design_speed_mps == pytest.approx(1.0, abs=1e-3)
    assert state[0, dynamics.S_V] == pytest.approx(0.0, abs=1e-12)
    assert state[0, dynamics.S_PSI] == pytest.approx(0.0, abs=1e-12)


def test_kcs_design_rpm_is_the_papers_and_equilibrium_matches_reference():
    assert vessels.KCS.design_rpm == pytest.approx(115.5)
    params, state, command = _start(vessels.KCS)
    _run(params, state, command, 0.3 * vessels.KCS.time_scale_s, 400)  # 120 L/U: settled
    # kcs_mmg.md: at 115.5 rpm the straight-run equilibrium is u' = 0.99985.
    assert state[0, dynamics.S_U] / vessels.KCS.design_speed_mps == pytest.approx(0.99985, abs=2e-5)


def test_kvlcc2_catalogue_rpm_is_the_straight_run_equilibrium_exactly():
    # The catalogue stores the number (it must not import the force model); this keeps it in step with the model.
    assert vessels.KVLCC2.design_rps == dynamics.steady_rps(vessels.KVLCC2, vessels.KVLCC2.design_speed_mps)


def test_the_catalogue_does_not_import_the_dynamics():
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(vessels))
    imported = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert not [m for m in imported if "dynamics" in m]


@pytest.mark.parametrize("vessel", ALL_VESSELS, ids=lambda v: v.name)
@pytest.mark.parametrize("fraction", [0.4, 0.7, 1.2])
def test_steady_rps_holds_the_requested_speed(vessel, fraction):
    # The equilibrium itself: 1.2 U0 needs more than the ship's full-ahead rpm, so the limit is lifted here.
    vessel = vessel.replace(rps_ahead_max=math.inf)
    speed = fraction * vessel.design_speed_mps
    params, state, command = _start(vessel, speed_mps=speed)
    assert state[0, dynamics.S_N] == pytest.approx(dynamics.steady_rps(vessel, speed))
    _run(params, state, command, 0.3 * vessel.time_scale_s, 100)
    assert state[0, dynamics.S_U] == pytest.approx(speed, rel=1e-6)


@pytest.mark.parametrize("vessel", ALL_VESSELS, ids=lambda v: v.name)
def test_mirror_rudder_gives_mirror_path_for_symmetric_setting(vessel):
    # The gamma_R switch (and KVLCC2's wake constant C2) make the real hulls turn differently to port and
    # starboard; with one value each the model is symmetric and a mirrored rudder must give the exact mirror
    # image (y, psi, v, r, delta negated).
    symmetric = vessel.replace(gamma_neg=vessel.gamma_pos, wake_c2_neg=vessel.wake_c2_pos)
    dt = 0.3 * vessel.time_scale_s
    p1, s1, c1 = _start(symmetric, rudder_rad=math.radians(25))
    p2, s2, c2 = _start(symmetric, rudder_rad=math.radians(-25))
    for k in range(80):
        dynamics.step(p1, s1, c1, dt)
        dynamics.step(p2, s2, c2, dt)
    mirror = np.array([1, -1, -1, 1, -1, -1, -1, 1.0])
    np.testing.assert_allclose(s2[0], s1[0] * mirror, rtol=1e-9, atol=1e-9)
    assert abs(s1[0, dynamics.S_PSI]) > math.pi  # it really turned


def test_kcs_is_asymmetric_as_the_reference_says():
    # Reference: 35 deg starboard vs port tactical diameters differ (3.25 vs 3.03 L); the real hull is not mirrored.
    dt = 0.3 * vessels.KCS.time_scale_s
    p1, s1, c1 = _start(vessels.KCS, rudder_rad=math.radians(35))
    p2, s2, c2 = _start(vessels.KCS, rudder_rad=math.radians(-35))
    _run(p1, s1, c1, dt, 30)
    _run(p2, s2, c2, dt, 30)
    assert abs(s1[0, dynamics.S_Y]) != pytest.approx(abs(s2[0, dynamics.S_Y]), rel=1e-3)


def test_rk4_converges_with_fourth_order():
    # A smooth problem: start in a turn with the rudder already at its command, so the clipped actuator is idle.
    vessel = vessels.KCS
    big = 100.0  # no internal sub-stepping: each call is exactly one RK4 step of dt
    params = dynamics.pack([vessel], max_substep_nd=big)
    state0 = dynamics.straight_run_state([vessel], x_m=0.0, y_m=0.0, psi_rad=0.0,
                                         speed_mps=vessel.design_speed_mps)
    state0[0, dynamics.S_DELTA] = math.radians(15)
    command = dynamics.hold_course_command(state0)
    command[0, dynamics.C_DELTA] = math.radians(15)
    horizon = 4.0 * vessel.time_scale_s

    def integrate(steps):
        s = state0.copy()
        for _ in range(steps):
            dynamics.step(params, s, command, horizon / steps)
        return s[0, :6]

    reference = integrate(2048)
    errors = [np.max(np.abs((integrate(n) - reference) / (np.abs(reference) + 1.0))) for n in (32, 64, 128)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    assert all(3.6 < order < 4.4 for order in orders), (errors, orders)


@pytest.mark.parametrize("vessel", ALL_VESSELS, ids=lambda v: v.name)
def test_uniform_current_carries_the_ship_with_it(vessel):
    dt = 0.3 * vessel.time_scale_s
    current = (0.8, -1.3)  # m/s towards north-west... (x north, y east)
    p_calm, s_calm, c_calm = _start(vessel, rudder_rad=math.radians(10))
    p_cur, s_cur, c_cur = _start(vessel, rudder_rad=math.radians(10))
    steps = 50
    _run(p_calm, s_calm, c_calm, dt, steps)
    _run(p_cur, s_cur, c_cur, dt, steps, current=current)
    elapsed = steps * dt
    # Relative-velocity MMG: motion through the water is unchanged, over ground it is offset by current * t.
    np.testing.assert_allclose(s_cur[0, 2:], s_calm[0, 2:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s_cur[0, :2] - s_calm[0, :2], np.array(current) * elapsed, rtol=1e-9)


def test_rudder_actuator_rate_limit_and_lag():
    vessel = vessels.KCS
    dt = 0.05
    params, state, command = _start(vessel, rudder_rad=math.radians(35))
    previous = 0.0
    rates = []
    for _ in range(400):  # 20 s
        dynamics.step(params, state, command, dt)
        rates.append((state[0, dynamics.S_DELTA] - previous) / dt)
        previous = state[0, dynamics.S_DELTA]
    assert max(rates) <= vessel.rudder_rate_max_radps * (1 + 1e-9)
    assert max(rates) == pytest.approx(vessel.rudder_rate_max_radps, rel=1e-6)  # the limit is reached
    # 35 deg at 5 deg/s takes 7 s, then the lag closes the rest: after 20 s the rudder is at the command.
    assert state[0, dynamics.S_DELTA] == pytest.approx(math.radians(35), abs=1e-4)
    # A small step is rate-free: first-order lag with T_R = 0.1 L/U.
    params, state, command = _start(vessel, rudder_rad=math.radians(0.5))
    t_r = vessel.rudder_time_constant_nd * vessel.time_scale_s
    _run(params, state, command, t_r / 50, 50)
    assert state[0, dynamics.S_DELTA] == pytest.approx(math.radians(0.5) * (1 - math.exp(-1)), rel=1e-6)


def test_a_zero_rudder_time_constant_is_a_pure_rate_limited_servo():
    # The MMG standard's steering gear, KVLCC2's since 0.2 (0.1 had the IITM KCS lag T_R' = 0.1): 20 deg at
    # 2.32 deg/s takes 8.62 s, then the rudder sits exactly at the command.
    vessel = vessels.KVLCC2
    assert vessel.rudder_time_constant_nd == 0.0
    params, state, command = _start(vessel, rudder_rad=math.radians(20))
    rate = vessel.rudder_rate_max_radps
    for k in range(1, 21):
        dynamics.step(params, state, command, 0.5)
        expected = min(rate * 0.5 * k, math.radians(20))
        assert state[0, dynamics.S_DELTA] == pytest.approx(expected, abs=1e-12)


def test_rudder_command_is_saturated_at_the_angle_limit():
    params, state, command = _start(vessels.KCS, rudder_rad=math.radians(80))
    _run(params, state, command, 1.0, 60)
    assert state[0, dynamics.S_DELTA] == pytest.approx(vessels.KCS.rudder_max_rad, abs=1e-6)


def test_propeller_speed_follows_command_with_lag_and_rate_limit():
    vessel = vessels.KCS
    params, state, command = _start(vessel)
    command[0, dynamics.C_N] = 0.5 * vessel.design_rps
    dt = 1.0
    previous = state[0, dynamics.S_N]
    for _ in range(300):
        dynamics.step(params, state, command, dt)
        drop = previous - state[0, dynamics.S_N]
        assert drop <= vessel.rpm_rate_max_rpsps * dt * (1 + 1e-9)
        previous = state[0, dynamics.S_N]
    assert state[0, dynamics.S_N] == pytest.approx(0.5 * vessel.design_rps, rel=1e-3)
    assert state[0, dynamics.S_U] < 0.8 * vessel.design_speed_mps  # and the ship slowed down


def test_stopped_ship_gives_finite_forces():
    params = dynamics.pack(ALL_VESSELS)
    state = np.zeros((3, dynamics.STATE_SIZE))
    command = np.zeros((3, dynamics.COMMAND_SIZE))
    command[:, dynamics.C_DELTA] = 0.3
    derivative = dynamics.state_derivative(params, state, command)
    assert np.all(np.isfinite(derivative))
    _run(params, state, command, 5.0, 20)
    assert np.all(np.isfinite(state))


def test_divergence_raises_naming_vessel_and_step_and_keeps_other_ships():
    fleet = [vessels.KCS, vessels.KVLCC2]
    params = dynamics.pack(fleet)
    state = dynamics.straight_run_state(fleet, x_m=[0.0, 1000.0], y_m=0.0, psi_rad=0.0,
                                        speed_mps=[v.design_speed_mps for v in fleet])
    command = dynamics.hold_course_command(state)
    state[1, dynamics.S_V] = np.nan
    before = state[1].copy()
    with pytest.raises(dynamics.DynamicsError, match=r"vessel 1 \(tanker\) diverged at step 7") as info:
        dynamics.step(params, state, command, 5.0, names=["boxer", "tanker"], step_index=7)
    assert info.value.vessel_index == 1
    np.testing.assert_array_equal(state[1], before)  # left as it was
    assert state[0, dynamics.S_X] > 0  # the healthy ship moved on
    # An exploding state (absurd yaw rate) is caught too, not only NaN.
    state = dynamics.straight_run_state([vessels.KCS], x_m=0.0, y_m=0.0, psi_rad=0.0, speed_mps=1e4)
    with pytest.raises(dynamics.DynamicsError):
        dynamics.step(dynamics.pack([vessels.KCS]), state, dynamics.hold_course_command(state), 5.0)


def test_fleet_step_equals_each_ship_alone():
    rng = np.random.default_rng(3)
    fleet = [ALL_VESSELS[i % 3] for i in range(7)]
    params = dynamics.pack(fleet)
    state = dynamics.straight_run_state(fleet, x_m=rng.normal(0, 1e3, 7), y_m=rng.normal(0, 1e3, 7),
                                        psi_rad=rng.uniform(-3, 3, 7),
                                        speed_mps=[0.8 * v.design_speed_mps for v in fleet])
    command = dynamics.hold_course_command(state)
    command[:, dynamics.C_DELTA] = rng.uniform(-0.6, 0.6, 7)
    alone = []
    for i, vessel in enumerate(fleet):
        s = state[i:i + 1].copy()
        _run(params[i:i + 1], s, command[i:i + 1], 5.59, 30, current=(0.3, 0.2))
        alone.append(s[0])
    _run(params, state, command, 5.59, 30, current=(0.3, 0.2))
    np.testing.assert_array_equal(state, np.array(alone))


def test_pure_python_copy_is_the_same_model():
    pure = kernel.load_pure_python()
    assert pure.advance is not kernel.advance and not hasattr(pure.advance, "py_func")
    fleet = ALL_VESSELS
    params = dynamics.pack(fleet)
    state = dynamics.straight_run_state(fleet, x_m=0.0, y_m=0.0, psi_rad=0.0,
                                        speed_mps=[v.design_speed_mps for v in fleet])
    command = dynamics.hold_course_command(state)
    command[:, dynamics.C_DELTA] = [0.5, -0.3, 0.2]
    jit_state, py_state = state.copy(), state.copy()
    current = np.array([0.2, -0.1])
    for _ in range(10):
        kernel.advance(params, jit_state, command, current, 5.59)
        pure.advance(params, py_state, command, current, 5.59)
    np.testing.assert_allclose(jit_state, py_state, rtol=1e-12, atol=1e-9)


def test_substep_count_follows_each_vessels_time_scale():
    # One decision step of 0.3 L/U of KCS (5.59 s) is 3 sub-steps for KCS (0.1 L/U = 1.86 s) and 2 for KVLCC2
    # (0.1 L/U = 4.0 s): the result equals three / two explicit calls of one sub-step each.
    for vessel, nsub in ((vessels.KCS, 3), (vessels.KVLCC2, 2)):
        dt = 0.3 * vessels.KCS.time_scale_s
        params, state, command = _start(vessel, rudder_rad=0.4)
        manual = state.copy()
        dynamics.step(params, state, command, dt)
        for _ in range(nsub):
            dynamics.step(params, manual, command, dt / nsub)
        np.testing.assert_allclose(state, manual, rtol=1e-13, atol=1e-12)


def _reference_rk4(vessel, state, delta_c, n_c, current, dt):
    """advance_vessel's RK4 written out with kernel.derivative at every stage: the compiled stepper, with the
    derivative inlined into its stages, must equal it bit for bit."""
    p = dynamics.pack([vessel])[0]
    x, y, psi, u, v, r, de, n = (float(q) for q in state)
    nsub = max(int(math.ceil(dt / p[kernel.P_MAXSUB_S] - 1e-9)), 1)
    h = dt / nsub
    servo = not p[kernel.P_TRUD_S] > 0.0
    target = min(max(delta_c, -p[kernel.P_DMAX]), p[kernel.P_DMAX])
    rate_h = h * p[kernel.P_DRATE]
    hh = 0.5 * h

    def clip(q, lo, hi):
        return lo if q < lo else (hi if q > hi else q)

    def f(psi_, u_, v_, r_, de_, n_):
        return kernel.derivative(p, psi_, u_, v_, r_, de_, n_, delta_c, n_c, current[0], current[1])

    for _ in range(nsub):
        k1 = f(psi, u, v, r, de, n)
        de2 = de + clip(target - de, -0.5 * rate_h, 0.5 * rate_h) if servo else de + hh * k1[6]
        k2 = f(psi + hh * k1[2], u + hh * k1[3], v + hh * k1[4], r + hh * k1[5], de2, n + hh * k1[7])
        de3 = de2 if servo else de + hh * k2[6]
        k3 = f(psi + hh * k2[2], u + hh * k2[3], v + hh * k2[4], r + hh * k2[5], de3, n + hh * k2[7])
        de4 = de + clip(target - de, -rate_h, rate_h) if servo else de + h * k3[6]
        k4 = f(psi + h * k3[2], u + h * k3[3], v + h * k3[4], r + h * k3[5], de4, n + h * k3[7])
        s6 = h / 6.0
        x += s6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        y += s6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        psi += s6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
        u += s6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
        v += s6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
        r += s6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
        de = de4 if servo else de + s6 * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6])
        n += s6 * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7])
    return np.array([x, y, psi, u, v, r, de, n])


@pytest.mark.parametrize("vessel", ALL_VESSELS, ids=lambda v: v.name)
def test_the_inlined_rk4_is_bit_for_bit_the_plain_rk4(vessel):
    """Rudder commands that the servo reaches and that it chases, amidships from both signs of zero, and an astern
    propeller command."""
    params, state, command = _start(vessel)
    rng = np.random.default_rng(3)
    current = np.array([0.3, -0.2])
    dt = 0.3 * vessel.length_m / vessel.design_speed_mps
    commands = [0.0, -0.0, 0.02, -0.6, 0.6, 0.1, -0.0, 0.35]
    for k in range(120):
        command[0, dynamics.C_DELTA] = commands[k // 15] if k % 15 else float(rng.uniform(-0.7, 0.7))
        if k == 90:
            command[0, dynamics.C_N] = -0.5 * state[0, dynamics.S_N]
        expected = _reference_rk4(vessel, state[0], command[0, 0], command[0, 1], current, dt)
        kernel.advance(params, state, command, current, dt)
        np.testing.assert_array_equal(state[0], expected)

