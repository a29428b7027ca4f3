"""The static-legs generator: routes that turn, a static circle on most legs, each met on its own leg."""

import math

import numpy as np
import pytest

from marinetraffic.scenario import ScenarioError, generate, load
from marinetraffic.sim.vessels import KCS

L, U = KCS.length_m, KCS.design_speed_mps
N = 600
P = generate.StaticLegs(length_m=L, speed_mps=U, success_radius_m=0.5 * L)
PPO_FILE = "baselines/ppo/scenarios/static-legs-v1.yaml"


def _draws(p=P, n=N, seed=7):
    rng = np.random.default_rng(seed)
    return [generate.static_legs(rng, p) for _ in range(n)]


DRAWS = _draws()


def _points(g):
    own = g.vessels[0]
    return [(own.x_m, own.y_m)] + [tuple(w) for w in own.route_m]


def test_own_ship_starts_at_the_origin_heading_north_on_a_route_of_two_to_four_legs():
    counts = set()
    for g in DRAWS:
        own = g.vessels[0]
        assert (own.x_m, own.y_m, own.psi_rad, own.speed_mps, own.control) == (0.0, 0.0, 0.0, U, "agent")
        counts.add(len(own.route_m))
        assert len(own.route_m) == g.notes["legs"]
    assert counts == {2, 3, 4}


def test_legs_turns_and_first_course_follow_the_ranges():
    signs = []
    for g in DRAWS:
        pts = np.array(_points(g))
        d = np.diff(pts, axis=0)
        lengths = np.hypot(d[:, 0], d[:, 1]) / L
        assert lengths.min() >= 8 - 1e-9 and lengths.max() <= 16 + 1e-9
        courses = np.arctan2(d[:, 1], d[:, 0])
        assert abs(courses[0]) <= math.pi / 4 + 1e-9
        turns = (np.diff(courses) + math.pi) % (2 * math.pi) - math.pi
        assert np.allclose(np.degrees(turns), g.notes["turns_deg"])
        assert np.all(np.abs(turns) >= math.radians(45) - 1e-9) and np.all(np.abs(turns) <= math.radians(120) + 1e-9)
        signs += list(np.sign(turns))
    assert np.mean(np.array(signs) > 0) == pytest.approx(0.5, abs=0.06)  # either side, equally often


def test_each_obstacle_lies_on_its_own_leg_clear_of_waypoints_other_legs_and_obstacles():
    with_obstacle = total = 0
    for g in DRAWS:
        pts = _points(g)
        legs = len(pts) - 1
        total += legs
        with_obstacle += len(g.circles)
        assert len(g.circles) == len(g.notes["obstacle_legs"])
        for c, k in zip(g.circles, g.notes["obstacle_legs"]):
            assert 0.25 * L <= c.radius_m <= L
            (ax, ay), (bx, by) = pts[k], pts[k + 1]
            leg = math.hypot(bx - ax, by - ay)
            along = ((c.x_m - ax) * (bx - ax) + (c.y_m - ay) * (by - ay)) / leg ** 2
            off = abs((c.x_m - ax) * (by - ay) - (c.y_m - ay) * (bx - ax)) / leg
            assert 0.3 - 1e-9 <= along <= 0.6 + 1e-9 and off <= L + 1e-6
            for wx, wy in pts:
                assert math.hypot(c.x_m - wx, c.y_m - wy) - c.radius_m >= L - 1e-6
            for j in range(legs):
                if j != k:
                    assert generate._segment_distance(c.x_m, c.y_m, pts[j], pts[j + 1]) - c.radius_m >= L - 1e-6
            for other in g.circles:
                if other is not c:
                    assert math.hypot(c.x_m - other.x_m, c.y_m - other.y_m) >= c.radius_m + other.radius_m + L - 1e-6
    assert with_obstacle / total == pytest.approx(0.8, abs=0.05)


def test_segment_distance():
    assert generate._segment_distance(0.0, 1.0, (-1.0, 0.0), (1.0, 0.0)) == 1.0
    assert generate._segment_distance(3.0, 4.0, (-1.0, 0.0), (0.0, 0.0)) == 5.0  # beyond the end: to the end point


def test_the_generator_is_a_pure_function_of_the_rng():
    a, b = _draws(n=20, seed=3), _draws(n=20, seed=3)
    assert [g.circles for g in a] == [g.circles for g in b]
    assert [g.vessels[0].route_m.tolist() for g in a] == [g.vessels[0].route_m.tolist() for g in b]


def test_the_ppo_file_samples_the_generator_with_its_parameters():
    s = load(PPO_FILE)
    assert s.is_random and s.agents == ("own",)
    inst = s.sample(11)
    g = generate.static_legs(np.random.default_rng(np.random.SeedSequence(11).spawn(2)[1]), P)
    assert inst.circles == g.circles
    assert [v.route_m.tolist() for v in inst.vessels] == [v.route_m.tolist() for v in g.vessels]


def test_impossible_parameters_are_a_scenario_error(tmp_path):
    path = tmp_path / "crowded-legs-v1.yaml"
    path.write_text("format_version: 2\nid: crowded-legs-v1\ndescription: too big\ngenerator:\n  static-legs:\n"
                    "    leg_length: [8 L, 8 L]\n    obstacle_probability: 1\n    obstacle_radius: [5 L, 5 L]\n")
    with pytest.raises(ScenarioError) as info:
        load(path)
    assert info.value.field == "generator.static-legs" and "no obstacle position" in info.value.message


@pytest.mark.parametrize("field, value, words", [
    ("legs", "[4, 2]", "low end above"),
    ("turn", "[-10 deg, 45 deg]", "turn"),
    ("first_course", "[30 deg, 10 deg]", "low end above"),
    ("turn", "[45 deg, 200 deg]", "within -180 deg and 180 deg"),
    ("legs_count", "3", "legs_count"),
])
def test_bad_parameters_name_the_field(tmp_path, field, value, words):
    path = tmp_path / "bad-legs-v1.yaml"
    path.write_text(f"format_version: 2\nid: bad-legs-v1\ndescription: bad\ngenerator:\n  static-legs:\n"
                    f"    {field}: {value}\n")
    with pytest.raises(ScenarioError) as info:
        load(path)
    assert words in str(info.value) and "generator" in info.value.field
