"""Route progress (marinetraffic.gnc.route): the paper's circle rule for agent ships, and the world that applies it.

The autopilot's along-track rule is tested with the guidance it serves (tests/gnc/test_guidance.py: switching order
around a square, circle and along-track tests, several short legs skipped, no route).
"""

from __future__ import annotations

import numpy as np
import pytest

from marinetraffic.gnc import route
from marinetraffic.gnc.route import Routes
from marinetraffic.scenario.compiled import ScenarioInstance, Termination, VesselSpec
from marinetraffic.sim.vessels import KCS
from marinetraffic.sim.world import World

L = KCS.length_m
U = KCS.design_speed_mps


def _circle(routes, leg, finished, x, y, waypoint_radius=50.0, success_radius=20.0):
    leg, finished = route.advance(route.RULE_CIRCLE, routes, leg, finished, x, y, waypoint_radius, success_radius)
    return int(leg[0]), bool(finished[0])


def test_circle_switches_inside_the_waypoint_radius_in_route_order():
    routes = Routes.from_lists([[(1000.0, 0.0), (1000.0, 1000.0), (0.0, 1000.0)]], starts_m=[(0.0, 0.0)])
    assert _circle(routes, 0, False, 900.0, 0.0) == (0, False)  # 100 m short, on the track
    assert _circle(routes, 0, False, 1030.0, 30.0) == (1, False)  # 42.4 m from the waypoint, off the track
    assert _circle(routes, 0, False, 950.0, 0.0) == (1, False)  # exactly on the 50 m circle: switches
    assert _circle(routes, 0, False, 949.0, 0.0) == (0, False)
    # Past the waypoint but outside its circle: the circle rule (unlike the along-track one) does not switch.
    assert _circle(routes, 0, False, 1300.0, 300.0) == (0, False)
    # Legs only advance in route order: at the second waypoint while on leg 0, nothing happens.
    assert _circle(routes, 0, False, 1000.0, 1000.0) == (0, False)
    assert _circle(routes, 1, False, 1000.0, 990.0) == (2, False)


def test_circle_skips_several_legs_and_finishes_only_inside_the_success_radius():
    # Waypoints 10 m apart: a position inside both intermediate circles switches twice in one call.
    routes = Routes.from_lists([[(100.0, 0.0), (110.0, 0.0), (500.0, 0.0)]], starts_m=[(0.0, 0.0)])
    assert _circle(routes, 0, False, 105.0, 0.0) == (2, False)
    # On the last leg the success radius (20 m) replaces the waypoint radius (50 m): 30 m short is not there yet,
    assert _circle(routes, 2, False, 470.0, 0.0) == (2, False)
    # 20 m is.
    assert _circle(routes, 2, False, 480.0, 0.0) == (2, True)
    # Finished stays finished and the leg stays the last one.
    assert _circle(routes, 2, True, 0.0, 0.0) == (2, True)


def test_circle_reaches_the_destination_through_every_intermediate_circle_at_once():
    routes = Routes.from_lists([[(10.0, 0.0), (20.0, 0.0)]], starts_m=[(0.0, 0.0)])
    assert _circle(routes, 0, False, 15.0, 0.0, waypoint_radius=50.0, success_radius=20.0) == (1, True)


def test_circle_without_a_route_is_finished():
    routes = Routes.from_lists([[]], starts_m=[(0.0, 0.0)])
    assert list(routes.count) == [1]
    assert _circle(routes, 0, False, 1e6, 0.0) == (0, True)


def test_circle_vectorised_equals_one_by_one():
    rng = np.random.default_rng(2)
    routes = Routes.from_lists([rng.normal(0, 300, (4, 2)) for _ in range(6)], starts_m=rng.normal(0, 300, (6, 2)))
    x, y = rng.normal(0, 300, 6), rng.normal(0, 300, 6)
    legs, finished = route.advance(route.RULE_CIRCLE, routes, 0, False, x, y, 150.0, 80.0)
    for i in range(6):
        one = route.advance_circle(routes.waypoints_m, routes.count, i, 0, False, x[i], y[i], 150.0, 80.0)
        assert one == (legs[i], finished[i])


def _world(start_x_L, route_L, waypoint_radius_L=0.5, success_radius_L=0.5):
    spec = VesselSpec("own", "kcs", "agent", start_x_L * L, 0.0, 0.0, U, np.array(route_L, dtype=float) * L)
    instance = ScenarioInstance(
        id="route-test-v1", family="test", description="", content_hash="0" * 64, seed=None, dt_s=0.3 * L / U,
        max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U, current_mps=(0.0, 0.0), vessels=(spec,),
        termination=Termination(success_radius_L * L, waypoint_radius_L * L, max_steps=100))
    return World(instance)


