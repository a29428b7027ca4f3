"""SB-MPC avoider: COLREG roles (colregs' classifier under the planner's rule), cost terms, and closed-loop
encounters on the KCS MMG model."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from marinetraffic.sim import dynamics
from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import (ROLE_GIVE_WAY, ROLE_HEAD_ON, ROLE_NONE, ROLE_OF_SITUATION, ROLE_OVERTAKEN,
                                         ROLE_OVERTAKING, ROLE_STAND_ON, ROLE_STAND_ON_ACTING, PathRef, SbMpc,
                                         SbMpcParams, SbMpcState, Targets, classify)
from marinetraffic.gnc.risk import cpa
from marinetraffic.gnc.control import PidGains, PidState, pid_step
from marinetraffic.geometry import body_to_earth, ssa
from marinetraffic.gnc.guidance import LosParams, LosState, leg_reference, los_step
from marinetraffic.gnc.route import Routes
from marinetraffic.sim.vessels import KCS

L = KCS.length_m
U = KCS.design_speed_mps
DT = 0.3 * KCS.time_scale_s


# ---- roles ---------------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("tgt_pos, tgt_course_deg, role", [
    ((20.0, 0.0), 180.0, ROLE_HEAD_ON),
    ((20.0, 0.3), 179.0, ROLE_HEAD_ON),
    ((10.0, 10.0), -90.0, ROLE_GIVE_WAY),  # from starboard, heading west
    ((10.0, -10.0), 90.0, ROLE_STAND_ON),  # from port, heading east
    ((5.0, 0.0), 0.0, ROLE_OVERTAKING),  # slower ship ahead on the same course
    ((-5.0, 0.5), 0.0, ROLE_OVERTAKEN),  # faster ship astern
    # Reciprocal course but bearing 8.5 deg to starboard, outside the 5 deg head-on sector: a crossing, give way.
    ((20.0, 3.0), 180.0, ROLE_GIVE_WAY),
    ((20.0, -3.0), 180.0, ROLE_STAND_ON),
])
def test_two_angle_classification(tgt_pos, tgt_course_deg, role):
    c = math.radians(tgt_course_deg)
    got = classify(np.zeros(2), 0.0, np.array(tgt_pos) * L, U * np.array([math.cos(c), math.sin(c)]),
                   SbMpcParams(), True)
    assert int(got) == role


def test_no_role_without_risk():
    got = classify(np.zeros(2), 0.0, np.array([20 * L, 0.0]), np.array([-U, 0.0]), SbMpcParams(), False)
    assert int(got) == ROLE_NONE


# ---- single plans --------------------------------------------------------------------------------------------------

def plan_once(targets, psi_d=0.0, state=None, params=None, **kw):
    planner = SbMpc(params)
    state = planner.initial_state(1) if state is None else state
    return planner.plan(state, np.zeros((1, 2)), np.array([[U, 0.0]]), np.array([psi_d]), [L], [U], targets,
                        return_info=True, **kw)


def test_nothing_near_keeps_the_nominal_course():
    empty = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    offset, state, info = plan_once(empty)
    assert offset[0] == 0.0 and state.course_offset_rad[0] == 0.0
    diverging = Targets([[-10 * L, 5 * L]], [[-U, 0.0]], [L / 2])  # astern and opening
    offset, _, info = plan_once(diverging)
    assert offset[0] == 0.0 and info.roles[0, 0] == ROLE_NONE


def test_head_on_plan_turns_to_starboard():
    targets = Targets([[30 * L, 0.0]], [[-U, 0.0]], [L / 2])
    offset, _, info = plan_once(targets)
    assert info.roles[0, 0] == ROLE_HEAD_ON
    assert offset[0] > 0.0
    # The mirror-image port offset is strictly worse.
    offsets = np.radians(SbMpcParams().course_offsets_deg)
    j = int(np.argmin(np.abs(offsets + offset[0])))
    assert info.cost[0, j] > info.cost[0, info.choice[0]]


def test_cost_terms_deviation_and_hysteresis():
    params = SbMpcParams()
    empty = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    offsets = np.radians(params.course_offsets_deg)
    last = math.radians(30.0)
    _, _, info = plan_once(empty, state=SbMpcState(np.array([last]), np.ones(1), np.zeros((1, 0), int)))
    k_chi = np.where(offsets < 0, params.k_chi_port, params.k_chi_starboard)
    expected = k_chi * (offsets / (math.pi / 2)) ** 2 + params.k_dchi * ((offsets - last) / (math.pi / 2)) ** 2
    assert info.cost[0] == pytest.approx(expected)
    # Port offsets cost more than the same starboard ones when nothing else differs.
    _, _, info0 = plan_once(empty)
    assert np.all(info0.cost[0][offsets < 0] > info0.cost[0][offsets > 0][::-1])


def test_plans_are_vectorised_and_deterministic():
    planner = SbMpc()
    pos = np.array([[0.0, 0.0], [0.0, 20 * L]])
    vel = np.array([[U, 0.0], [U, 0.0]])
    targets = Targets([[30 * L, 0.0], [15 * L, 30 * L], [12 * L, 0.5 * L]], [[-U, 0.0], [0.0, -U], [0.0, 0.0]],
                      [L / 2, L / 2, L])
    state = planner.initial_state(2)
    both = planner.plan(state, pos, vel, np.zeros(2), [L, L], [U, U], targets, return_info=True)
    again = planner.plan(state, pos, vel, np.zeros(2), [L, L], [U, U], targets, return_info=True)
    assert np.array_equal(both[0], again[0]) and np.array_equal(both[2].cost, again[2].cost)
    for i in range(2):
        one = planner.plan(state.take([i]), pos[i:i + 1], vel[i:i + 1], np.zeros(1), [L], [U], targets,
                           return_info=True)
        assert one[0][0] == both[0][i]
        assert one[2].cost[0] == pytest.approx(both[2].cost[i])


def test_target_mask_excludes_targets():
    targets = Targets([[30 * L, 0.0]], [[-U, 0.0]], [L / 2])
    offset, _, info = plan_once(targets, target_mask=np.array([[False]]))
    assert offset[0] == 0.0 and info.roles[0, 0] == -1


# ---- closed loops on KCS -------------------------------------------------------------------------------------------

def encounter(starts_L, courses_deg, routes_L, avoid, obstacles_L=(), steps=150):
    """All ships are KCS under LOS-PID; those with ``avoid`` add the SB-MPC offset.  Circle obstacles (x, y, r) in L.
    Returns positions (steps+1, N, 2) in L, offsets (steps, N) and the roles own ship 0 saw (steps, M)."""
    n = len(starts_L)
    fleet = [KCS] * n
    params = dynamics.pack(fleet)
    state = dynamics.straight_run_state(fleet, x_m=[s[0] * L for s in starts_L], y_m=[s[1] * L for s in starts_L],
                                        psi_rad=np.radians(courses_deg), speed_mps=U)
    routes = Routes.from_lists([np.asarray(r, float) * L for r in routes_L])
    gains, pid = LosParams().resolve(np.full(n, L), U), PidGains().resolve(np.full(n, L), U)
    gstate, cstate = LosState.initial(n, routes), PidState.initial(n)
    planner = SbMpc()
    mstate = planner.initial_state(n)
    obstacles = np.asarray(obstacles_L, float).reshape(-1, 3)
    command = dynamics.hold_course_command(state)
    mask = np.ones((n, n + len(obstacles)), dtype=bool)
    mask[np.arange(n), np.arange(n)] = False
    positions, offsets, roles = [state[:, :2] / L], [], []
    for _ in range(steps):
        psi_d, gstate = los_step(gains, gstate, routes, state[:, 0], state[:, 1], state[:, 3], state[:, 4],
                                 state[:, 2], DT)
        vx, vy = body_to_earth(state[:, 3], state[:, 4], state[:, 2])
        targets = Targets(np.vstack([state[:, :2], obstacles[:, :2] * L]),
                          np.vstack([np.column_stack([vx, vy]), np.zeros((len(obstacles), 2))]),
                          np.concatenate([np.full(n, L / 2), obstacles[:, 2] * L]))
        offset, mstate, info = planner.plan(mstate, state[:, :2], np.column_stack([vx, vy]), psi_d, np.full(n, L),
                                            np.full(n, U), targets, target_mask=mask,
                                            path=PathRef(*leg_reference(gains, gstate, routes)), return_info=True)
        offset = np.where(avoid, offset, 0.0)
        command[:, 0], cstate = pid_step(pid, cstate, state[:, 2], ssa(psi_d + offset), state[:, 5], DT)
        dynamics.step(params, state, command, DT)
        positions.append(state[:, :2] / L)
        offsets.append(offset)
        roles.append(info.roles[0])
    return np.array(positions), np.array(offsets), np.array(roles)


HEAD_ON = dict(starts_L=[(0, 0), (40, 0)], courses_deg=[0, 180], routes_L=[[(0, 0), (80, 0)], [(40, 0), (-40, 0)]])


def _side_at_cpa(pos, own=0, other=1):
    """Distance at the closest approach (L) and the side of own ship the other ship is on there (+1 starboard)."""
    rel = pos[:, other] - pos[:, own]
    dist = np.hypot(rel[:, 0], rel[:, 1])
    k = int(dist.argmin())
    heading = pos[min(k + 1, len(pos) - 1), own] - pos[max(k - 1, 0), own]
    side = np.sign(heading[0] * rel[k, 1] - heading[1] * rel[k, 0])
    return dist.min(), side, k


def test_head_on_alters_to_starboard_and_passes_port_to_port():
    # Own ship avoids, the other holds its track.  Measured: first offset +75 deg, no port offset before the CPA,
    # CPA 7.1 L with the other ship on own ship's port side.  Bound: 4 L, above d_safe = 0.5 L + 0.5 L + 2 L.
    pos, offsets, roles = encounter(**HEAD_ON, avoid=[True, False])
    dmin, side, k = _side_at_cpa(pos)
    assert offsets[0, 0] > 0.0, "the first action is a starboard alteration"
    assert np.all(offsets[:k, 0] >= 0.0), "no port alteration before the closest approach"
    assert side < 0, "the other ship is passed on own ship's port side"
    assert dmin > 4.0
    assert np.all(roles[:k, 1] == ROLE_HEAD_ON), "the role stays latched while own ship manoeuvres"
    assert abs(pos[-1, 0, 1]) < 0.3, "back on the track afterwards"


def test_head_on_both_avoiding_pass_port_to_port():
    pos, offsets, _ = encounter(**HEAD_ON, avoid=[True, True])
    dmin, side, k = _side_at_cpa(pos)
    assert side < 0 and dmin > 3.0  # measured 4.95 L
    assert offsets[0, 0] > 0.0 and offsets[0, 1] > 0.0
    assert pos[k, 0, 1] > 0.0 > pos[k, 1, 1], "each ship is to its own starboard of the common track"


def test_give_way_crossing_passes_astern():
    # Target from starboard heading west across own ship's track (meeting at (20, 0) L at 20 t').
    pos, offsets, roles = encounter([(0, 0), (20, 20)], [0, -90], [[(0, 0), (80, 0)], [(20, 20), (20, -60)]],
                                    avoid=[True, False])
    assert roles[0, 1] == ROLE_GIVE_WAY
    active = roles[:, 1] == ROLE_GIVE_WAY
    assert np.all(offsets[active, 0] >= 0.0), "no port alteration while giving way"
    # Own ship crosses the target's track (x = 20 L) only after the target has passed it (target y < own y).
    k = int(np.argmax(pos[:, 0, 0] > 20.0))
    assert k > 0 and pos[k, 1, 1] < pos[k, 0, 1] - 3.0
    dmin, _, _ = _side_at_cpa(pos)
    assert dmin > 4.0  # measured 7.0 L


def test_stand_on_keeps_course_while_the_give_way_ship_acts():
    # Own ship stands on (target from port); the target avoids.  Measured: own ship never deviates, CPA 7.0 L.
    pos, offsets, roles = encounter([(0, 0), (20, -20)], [0, 90], [[(0, 0), (80, 0)], [(20, -20), (20, 60)]],
                                    avoid=[True, True])
    assert roles[0, 1] == ROLE_STAND_ON
    assert np.all(offsets[:, 0] == 0.0)
    assert offsets[0, 1] > 0.0  # the give-way ship alters to starboard at once
    assert _side_at_cpa(pos)[0] > 4.0


def test_stand_on_acts_when_the_give_way_ship_does_not():
    # Measured: holds course for 20 steps, then alters to starboard (role "acting"), CPA 3.0 L: hulls (1 L) clear.
    pos, offsets, roles = encounter([(0, 0), (20, -20)], [0, 90], [[(0, 0), (80, 0)], [(20, -20), (20, 60)]],
                                    avoid=[True, False])
    first = int(np.argmax(offsets[:, 0] != 0.0))
    assert first >= 10 and np.all(offsets[:first, 0] == 0.0)
    assert offsets[first, 0] > 0.0 and roles[first, 1] == ROLE_STAND_ON_ACTING
    assert np.all(offsets[:, 0] >= 0.0), "no port alteration for a ship on own port side (Rule 17(c))"
    assert _side_at_cpa(pos)[0] > 2.0


def test_keeps_clear_of_a_static_obstacle_on_the_path():
    # Radius 1 L, 15 L ahead on the track.  Measured: 3.5 L clearance from its edge, back on the track after.
    pos, offsets, _ = encounter([(0, 0)], [0], [[(0, 0), (40, 0)]], avoid=[True], obstacles_L=[(15, 0, 1.0)],
                                steps=120)
    clearance = np.hypot(pos[:, 0, 0] - 15, pos[:, 0, 1]) - 1.0
    assert clearance.min() > 2.0
    assert offsets[0, 0] > 0.0  # to starboard: cheaper than port by the asymmetric deviation weight
    assert pos[-1, 0, 0] > 27.0 and abs(pos[-1, 0, 1]) < 0.3


def test_closed_loop_is_deterministic():
    a = encounter(**HEAD_ON, avoid=[True, True], steps=40)
    b = encounter(**HEAD_ON, avoid=[True, True], steps=40)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


# ---- the classifier is colregs' (issue 9): the planner gets exactly the roles it got before ---------------------

def _classify_before_issue_9(own_pos_m, own_course_rad, tgt_pos_m, tgt_vel_mps, params, risky):
    """Frozen copy of the planner's own classifier before it moved to marinetraffic.gnc.colregs (degrees, strict
    edges, no rule for the open region): the reference the property tests hold the new path to."""
    rel = np.asarray(tgt_pos_m) - np.asarray(own_pos_m)
    tv = np.asarray(tgt_vel_mps)
    tgt_course = np.arctan2(tv[..., 1], tv[..., 0])
    theta_t = np.degrees(np.mod(np.arctan2(rel[..., 1], rel[..., 0]) - own_course_rad, 2 * np.pi))
    theta_o = np.degrees(np.mod(np.arctan2(-rel[..., 1], -rel[..., 0]) - tgt_course, 2 * np.pi))
    theta_t = np.where(theta_t > 360.0 - 1e-9, 0.0, theta_t)
    theta_o = np.where(theta_o > 360.0 - 1e-9, 0.0, theta_o)
    cross, over, ho = params.crossing_limit_deg, params.overtaking_limit_deg, params.head_on_half_width_deg

    def ahead(theta):
        return (theta <= over) | (theta >= 360.0 - over)

    def astern(theta):
        return (theta > cross) & (theta < 360.0 - cross)

    overtaking = astern(theta_o) & ahead(theta_t)
    overtaken = astern(theta_t) & ahead(theta_o)
    head_on = (np.minimum(theta_t, 360.0 - theta_t) < ho) & (np.minimum(theta_o, 360.0 - theta_o) < ho)
    give_way = (theta_t > 0.0) & (theta_t < cross)
    stand_on = theta_t > 360.0 - cross
    role = np.select([overtaking, overtaken, head_on, give_way, stand_on],
                     [ROLE_OVERTAKING, ROLE_OVERTAKEN, ROLE_HEAD_ON, ROLE_GIVE_WAY, ROLE_STAND_ON], ROLE_NONE)
    return np.where(risky, role, ROLE_NONE)


def _clear_of_edges(own_pos, course, tgt_pos, tgt_vel, params, margin=1e-12):
    """Both bearings farther than ``margin`` rad from every sector edge other than dead ahead.  On an edge itself
    the old code compared degrees and the classifier compares radians: the two conversions may round to
    opposite sides there (a 7.5 deg grid of geometries finds such cases within 1e-15 rad of 67.5 and 112.5 deg)."""
    theta_t, theta_o = colregs.encounter_bearings(own_pos, course, tgt_pos, np.arctan2(tgt_vel[..., 1],
                                                                                       tgt_vel[..., 0]))
    edges = np.radians([params.head_on_half_width_deg, params.overtaking_limit_deg, params.crossing_limit_deg,
                        360.0 - params.crossing_limit_deg, 360.0 - params.overtaking_limit_deg,
                        360.0 - params.head_on_half_width_deg])
    return np.all(np.abs(np.stack([theta_t, theta_o])[..., None] - edges) > margin, axis=(0, -1))


def test_roles_are_the_legacy_sector_codes_in_one_map():
    assert [int(ROLE_OF_SITUATION[k]) for k in range(len(colregs.SECTOR_SITUATIONS))] == [
        ROLE_NONE, ROLE_OVERTAKING, ROLE_OVERTAKEN, ROLE_HEAD_ON, ROLE_GIVE_WAY, ROLE_STAND_ON]
    rule = SbMpcParams(head_on_half_width_deg=7.0, crossing_limit_deg=100.0).sectors
    assert rule == replace(colregs.SBMPC_SECTORS, head_on_half_width_deg=7.0, stern_sector_edge_deg=100.0)
    assert not rule.closed_edges and rule.open_region == colregs.OPEN_REGION_NONE
    with pytest.raises(ValueError):
        SbMpcParams(crossing_limit_deg=80.0)


def test_planner_rule_differs_from_the_closed_edge_rule_where_it_always_did():
    # Target exactly dead ahead on a crossing course: the closed-edge sector rule (version 1's judge) gives a
    # starboard crossing, the planner's strict edges nothing.
    ahead = (np.zeros(2), 0.0, np.array([10 * L, 0.0]), np.array([0.0, -U]))
    assert int(classify(*ahead, SbMpcParams(), True)) == ROLE_NONE
    theta_t, theta_o = colregs.encounter_bearings(ahead[0], 0.0, ahead[2], -math.pi / 2)
    closed = colregs.SectorRule()
    assert int(colregs.planner_sector_codes(theta_t, theta_o, closed)) == colregs.SECTOR_GIVE_WAY
    # The open region (target abaft the beam, own ship on the target's beam): the complement, no role here.
    theta_t, theta_o = math.radians(150.0), math.radians(90.0)
    assert int(colregs.planner_sector_codes(theta_t, theta_o, closed)) == colregs.SECTOR_STAND_ON
    assert int(colregs.planner_sector_codes(theta_t, theta_o, SbMpcParams().sectors)) == colregs.SECTOR_NONE


finite = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=400, deadline=None)
@given(st.tuples(st.floats(-1e4, 1e4, **finite), st.floats(-1e4, 1e4, **finite)), st.floats(-7.0, 7.0, **finite),
       st.tuples(st.floats(-1e4, 1e4, **finite), st.floats(-1e4, 1e4, **finite)),
       st.tuples(st.floats(-15.0, 15.0, **finite), st.floats(-15.0, 15.0, **finite)), st.booleans())
def test_classification_equals_the_planners_old_one_on_random_geometries(own, course, tgt, vel, risky):
    own, tgt, vel = np.array(own), np.array(tgt), np.array(vel)
    assume(_clear_of_edges(own, course, tgt, vel, SbMpcParams()))
    params = SbMpcParams()
    assert int(classify(own, course, tgt, vel, params, risky)) == int(
        _classify_before_issue_9(own, course, tgt, vel, params, risky))


def test_classification_equals_the_planners_old_one_in_bulk_and_on_a_grid():
    rng = np.random.default_rng(9)
    params = SbMpcParams(head_on_half_width_deg=8.0, crossing_limit_deg=105.0, overtaking_limit_deg=60.0)
    for p in (SbMpcParams(), params):
        own = rng.uniform(-1e4, 1e4, (20_000, 2))
        course = rng.uniform(-7.0, 7.0, 20_000)
        tgt = rng.uniform(-1e4, 1e4, (20_000, 2))
        vel = rng.uniform(-10.0, 10.0, (20_000, 2))
        risky = rng.random(20_000) < 0.9
        new, old = classify(own, course, tgt, vel, p, risky), _classify_before_issue_9(own, course, tgt, vel, p, risky)
        assert np.array_equal(new, old)
        assert set(np.unique(new)) == {ROLE_NONE, ROLE_HEAD_ON, ROLE_GIVE_WAY, ROLE_STAND_ON, ROLE_OVERTAKING,
                                       ROLE_OVERTAKEN}
    # Round geometries: own ship on courses in 15 deg steps, targets on a grid of positions (exactly dead ahead,
    # abeam, astern and on the diagonals) heading in 7.5 deg steps, broadcast (N, 1) against (1, M) as plan() does.
    xs, ys = np.meshgrid(np.arange(-3, 4) * L, np.arange(-3, 4) * L)
    tgt = np.column_stack([xs.ravel(), ys.ravel()])
    tgt = tgt[np.hypot(tgt[:, 0], tgt[:, 1]) > 0]
    heading = np.radians(np.arange(-180.0, 180.0, 7.5))
    vel = np.tile(U * np.column_stack([np.cos(heading), np.sin(heading)]), (len(tgt), 1))[None, :, :]
    tgt = np.repeat(tgt, len(heading), axis=0)[None, :, :]
    course = np.radians(np.arange(-180.0, 181.0, 15.0))[:, None]
    own = np.zeros((course.shape[0], 1, 2))
    p = SbMpcParams()
    new, old = classify(own, course, tgt, vel, p, True), _classify_before_issue_9(own, course, tgt, vel, p, True)
    clear = _clear_of_edges(own, course, tgt, vel, p)
    assert clear.mean() > 0.9 and np.count_nonzero((new == ROLE_NONE) & clear) > 0
    assert np.array_equal(new[clear], old[clear])


# ---- CPA: risk.cpa, the one home ------------------------------------------------------------------------------

@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(-1e4, 1e4, **finite)] * 4), st.tuples(*[st.floats(-15.0, 15.0, **finite)] * 4))
def test_plan_gate_cpa_is_symmetric(positions, velocities):
    # The planner's risk gate uses DCPA/TCPA of each target seen from each own ship: B seen from A equals A seen
    # from B.
    pa, pb = np.array(positions[:2]), np.array(positions[2:])
    va, vb = np.array(velocities[:2]), np.array(velocities[2:])
    d_ab, t_ab = cpa(pa[None], va[None], pb[None], vb[None])
    d_ba, t_ba = cpa(pb[None], vb[None], pa[None], va[None])
    assert t_ab[0, 0] == t_ba[0, 0]
    assert d_ab[0, 0] == pytest.approx(d_ba[0, 0], rel=1e-12, abs=1e-9)
