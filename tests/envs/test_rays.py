"""The ``rays`` observation option (marinetraffic.envs.rays): distances against shapely's intersections of the same
rays, the bearings' order, the inside case, the option's checks.  The batched env's rays equal the standard env's
on the seeds it reports (tests/envs/test_vector.py, the ``rays`` cases)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon

from marinetraffic.envs import rays
from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.sim.collision import CollisionWorld

# A channel with land on both sides, a static triangle and a circle in it, and a boundary (the batched env's test
# scenario in tests/envs/test_vector.py, without its traffic).
CHANNEL = """\
format_version: 1
id: rays-test-v1
description: "test: land, polygon, circle and boundary for the range rays"
units: {length: L, speed: U, angle: deg}
environment:
  boundary: [[-8, -7], [40, -7], [40, 7], [-8, 7]]
  land:
    - {name: west, polygon: [[-8, -7], [40, -7], [40, -3], [-8, -3]]}
    - {name: east, polygon: [[-8, 3], [40, 3], [40, 7], [-8, 7]]}
obstacles:
  - polygon: [[12, -1.5], [13, -1.5], [13, -0.5]]
  - circle: {centre: [20, 1.2], radius: 0.4}
vessels:
  - {name: own, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 1, route: [[18, 0], [34, 0.5]]}
termination:
  max_steps: 120
"""


@pytest.fixture(scope="module")
def channel(tmp_path_factory):
    path = tmp_path_factory.mktemp("rays") / "rays-test-v1.yaml"
    path.write_text(CHANNEL, encoding="utf-8")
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
                                                   ("channel", 32, 12.0)])
def test_rays_equal_shapely_intersections_along_an_episode(scenario, k, range_l, channel):
    scenario = channel if scenario == "channel" else scenario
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


def test_ray_zero_is_ahead_and_the_next_ones_turn_to_starboard(channel):
    # Own ship at (0, 0) heading north in the channel: land 3 L to starboard (east) and 3 L to port (west), the
    # boundary 8 L astern.
    env = MarineTrafficEnv(channel, rays=4, ray_range_L=20.0)
    observations, _ = env.reset(seed=0)
    ahead, starboard, astern, port = observations["own"][-4:]
    w = env.world
    length = float(w.length_m[int(w.agent_ids[0])])
    assert starboard == pytest.approx(3.0, abs=1e-5) and port == pytest.approx(3.0, abs=1e-5)
    assert astern == pytest.approx(8.0, abs=1e-5)
    # Ahead: the triangle (y -1.5 .. -0.5) and the circle (y 0.8 .. 1.6) are beside the ray, the boundary 40 L away.
    assert ahead == pytest.approx(20.0)
    assert length > 0.0


def test_a_point_inside_a_body_or_outside_the_boundary_reads_zero(channel):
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