def test_world_advances_the_agents_routes_after_every_step_and_at_construction():
    # Start 0.3 L short of the first waypoint: inside its 0.5 L radius, so the leg switches as the world is built.
    w = _world(0.0, [[0.3, 0.0], [10.0, 0.0]])
    assert w.routes.waypoints_m.shape == (1, 3, 2) and list(w.routes.count) == [3]
    np.testing.assert_allclose(w.routes.waypoints_m[0, 0], [0.0, 0.0])  # row 0 is the start
    assert list(w.route_leg) == [1] and not w.route_finished[0]
    steps = 0
    while not w.route_finished[0]:
        w.step(np.zeros(1))
        steps += 1
        assert steps < 60
    # 10 L at about 1 U, less the 0.5 L radius, in steps of 0.3 L/U: about 32 steps.
    assert 30 <= steps <= 34
    assert np.hypot(*(w.position_m[0] - [10.0 * L, 0.0])) <= 0.5 * L
    assert list(w.route_leg) == [1]


def test_world_route_state_is_read_only():
    w = _world(0.0, [[10.0, 0.0]])
    for a in (w.routes.waypoints_m, w.routes.count, w.route_leg, w.route_finished):
        with pytest.raises(ValueError):
            a[...] = 0


def _perpendicular(routes, leg, finished, x, y, waypoint_radius=50.0, success_radius=20.0):
    leg, finished = route.advance(route.RULE_PERPENDICULAR, routes, leg, finished, x, y, waypoint_radius,
                                  success_radius)
    return int(leg[0]), bool(finished[0])


def test_perpendicular_switches_past_the_waypoints_perpendicular_or_inside_its_circle():
    routes = Routes.from_lists([[(1000.0, 0.0), (1000.0, 1000.0), (0.0, 1000.0)]], starts_m=[(0.0, 0.0)])
    assert _perpendicular(routes, 0, False, 900.0, 0.0) == (0, False)  # 100 m short, on the track
    assert _perpendicular(routes, 0, False, 999.0, -400.0) == (0, False)  # 1 m short of abreast, 400 m off
    assert _perpendicular(routes, 0, False, 1000.0, -400.0) == (1, False)  # abreast of it, 400 m off: passed
    assert _perpendicular(routes, 0, False, 1300.0, -600.0) == (1, False)  # where the circle rule does not switch
    assert _perpendicular(routes, 0, False, 960.0, 0.0) == (1, False)  # inside the 50 m circle, not yet abreast
    # Several legs at once: past the first perpendicular and the second's.
    assert _perpendicular(routes, 0, False, 1100.0, 1100.0) == (2, False)


def test_perpendicular_finishes_only_inside_the_success_radius():
    routes = Routes.from_lists([[(100.0, 0.0), (500.0, 0.0)]], starts_m=[(0.0, 0.0)])
    # Past the destination's perpendicular but 50 m off it: not finished (the goal is the circle).
    assert _perpendicular(routes, 1, False, 520.0, 50.0) == (1, False)
    assert _perpendicular(routes, 1, False, 490.0, 10.0) == (1, True)
    assert _perpendicular(routes, 1, True, 0.0, 0.0) == (1, True)
    assert _perpendicular(Routes.from_lists([[]], starts_m=[(0.0, 0.0)]), 0, False, 1e6, 0.0) == (0, True)


def test_the_acceptance_names_map_to_the_rules():
    assert route.ACCEPTANCE_RULES == {"paper": route.RULE_CIRCLE, "along-track": route.RULE_PERPENDICULAR}
    for acceptance, rule in route.ACCEPTANCE_RULES.items():
        spec = VesselSpec("own", "kcs", "agent", 0.0, 0.0, 0.0, U, np.array([[10.0 * L, 0.0]]))
        instance = ScenarioInstance(
            id="route-test-v1", family="test", description="", content_hash="0" * 64, seed=None, dt_s=0.3 * L / U,
            max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U, current_mps=(0.0, 0.0),
            vessels=(spec,), termination=Termination(0.5 * L, 0.5 * L, max_steps=100,
                                                      waypoint_acceptance=acceptance))
        assert World(instance).waypoint_rule == rule
