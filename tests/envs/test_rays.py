"""The ``rays`` observation option (marinetraffic.envs.rays): distances against shapely's intersections of the same
rays, the bearings' order, the inside case, the option's checks.  The batched env's rays equal the standard env's
on the seeds it reports (tests/envs/test_vector.py, the ``rays`` cases)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from marinetraffic.envs import rays
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES
from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.sim.collision import CollisionWorld

# A bay: an irregular coast to the east, a headland to the west, a square island and a circle in the fairway, and a
# boundary.
BAY = """\
format_version: 1
id: rays-test-v1
description: "test: land, polygon, circle and boundary for the range rays"
units: {length: L, speed: U, angle: deg}
environment:
  boundary: [[-10, -10], [30, -10], [30, 10], [-10, 10]]
  land:
    - {name: east, polygon: [[-10, 3], [8, 3], [12, 5], [30, 4], [30, 10], [-10, 10]]}
    - {name: west, polygon: [[-10, -10], [30, -10], [30, -6], [15, -4], [5, -3], [-10, -3]]}
obstacles:
  - polygon: [[14, -1], [16, -1], [16, 1], [14, 1]]
  - circle: {centre: [22, -2], radius: 0.6}
vessels:
  - {name: own, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 1, route: [[10, -1.5], [26, 1]]}
termination:
  max_steps: 120
