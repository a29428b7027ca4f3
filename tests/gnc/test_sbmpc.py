"""SB-MPC v2 planner: roles from the pair classifier, first actions, the chart's grounding cost, the speed
alternatives and the hysteresis, on direct calls of :meth:`SbMpcV2.plan` (open-loop, kinematic)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from marinetraffic.gnc import colregs
from marinetraffic.gnc.avoidance import PathRef, Targets
from marinetraffic.gnc.chart import Chart
from marinetraffic.gnc.sbmpc import ROLE_OBSTACLE, SbMpcV2, SbMpcV2Params

from sbmpc_calls import L, U
from sbmpc_calls import plan as _plan


def _ship(x_L, y_L, course_deg, speed_U=1.0):
    c = math.radians(course_deg)
    return Targets(np.array([[x_L * L, y_L * L]]), speed_U * U * np.array([[math.cos(c), math.sin(c)]]),
                   np.array([0.5 * L]))


@pytest.mark.parametrize("target, situation", [
    ((30.0, 0.0, 180.0), colregs.HEAD_ON),
    ((15.0, 15.0, -90.0), colregs.CROSSING_GIVE_WAY),
    ((15.0, -15.0, 90.0), colregs.CROSSING_STAND_ON),
    ((8.0, 0.0, 0.0, 0.5), colregs.OVERTAKING),
])
def test_roles_are_the_pair_classifiers(target, situation):
    planner = SbMpcV2()
    targets = _ship(*target)
    _, _, state, info = _plan(planner, targets)
    assert state.roles[0, 0] == situation
    expected = colregs.classify_many(np.zeros(2), np.array([U, 0.0]), 0.0, targets.pos_m, targets.vel_mps,
                                     np.arctan2(targets.vel_mps[:, 1], targets.vel_mps[:, 0]), length_m=L,
                                     speed_mps=U, target_length_m=L).code
    assert state.roles[0, 0] == expected[0]


def test_every_target_in_the_collision_cost_has_a_role():
    # Random targets around own ship: wherever the broad phase puts a target in the cost, its role is a situation
    # (latched or prospective) or a static obstacle, never "none".
    rng = np.random.default_rng(5)
    planner = SbMpcV2()
    m = 40
    pos = rng.uniform(-40, 40, (m, 2)) * L
    course = rng.uniform(-math.pi, math.pi, m)
    speed = rng.choice([0.0, 0.5, 1.0], m) * U
    targets = Targets(pos, speed[:, None] * np.column_stack([np.cos(course), np.sin(course)]), np.full(m, 0.5 * L))
    _, _, _, info = _plan(planner, targets)
    in_cost = info.roles[0] >= 0
    assert in_cost.sum() > 5
    assert np.all(info.roles[0][in_cost] != colregs.NONE)
    assert np.all((info.roles[0][in_cost] == ROLE_OBSTACLE) == (speed[in_cost] == 0.0))


@pytest.mark.parametrize("target", [(30.0, 0.0, 180.0), (20.0, 20.0, -90.0), (30.0, 0.5, 179.0)])
def test_no_port_turn_as_the_first_action_in_head_on_and_give_way(target):
    planner = SbMpcV2()
    offset, _, state, _ = _plan(planner, _ship(*target))
    assert not state.nominal[0]
    assert offset[0] > 0.0


def test_the_stand_on_ship_keeps_course_while_the_give_way_ship_has_time():
    planner = SbMpcV2()
    _, factor, state, info = _plan(planner, _ship(20.0, -20.0, 90.0))  # TCPA 20 L/U > 15
    assert state.nominal[0] and factor[0] == 1.0
    # ... but the target's risk is not masked: the course candidates that steer into it cost more.
    assert info.cost[0].max() > planner.params.kappa_standon + 1.0


def test_an_island_on_the_leg_is_avoided_only_with_the_chart():
    planner = SbMpcV2()
    island = np.array([[12.0, -3.0], [18.0, -3.0], [18.0, 3.0], [12.0, 3.0]]) * L
    chart = Chart.from_shapes(land=[island])
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    _, _, open_sea, _ = _plan(planner, nobody)
    assert open_sea.nominal[0]
    offset, _, charted, info = _plan(planner, nobody, chart=chart)
    assert not charted.nominal[0] and abs(offset[0]) >= math.radians(30.0)
    # The chosen course clears the island over the horizon (straight line at the chosen offset).
    t = np.linspace(0.0, 30.0, 61) * L
    track = np.column_stack([t * math.cos(offset[0]), t * math.sin(offset[0])])
    assert chart.clearance(track).min() > 0.5 * L
    assert chart.clearance(np.array([[15.0 * L, 0.0]]))[0] < 0.0  # inside land reads negative


def test_the_boundary_counts_as_land():
    planner = SbMpcV2()
    boundary = np.array([[-5.0, -40.0], [40.0, -40.0], [40.0, 2.0], [-5.0, 2.0]]) * L  # 2 L to starboard
    chart = Chart.from_shapes(boundary=boundary)
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    planner_stbd = SbMpcV2(replace(planner.params, course_offsets_deg=(0.0, 30.0, 60.0, 90.0)))
    _, _, state, info = _plan(planner_stbd, nobody, chart=chart)
    assert state.nominal[0]
    assert info.cost[0, -1] > planner.params.k_aground * 0.5  # +90 deg runs out of the area


def test_land_beyond_the_leg_end_does_not_slow_the_ship_down():
    # On its last leg, 20 L from the destination, with the area's boundary 10 L beyond it: at full speed every
    # straight prediction over the 50 L/U horizon runs out of the area, at half speed none does.  Past the
    # destination the ship has arrived, so the boundary there must not make slowing down the cheaper choice.
    planner = SbMpcV2()
    boundary = np.array([[-10.0, -30.0], [30.0, -30.0], [30.0, 30.0], [-10.0, 30.0]]) * L
    chart = Chart.from_shapes(boundary=boundary)
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    _, factor, state, info = _plan(planner, nobody, chart=chart)
    assert factor[0] < 1.0  # without the leg's end the boundary is charged: the ship slows down
    _, factor, state, info = _plan(planner, nobody, chart=chart, leg_end=(20.0 * L, 0.0))
    assert factor[0] == 1.0 and state.nominal[0]
    assert info.cost[0, _grid_index(planner, 0.0, nominal=True)] < planner.params.k_ground * 0.1
    # land before the leg's end still counts: a leg ending beyond the boundary
    _, _, _, info = _plan(planner, nobody, chart=chart, leg_end=(35.0 * L, 0.0))
    assert info.cost[0, _grid_index(planner, 0.0, nominal=True)] > planner.params.k_aground * 0.25


def test_the_return_to_the_leg_steers_for_a_destination_the_return_angle_would_miss():
    # 6 L to starboard of the leg, 5 L before the destination: at the 35 deg return angle the ship would cross the
    # destination's perpendicular about 3.6 L off it (and end wandering); it must steer for the destination.
    planner = SbMpcV2()
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    here = dict(pos=(15.0 * L, 6.0 * L), leg_start=(0.0, 0.0), leg_end=(20.0 * L, 0.0))
    cap = math.radians(planner.params.return_angle_deg)
    offset, _, state, _ = _plan(planner, nobody, **here)
    assert state.nominal[0] and math.isclose(offset[0], -cap)
    offset, _, state, _ = _plan(planner, nobody, arrive=np.array([True]), **here)
    assert state.nominal[0] and offset[0] < -cap - math.radians(10.0)
    # far from the destination the return angle holds
    offset, _, _, _ = _plan(planner, nobody, arrive=np.array([True]), pos=(0.0, 6.0 * L), leg_start=(0.0, 0.0),
                            leg_end=(20.0 * L, 0.0))
    assert math.isclose(offset[0], -cap)


def test_speed_alternative_chosen_when_the_course_cannot_change():
    params = SbMpcV2Params(course_offsets_deg=(0.0,))
    planner = SbMpcV2(params)
    # A ship crossing from starboard that own ship would hit at the origin in 15 L/U.
    target = _ship(15.0, 15.0, -90.0)
    _, factor, _, _ = _plan(planner, target, pos=(0.0, 0.0))
    assert factor[0] < 1.0
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    assert _plan(planner, nobody)[1][0] == 1.0


def _closed_loop_reversals(params: SbMpcV2Params) -> int:
    """Own ship (kinematic, the planner's own course model) overtakes a ship at half its speed 10 L ahead, 0.5 L to
    starboard of its leg: the number of reversals of the planned course offset over 60 L/U.  (Measured over six
    kinematic geometries, the memory terms do not reduce reversals in every one: in a head-on plus a crossing from
    starboard they went from 5 to 11; the Imazu table compares the closed loop on the MMG model.)"""
    planner = SbMpcV2(params)
    h = 0.3 * L / U
    pos = np.array([0.0, 0.0])
    chi = 0.0
    targets_pos = np.array([[10.0, 0.5]]) * L
    targets_vel = U * np.array([[0.5, 0.0]])
    radius = np.full(1, 0.5 * L)
    state = planner.initial_state(1, 1)
    chosen = []
    for _ in range(200):
        targets = Targets(targets_pos, targets_vel, radius)
        offset, _, state = planner.plan(state, pos[None], U * np.array([[math.cos(chi), math.sin(chi)]]),
                                        np.array([0.0]), np.array([L]), np.array([U]), targets,
                                        path=PathRef(np.zeros((1, 2)), np.array([0.0]), np.array([3.0 * L])),
                                        own_radius_m=np.array([0.5 * L]), target_mask=None)
        chosen.append(float(offset[0]))
        command = offset[0]
        step = (command - chi) * (1.0 - math.exp(-0.3 / 1.5))
        chi += max(-0.4 * 0.3, min(0.4 * 0.3, step))
        pos = pos + h * U * np.array([math.cos(chi), math.sin(chi)])
        targets_pos = targets_pos + h * targets_vel
    moves = [b - a for a, b in zip(chosen, chosen[1:]) if abs(b - a) > math.radians(1.0)]
    return sum(1 for a, b in zip(moves, moves[1:]) if (a > 0) != (b > 0))


def test_hysteresis_and_transitional_cost_reduce_reversals_when_overtaking():
    # The path-end cost steadies this geometry by itself (measured: 5 reversals with or without the memory
    # terms), so the memory terms are compared without it.
    with_memory = _closed_loop_reversals(SbMpcV2Params(k_path_end=0.0))
    without = _closed_loop_reversals(SbMpcV2Params(k_path_end=0.0, k_dchi_starboard=0.0, k_dchi_port=0.0,
                                                   k_dspeed=0.0, k_transition=0.0))
    assert with_memory < without


def test_path_end_cost_does_not_add_reversals_when_overtaking():
    assert _closed_loop_reversals(SbMpcV2Params()) <= _closed_loop_reversals(SbMpcV2Params(k_path_end=0.0))


def test_params_are_checked():
    with pytest.raises(ValueError, match="contain 0"):
        SbMpcV2Params(course_offsets_deg=(15.0, 30.0))
    with pytest.raises(ValueError, match="contain 1"):
        SbMpcV2Params(speed_factors=(0.5,))


def _grid_index(planner, offset_deg, factor=1.0, nominal=False):
    offsets, factors, nominals = planner.params.grid
    hit = np.flatnonzero(np.isclose(np.degrees(offsets), offset_deg) & (factors == factor) & (nominals == nominal))
    return int(hit[0])


def test_path_end_cost_makes_a_standing_offset_cost_more_than_the_return():
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    costs = {}
    for k in (0.0, 0.4):
        planner = SbMpcV2(SbMpcV2Params(k_path_end=k))
        costs[k] = _plan(planner, nobody, pos=(0.0, 6.0 * L), leg_start=(-50.0 * L, 0.0))[3].cost[0]
    planner = SbMpcV2()
    parallel, back = _grid_index(planner, 0.0), _grid_index(planner, 0.0, nominal=True)
    # Holding the path angle keeps the ship 6 L off its leg to the horizon's end: the whole term, 0.4 x 6 / (6 + 3).
    assert costs[0.4][parallel] - costs[0.0][parallel] == pytest.approx(0.4 * 6.0 / 9.0, rel=1e-6)
    # The LOS return ends the horizon on the leg: it pays far less of it.
    assert costs[0.4][back] - costs[0.0][back] < 0.1 * (costs[0.4][parallel] - costs[0.0][parallel])


def test_a_ship_passed_and_clearing_carries_no_risk():
    # Own ship 6 L to starboard of its leg has overtaken a ship at 0.7 U now 4 L astern on the leg: holding the
    # path angle, the pair only opens, beyond d_safe throughout.
    astern = _ship(-4.0, 0.0, 0.0, 0.7)
    nobody = Targets(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0))
    parallel = _grid_index(SbMpcV2(), 0.0)
    for free, same in ((True, True), (False, False)):
        planner = SbMpcV2(SbMpcV2Params(receding_free=free))
        with_ship = _plan(planner, astern, pos=(0.0, 6.0 * L), leg_start=(-50.0 * L, 0.0))[3].cost[0, parallel]
        alone = _plan(planner, nobody, pos=(0.0, 6.0 * L), leg_start=(-50.0 * L, 0.0))[3].cost[0, parallel]
        assert bool(with_ship == pytest.approx(alone)) is same