"""


@pytest.fixture(scope="module")
def bay(tmp_path_factory):
    path = tmp_path_factory.mktemp("rays") / "rays-test-v1.yaml"
    path.write_text(BAY, encoding="utf-8")
    return str(path)


def _shapely_rays(c: CollisionWorld, p, psi: float, length_m: float, k: int, range_l: float) -> np.ndarray:
    """The same rays by shapely: the nearest intersection of each ray with every shape's outline (circles as
    4096-gons: within 3e-7 of their radius)."""
    outlines = [Point(x, y).buffer(r, 1024).exterior for x, y, r in c.circles]
    for v, off in ((c.polygon_vertices, c.polygon_offsets), (c.land_vertices, c.land_offsets)):
        outlines += [Polygon(v[off[i]:off[i + 1]]).exterior for i in range(len(off) - 1)]
    if len(c.boundary) >= 3:
        outlines.append(Polygon(c.boundary).exterior)
    reach = range_l * length_m
    out = np.full(k, reach)
    for i in range(k):
        a = psi + 2.0 * math.pi * i / k
        ray = LineString([tuple(p), (p[0] + reach * math.cos(a), p[1] + reach * math.sin(a))])
        for line in outlines:
            hit = ray.intersection(line)
            if not hit.is_empty:
                out[i] = min(out[i], Point(p).distance(hit))
    return out / length_m


@pytest.mark.parametrize("scenario, k, range_l", [("island-crossing-v1", 16, 15.0), ("paper-static-v1", 24, 8.0),
                                                   ("bay", 32, 12.0)])
def test_rays_equal_shapely_intersections_along_an_episode(scenario, k, range_l, bay):
    scenario = bay if scenario == "bay" else scenario
    env = MarineTrafficEnv(scenario, rays=k, ray_range_L=range_l)
    agent = env.possible_agents[0]
    rudders = np.random.default_rng(5).choice(5, size=200, p=[0.15, 0.15, 0.4, 0.15, 0.15])
    short = 0
    for seed in (1, 2, 3, 4):
        observations, _ = env.reset(seed=seed)
        for step in range(200):
            w = env.world
            ship = int(w.agent_ids[0])
            got = observations[agent][-k:]
            want = _shapely_rays(w.collider, w.position_m[ship], float(w.heading_rad[ship]), float(w.length_m[ship]),
                                 k, range_l)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-5 * range_l)
            short += int(np.sum(want < range_l - 1e-6))
            observations, _, term, trunc, _ = env.step({agent: int(rudders[step])})
            if term[agent] or trunc[agent]:
                break
    assert short > 20, "hardly any ray met a surface: the test would not see the intersections"


def test_ray_zero_is_ahead_and_the_next_ones_turn_to_starboard(bay):
    # Own ship at (0, 0) heading north in the bay: the east coast 3 L to starboard, the headland 3 L to port, the
    # island's south side 14 L ahead, the boundary 10 L astern; the diagonals meet the coasts at 3 sqrt(2) L.
    env = MarineTrafficEnv(bay, rays=8, ray_range_L=20.0)
    observations, _ = env.reset(seed=0)
    got = observations["own"][-8:]
    want = [14.0, 3.0 * math.sqrt(2.0), 3.0, 3.0 * math.sqrt(2.0), 10.0, 3.0 * math.sqrt(2.0), 3.0,
            3.0 * math.sqrt(2.0)]
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_a_point_inside_a_body_or_outside_the_boundary_reads_zero():
    c = CollisionWorld(circles=[(0.0, 0.0, 10.0)], land=[[(100.0, -5.0), (120.0, -5.0), (120.0, 5.0), (100.0, 5.0)]],
                       boundary=[(-50.0, -50.0), (200.0, -50.0), (200.0, 50.0), (-50.0, 50.0)])
    out = np.full(6, -1.0)
    args = (c.circles, c.polygon_vertices, c.polygon_offsets, c.polygon_boxes, c.land_vertices, c.land_offsets,
            c.land_boxes, c.boundary)
    for point in ((1.0, 1.0), (110.0, 0.0), (300.0, 0.0)):  # in the circle, on land, outside the boundary
        rays.ray_row(point[0], point[1], 0.3, 10.0, 5.0, *args, out)
        assert out.tolist() == [0.0] * 6, point
    rays.ray_row(50.0, 0.0, 0.0, 10.0, 8.0, *args, out)  # between them, heading north (towards the land)
    assert out[0] == pytest.approx(5.0)  # the land's west edge 50 m ahead
    assert out[3] == pytest.approx(4.0)  # the circle's edge 40 m astern
    assert 0.0 < out.min() and out.max() <= 8.0


def test_rays_off_change_nothing_and_on_add_named_bounded_columns():
    plain = MarineTrafficEnv("paper-static-v1")
    with_rays = MarineTrafficEnv("paper-static-v1", rays=6, ray_range_L=4.0)
    assert with_rays.observation_names == plain.observation_names + ("ray0", "ray1", "ray2", "ray3", "ray4", "ray5")
    space = with_rays.observation_space("own")
    assert space.low[-6:].tolist() == [0.0] * 6 and space.high[-6:].tolist() == [4.0] * 6
    a, _ = plain.reset(seed=3)
    b, _ = with_rays.reset(seed=3)
    assert np.array_equal(a["own"], b["own"][:-6])
    for _ in range(12):
        a = plain.step({"own": 2})[0]
        b = with_rays.step({"own": 2})[0]
        assert np.array_equal(a["own"], b["own"][:-6]) and space.contains(b["own"])
    wind = MarineTrafficEnv("paper-static-v1", rays=2, apparent_wind=True)
    assert wind.observation_names[-4:] == ("ray0", "ray1", "wind_speed", "wind_angle")


@pytest.mark.parametrize("rays_arg, range_arg", [(-1, 10.0), (True, 10.0), (2.5, 10.0), ("8", 10.0), (8, 0.0),
                                                 (8, float("nan")), (8, -3.0), (8, "far")])
def test_bad_ray_options_are_refused(rays_arg, range_arg):
    with pytest.raises(ValueError, match="rays must|ray_range_L must"):
        MarineTrafficEnv("paper-static-v1", rays=rays_arg, ray_range_L=range_arg)


def test_the_neighbours_rows_show_the_static_obstacles_but_no_land_which_only_the_rays_see(bay):
    env = MarineTrafficEnv(bay, observation="neighbours", rays=16)
    obs, _ = env.reset(seed=0)
    names = env.observation_names
    row = len(OWN_NAMES)
    width = len(NEIGHBOUR_NAMES)
    rows = np.asarray(obs["own"][row:row + width * ((names.index("ray0") - row) // width)]).reshape(-1, width)
    shown = rows[rows[:, NEIGHBOUR_NAMES.index("present")] > 0.5]
    # the square's bounding circle (centre (15, 0), radius sqrt 2) and the circle; neither coast, 3 L abeam
    np.testing.assert_allclose(np.hypot(shown[:, 0], shown[:, 1]), [15.0, math.hypot(22.0, 2.0)], rtol=1e-6)
    np.testing.assert_allclose(shown[:, NEIGHBOUR_NAMES.index("size")], [math.sqrt(2.0), 0.6], rtol=1e-6)
    ray = {i: obs["own"][names.index(f"ray{i}")] for i in (4, 12)}  # abeam to starboard (east) and to port (west)
    assert ray[4] == pytest.approx(3.0, abs=1e-6) and ray[12] == pytest.approx(3.0, abs=1e-6)
