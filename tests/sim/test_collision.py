"""Collision detection (marinetraffic.sim.collision): constructed contacts, shapely as the oracle, broad phase."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from marinetraffic.sim import collision
from marinetraffic import geometry
from marinetraffic.sim.collision import CollisionWorld, ShapelyCollisionWorld
from marinetraffic.scenario import compiled

L, B = 230.0, 32.2
EPS = 1e-6
headings = st.floats(-math.pi, math.pi, allow_nan=False)


def _unit(psi):
    return np.array([math.cos(psi), math.sin(psi)])


def _starboard(psi):
    return np.array([-math.sin(psi), math.cos(psi)])


def _contacts(c):
    return sorted(c)


def test_hull_polygons_match_geometry_hull_outline():
    x, y, psi = np.array([0.0, 10.0, -300.0]), np.array([5.0, -2.0, 40.0]), np.array([0.0, 2.0, -1.0])
    lengths, beams = np.array([230.0, 100.0, 320.0]), np.array([32.2, 15.0, 58.0])
    hulls = collision.hull_polygons(x, y, psi, lengths, beams)
    for n in range(3):
        np.testing.assert_allclose(hulls[n], geometry.hull_outline(lengths[n], beams[n], x[n], y[n], psi[n]),
                                   atol=1e-9)


@pytest.mark.parametrize("psi", [0.0, 0.7, math.pi / 2, -2.4, math.pi])
@pytest.mark.parametrize("sign", [-1, 1])
def test_bow_tip_into_circle(psi, sign):
    r = 20.0
    tip = 0.5 * L * _unit(psi)
    centre = tip + (r - sign * EPS) * _unit(psi)  # sign +1: eps inside, -1: eps clear
    world = CollisionWorld(circles=[(centre[0], centre[1], r)])
    contacts = world.check([0.0], [0.0], [psi], L, B)
    assert _contacts(contacts) == ([(0, 0, "static")] if sign > 0 else [])
    # The same circle as a moving obstacle gives the moving kind.
    contacts = CollisionWorld().check([0.0], [0.0], [psi], L, B, moving_xy_m=[centre], moving_radius_m=[r])
    assert _contacts(contacts) == ([(0, 0, "moving")] if sign > 0 else [])


@pytest.mark.parametrize("psi", [0.0, 0.3, -1.9, math.pi / 2])
@pytest.mark.parametrize("gap,touch", [(-EPS, True), (0.0, True), (EPS, False), (5.0, False), (-10.0, True)])
def test_side_by_side_at_beam_distance(psi, gap, touch):
    offset = (B + gap) * _starboard(psi)
    world = CollisionWorld()
    contacts = world.check([0.0, offset[0]], [0.0, offset[1]], [psi, psi], L, B)
    assert _contacts(contacts) == ([(0, 1, "ship"), (1, 0, "ship")] if touch else [])
    gap_m = world.clearance([0.0, offset[0]], [0.0, offset[1]], [psi, psi], L, B).ship[0, 1]
    assert gap_m == pytest.approx(max(gap, 0.0), abs=1e-7)


@pytest.mark.parametrize("psi", [0.0, 1.1, -2.0])
@pytest.mark.parametrize("sign", [-1, 1])
def test_bow_into_stern(psi, sign):
    # Ship 1 directly ahead of ship 0: bow tip of 0 against the transom of 1 at L +- eps.
    ahead = (L - sign * EPS) * _unit(psi)
    contacts = CollisionWorld().check([0.0, ahead[0]], [0.0, ahead[1]], [psi, psi], L, B)
    assert bool(len(contacts)) == (sign > 0)


def test_crossing_at_right_angles_rotated():
    # Ship 1 heading east, its port side against the bow tip of ship 0 (heading north).
    for rot in (0.0, 0.4, 2.5):
        for gap, touch in ((-EPS, True), (EPS, False)):
            p1 = np.array([0.5 * L + 0.5 * B + gap, 0.0])
            c, s = math.cos(rot), math.sin(rot)
            p1r = np.array([c * p1[0] - s * p1[1], s * p1[0] + c * p1[1]])
            contacts = CollisionWorld().check([0.0, p1r[0]], [0.0, p1r[1]], [rot, rot + math.pi / 2], L, B)
            assert bool(len(contacts)) == touch


def test_hull_corner_into_nonconvex_polygon_notch():
    # A U-shaped island: the ship sits inside the notch, bounding box overlapping, hull clear by 1 m each side.
    u = np.array([[-400.0, -100.0], [400.0, -100.0], [400.0, 100.0], [-400.0, 100.0], [-400.0, 0.5 * B + 1.0],
                  [300.0, 0.5 * B + 1.0], [300.0, -0.5 * B - 1.0], [-400.0, -0.5 * B - 1.0]])
    world = CollisionWorld(land=[u])
    assert len(world.check([0.0], [0.0], [0.0], L, B)) == 0
    assert world.clearance([0.0], [0.0], [0.0], L, B).land[0, 0] == pytest.approx(1.0)
    # Pushed forward until the bow tip reaches the notch's end at x = 300: contact.
    assert _contacts(world.check([300.0 - 0.5 * L + EPS], [0.0], [0.0], L, B)) == [(0, 0, "land")]
    assert len(world.check([300.0 - 0.5 * L - EPS], [0.0], [0.0], L, B)) == 0
    # The same polygon as a static obstacle after one circle: numbered 1.
    world = CollisionWorld(circles=[(5000.0, 0.0, 10.0)], polygons=[u])
    assert _contacts(world.check([0.0], [1.5], [0.0], L, B)) == [(0, 1, "static")]
    assert world.static_polygon_index(0) == 1


def test_ship_inside_polygon_counts_as_contact():
    big = np.array([[-1000.0, -1000.0], [1000.0, -1000.0], [1000.0, 1000.0], [-1000.0, 1000.0]])
    assert _contacts(CollisionWorld(land=[big]).check([0.0], [0.0], [0.3], L, B)) == [(0, 0, "land")]
    # And a tiny rock entirely under the hull.
    rock = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert _contacts(CollisionWorld(polygons=[rock]).check([0.0], [0.0], [0.3], L, B)) == [(0, 0, "static")]


@pytest.mark.parametrize("psi", [0.0, math.pi / 2, math.pi])
def test_boundary_edge(psi):
    box = np.array([[-1000.0, -1000.0], [1000.0, -1000.0], [1000.0, 1000.0], [-1000.0, 1000.0]])
    world = CollisionWorld(boundary=box)
    # The hull's extreme north point reaches x = 1000 +- eps.
    reach = 0.5 * L if psi == 0.0 else (0.5 * B if psi == math.pi / 2 else 0.5 * L)
    for gap, leaves in ((-EPS, True), (EPS, False), (50.0, False)):
        x = 1000.0 - reach - gap
        assert _contacts(world.check([x], [0.0], [psi], L, B)) == ([(0, -1, "boundary")] if leaves else [])
    assert world.clearance([1000.0 - reach - 50.0], [0.0], [psi], L, B).boundary[0] == pytest.approx(50.0)


def test_boundary_strip_through_the_hull():
    # A boundary with a narrow slot cut right across the hull: every hull vertex is inside the area, every slot
    # vertex is outside the hull, yet the hull crosses water outside the area.
    slot = np.array([[-1000.0, -1000.0], [1000.0, -1000.0], [1000.0, 1000.0], [10.0, 1000.0], [10.0, -500.0],
                     [-10.0, -500.0], [-10.0, 1000.0], [-1000.0, 1000.0]])
    world = CollisionWorld(boundary=slot)
    assert _contacts(world.check([0.0], [-700.0], [0.0], L, B)) == []  # west of the slot's end: clear
    assert _contacts(world.check([0.0], [0.0], [0.0], L, B)) == [(0, -1, "boundary")]
    assert not shapely.Polygon(slot).covers(shapely.Polygon(geometry.hull_outline(L, B, 0.0, 0.0, 0.0)))


def test_safety_radius():
    world = CollisionWorld(circles=[(2.0 * L, 0.0, 10.0)])
    xs, ys = [0.0, 0.0], [0.0, 2.0 * L]
    assert len(world.check(xs, ys, [0.0, 0.0], L, B)) == 0
    c = world.check(xs, ys, [0.0, 0.0], L, B, safety_radius_m=[2.1 * L, 0.0])
    # Ship 0's disc reaches ship 1's centre (2 L) and the circle's surface (2 L - 10 m); ship 1 has none of its own
    # but the ship-ship pair takes the larger of the two radii.
    assert _contacts(c) == [(0, 0, "static"), (0, 1, "ship"), (1, 0, "ship")]
    assert len(world.check(xs, ys, [0.0, 0.0], L, B, safety_radius_m=1.9 * L)) == 0


def test_inactive_ships_take_no_part():
    world = CollisionWorld(circles=[(0.0, 0.0, 5.0)])
    c = world.check([0.0, 0.0], [0.0, 10.0], [0.0, 0.0], L, B, active=[False, True])
    assert _contacts(c) == [(1, 0, "static")]


def test_many_contacts_grow_the_buffer_and_sort():
    n = 40
    world = CollisionWorld()
    c = world.check(np.zeros(n), np.linspace(0.0, 1.0, n), np.zeros(n), L, B)
    assert len(c) == n * (n - 1)
    keys = list(zip(c.ship.tolist(), c.kind.tolist(), c.other.tolist()))
    assert keys == sorted(keys)
    assert c.collided(n).all()
    assert c.of_ship(3)[:2] == [(0, "ship"), (1, "ship")]


def test_from_scenario():
    inst = compiled.ScenarioInstance(
        id="t-v1", family="test", description="", content_hash="0", seed=0, dt_s=1.0, max_substep_nd=0.1,
        reference_length_m=L, reference_speed_mps=12.0, current_mps=(0.0, 0.0), vessels=(),
        circles=(compiled.CircleObstacle(500.0, 0.0, 400.0),),
        polygons=(compiled.PolygonObstacle(np.array([[-50.0, 300.0], [50.0, 300.0], [0.0, 400.0]])),),
        land=(compiled.PolygonObstacle(np.array([[-50.0, -300.0], [50.0, -300.0], [0.0, -400.0]])),),
        boundary=compiled.PolygonObstacle(np.array([[-2e3, -2e3], [2e3, -2e3], [2e3, 2e3], [-2e3, 2e3]])))
    world = CollisionWorld.from_scenario(inst)
    assert world.n_static == 2 and world.n_land == 1
    assert _contacts(world.check([0.0], [0.0], [0.0], L, B)) == [(0, 0, "static")]
    assert _contacts(world.check([-1900.0], [300.0], [math.pi], L, B)) == [(0, -1, "boundary")]


# ---- random configurations: shapely as the oracle --------------------------------------------------------------

def _star(rng, centre, r_lo, r_hi, k):
    # One vertex per angular sector: strictly increasing angles make a simple, star-shaped (often non-convex) ring.
    angles = (np.arange(k) + rng.uniform(0.1, 0.9, k)) * (2 * math.pi / k) + rng.uniform(0.0, 2 * math.pi)
    radii = rng.uniform(r_lo, r_hi, k)
    return np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])


def _random_world(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 7))
    span = 800.0
    ships = dict(x=rng.uniform(-span, span, n), y=rng.uniform(-span, span, n), psi=rng.uniform(-math.pi, math.pi, n),
                 length=rng.uniform(50.0, 320.0, n))
    ships["beam"] = ships["length"] * rng.uniform(0.1, 0.2, n)
    circles = [(*rng.uniform(-span, span, 2), rng.uniform(0.0, 150.0)) for _ in range(int(rng.integers(0, 4)))]
    polygons = [_star(rng, rng.uniform(-span, span, 2), 20.0, 300.0, int(rng.integers(3, 9)))
                for _ in range(int(rng.integers(0, 3)))]
    land = [_star(rng, rng.uniform(-span, span, 2), 50.0, 500.0, int(rng.integers(3, 12)))
            for _ in range(int(rng.integers(0, 3)))]
    boundary = _star(rng, (0.0, 0.0), 600.0, 1400.0, int(rng.integers(3, 14))) if rng.random() < 0.7 else None
    m = int(rng.integers(0, 3))
    moving = rng.uniform(-span, span, (m, 2))
    moving_r = rng.uniform(0.0, 100.0, m)
    safety = rng.uniform(0.0, 300.0, n) if rng.random() < 0.3 else np.zeros(n)
    return ships, circles, polygons, land, boundary, moving, moving_r, safety


def _ambiguous(ships, circles, polygons, land, boundary, moving, moving_r, safety, tol=1e-6):
    """Configurations within tol of touching, where any two exact implementations may round differently."""
    hulls = shapely.polygons(collision.hull_polygons(ships["x"], ships["y"], ships["psi"], ships["length"],
                                                     ships["beam"]))
    centres = np.column_stack([ships["x"], ships["y"]])
    cpts = shapely.points(centres)
    near = lambda d: np.any((np.asarray(d) > 0.0) & (np.asarray(d) < tol))  # noqa: E731
    if len(hulls) > 1 and near(shapely.distance(hulls[:, None], hulls[None, :])):
        return True
    for xyr in [np.array(circles).reshape(-1, 3), np.column_stack([moving, moving_r]).reshape(-1, 3)]:
        if len(xyr):
            d = shapely.distance(hulls[:, None], shapely.points(xyr[:, :2])[None, :]) - xyr[None, :, 2]
            cd = np.hypot(centres[:, None, 0] - xyr[None, :, 0], centres[:, None, 1] - xyr[None, :, 1])
            if np.any(np.abs(d) < tol) or np.any((np.abs(cd - xyr[None, :, 2] - safety[:, None]) < tol)
                                                 & (safety[:, None] > 0)):
                return True
    geoms = [shapely.Polygon(p) for p in polygons + land]
    if geoms:
        g = np.array(geoms, dtype=object)
        if near(shapely.distance(hulls[:, None], g[None, :])):
            return True
        d = shapely.distance(cpts[:, None], g[None, :])
        if np.any((np.abs(d - safety[:, None]) < tol) & (safety[:, None] > 0)):
            return True
    if len(hulls) > 1 and np.any(safety > 0):
        cd = np.hypot(centres[:, None, 0] - centres[None, :, 0], centres[:, None, 1] - centres[None, :, 1])
        if np.any(np.abs(cd - np.maximum(safety[:, None], safety[None, :])) < tol):
            return True
    if boundary is not None and near(shapely.distance(shapely.Polygon(boundary).exterior, hulls)):
        return True
    return False


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_matches_shapely_on_random_configurations(seed):
    ships, circles, polygons, land, boundary, moving, moving_r, safety = cfg = _random_world(seed)
    assume(not _ambiguous(*cfg))
    args = (ships["x"], ships["y"], ships["psi"], ships["length"], ships["beam"])
    kw = dict(safety_radius_m=safety, moving_xy_m=moving, moving_radius_m=moving_r)
    ours = CollisionWorld(circles, polygons, land, boundary).check(*args, **kw)
    oracle = ShapelyCollisionWorld(circles, polygons, land, boundary).check(*args, **kw)
    assert list(ours) == list(oracle)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_clearance_matches_shapely_and_broad_phase_misses_nothing(seed):
    ships, circles, polygons, land, boundary, moving, moving_r, _ = cfg = _random_world(seed)
    n = len(ships["x"])
    cfg = cfg[:-1] + (np.zeros(n),)
    assume(not _ambiguous(*cfg))
    args = (ships["x"], ships["y"], ships["psi"], ships["length"], ships["beam"])
    world = CollisionWorld(circles, polygons, land, boundary)
    clr = world.clearance(*args, moving_xy_m=moving, moving_radius_m=moving_r)
    hulls = shapely.polygons(collision.hull_polygons(*args))
    if n > 1:
        ref = shapely.distance(hulls[:, None], hulls[None, :])
        off = ~np.eye(n, dtype=bool)
        np.testing.assert_allclose(clr.ship[off], ref[off], atol=1e-7)
    statics = [shapely.Point(x, y) for x, y, _ in circles] + [shapely.Polygon(p) for p in polygons]
    radii = [r for *_, r in circles] + [0.0] * len(polygons)
    for k, (g, r) in enumerate(zip(statics, radii)):
        np.testing.assert_allclose(clr.static[:, k], np.maximum(shapely.distance(hulls, g) - r, 0.0), atol=1e-7)
    for k, p in enumerate(land):
        np.testing.assert_allclose(clr.land[:, k], shapely.distance(hulls, shapely.Polygon(p)), atol=1e-7)
    if boundary is not None:
        bpoly = shapely.Polygon(boundary)
        expect = np.where(shapely.covers(bpoly, hulls), shapely.distance(bpoly.exterior, hulls), 0.0)
        np.testing.assert_allclose(clr.boundary, expect, atol=1e-7)
    # Broad phase: the contacts the stepping test reports are exactly the zero clearances of the exhaustive one.
    contacts = set(world.check(*args, moving_xy_m=moving, moving_radius_m=moving_r))
    expected = set()
    for i in range(n):
        expected |= {(i, j, "ship") for j in range(n) if j != i and clr.ship[i, j] == 0.0}
        expected |= {(i, k, "static") for k in range(world.n_static) if clr.static[i, k] == 0.0}
        expected |= {(i, k, "moving") for k in range(len(moving)) if clr.moving[i, k] == 0.0}
        expected |= {(i, k, "land") for k in range(world.n_land) if clr.land[i, k] == 0.0}
        if boundary is not None and clr.boundary[i] == 0.0:
            expected.add((i, -1, "boundary"))
    assert contacts == expected


def test_bad_shapes_rejected():
    with pytest.raises(ValueError):
        CollisionWorld(circles=[(0.0, 0.0, -1.0)])
    with pytest.raises(ValueError):
        CollisionWorld(polygons=[np.zeros((2, 2))])
    with pytest.raises(ValueError):
        CollisionWorld().check([0.0, 1.0], [0.0], [0.0, 0.0], L, B)


# ---- the 2-D broad phase against brute force ---------------------------------------------------------------------

def _brute_force_ship_rows(x, y, psi, length, beam, safety, active):
    """Every active pair through the same narrow phase, no broad phase at all: the contract the grid must keep."""
    n = len(x)
    hulls = collision.hull_polygons(x, y, psi, length, beam).reshape(-1, 2).copy()
    circumradius = np.hypot(0.5 * length, 0.5 * beam)  # the five-vertex outline's farthest vertex: the stern corners
    rb = np.maximum(circumradius, safety)
    out = np.zeros((4 * n * n + 2, 3), dtype=np.int64)
    count = 0
    for i in range(n):
        for j in range(i + 1, n):
            if active[i] and active[j]:
                count = collision._ship_pair(i, j, x, y, rb, safety, hulls, collision.CONTACT_TOL_M, out, count)
    return sorted(map(tuple, out[:count].tolist()))


def _fleet(rng, layout, n):
    if layout == "lanes":  # parallel lanes across x, ships at the same few x: the sweep on x is O(N^2) here
        x = rng.choice([0.0, 40.0, 3000.0], n) + rng.normal(0.0, 30.0, n)
        y = rng.integers(0, max(n // 4, 1), n) * 260.0 + rng.normal(0.0, 40.0, n)
    elif layout == "cluster":  # a dense ball: many pairs in contact
        x, y = rng.normal(0.0, 400.0, n), rng.normal(0.0, 400.0, n)
    else:  # spread far apart, a few very large hulls: cells sized by the largest
        x, y = rng.uniform(-4e4, 4e4, n), rng.uniform(-5e3, 5e3, n)
    length = rng.uniform(50.0, 320.0, n)
    if layout == "spread":
        length[: max(n // 10, 1)] = 4000.0
    safety = np.where(rng.random(n) < 0.3, rng.uniform(0.0, 400.0, n), 0.0)
    return x, y, rng.uniform(-math.pi, math.pi, n), length, length * rng.uniform(0.1, 0.2, n), safety


def _assert_ship_rows_are_the_brute_force(rng, x, y, psi, length, beam, safety) -> int:
    """The ship contacts of the fleet (about 90 % of it active) are exactly the brute force's; how many there are."""
    active = rng.random(x.shape[0]) < 0.9
    got = CollisionWorld().check(x, y, psi, length, beam, safety_radius_m=safety, active=active)
    ours = sorted((int(a), int(b), 0) for a, b, kind in got if kind == "ship")
    expect = _brute_force_ship_rows(x, y, psi, length, beam, safety, active)
    assert ours == expect
    return len(expect)


@pytest.mark.parametrize("layout", ["lanes", "cluster", "spread"])
def test_grid_broad_phase_finds_exactly_the_brute_force_contacts(layout):
    rng = np.random.default_rng({"lanes": 1, "cluster": 2, "spread": 3}[layout])
    found_any = 0
    for _ in range(12):
        n = int(rng.integers(2, 160))
        x, y, psi, length, beam, safety = _fleet(rng, layout, n)
        found_any += _assert_ship_rows_are_the_brute_force(rng, x, y, psi, length, beam, safety)
    assert found_any > 20  # the fleets are dense enough to test something


@pytest.mark.parametrize("layout", ["lanes", "cluster", "spread"])
def test_few_ships_every_pair_finds_exactly_the_brute_force_contacts(layout):
    # Up to collision._ALL_PAIRS_MAX active ships the broad phase tests every pair instead of the grid.
    rng = np.random.default_rng({"lanes": 11, "cluster": 12, "spread": 13}[layout])
    found_any = 0
    for _ in range(40):
        n = int(rng.integers(2, collision._ALL_PAIRS_MAX + 4))
        x, y, psi, length, beam, safety = _fleet(rng, layout, n)
        if layout != "lanes":
            x, y = x / (4.0 if layout == "cluster" else 40.0), y / (4.0 if layout == "cluster" else 40.0)  # denser
        found_any += _assert_ship_rows_are_the_brute_force(rng, x, y, psi, length, beam, safety)
    assert found_any > 10


def test_broad_phase_falls_back_to_the_sweep_for_a_fleet_too_wide_for_the_grid():
    # More ships than the every-pair path takes, one of them 1e12 m away: the sweep on x finds the touching pair.
    n = collision._ALL_PAIRS_MAX + 3
    x = np.concatenate([[0.0, 0.0, 1e12], 5000.0 * np.arange(1, n - 2)])
    y = np.concatenate([[0.0, B - 1.0, 0.0], np.zeros(n - 3)])
    contacts = CollisionWorld().check(x, y, np.zeros(n), L, B)
    assert _contacts(contacts) == [(0, 1, "ship"), (1, 0, "ship")]


@pytest.mark.parametrize("layout", ["lanes", "cluster", "spread"])
def test_check_ship_into_gives_exactly_the_ships_rows_of_the_full_check(layout):
    # The batched env reads only its agent's contacts: check_ship_into's rows of that ship must be the full check's.
    rng = np.random.default_rng({"lanes": 21, "cluster": 22, "spread": 23}[layout])
    world = CollisionWorld(circles=[(0.0, 0.0, 60.0), (-300.0, 250.0, 40.0)],
                           polygons=[np.array([[0.0, 500.0], [200.0, 500.0], [200.0, 700.0], [0.0, 700.0]])],
                           boundary=np.array([[-3000.0, -3000.0], [3000.0, -3000.0], [3000.0, 3000.0],
                                              [-3000.0, 3000.0]]))
    statics = (world.circles, world.polygon_vertices, world.polygon_offsets, world.polygon_boxes,
               world.land_vertices, world.land_offsets, world.land_boxes, world.boundary)
    found = 0
    for _ in range(10):
        n = int(rng.integers(2, 40))
        x, y, psi, length, beam, safety = _fleet(rng, layout, n)
        x, y = x / 8.0, y / 8.0
        active = rng.random(n) < 0.9
        moving_xy = rng.normal(0.0, 300.0, (3, 2))
        moving_r = rng.uniform(10.0, 80.0, 3)
        args = (x, y, psi, length, beam, world.bow_fraction, safety, active, moving_xy, moving_r, *statics,
                collision.CONTACT_TOL_M)
        out = np.zeros((8 * n * n + 64, 3), dtype=np.int64)
        count = collision.check_kernel_into(*args, out, *collision.check_scratch(n, 3))
        full = out[:count].tolist()
        for ship in range(n):
            mine = np.zeros_like(out)
            k = collision.check_ship_into(ship, *args, mine, *collision.check_scratch(n, 3))
            rows = mine[:k].tolist()
            assert [r for r in rows if r[0] == ship] == [r for r in full if r[0] == ship]
            assert all(r[0] == ship or (r[1] == ship and r[2] == 0) for r in rows)
            found += sum(r[0] == ship for r in rows)
    assert found > 10


def test_broad_phase_falls_back_on_layouts_too_wide_for_the_grid():
    # Two touching hulls next to a ship 1e12 m away: more cells than the grid indexes, the sweep on x instead.
    x, y = np.array([0.0, 0.0, 1e12]), np.array([0.0, B - 1.0, 0.0])
    contacts = CollisionWorld().check(x, y, np.zeros(3), L, B)
    assert _contacts(contacts) == [(0, 1, "ship"), (1, 0, "ship")]


def test_check_kernel_into_reused_scratch_carries_nothing_between_calls():
    """The scratch a caller keeps (the world, the batched env) gives the rows of a fresh check in every call, also
    after a bigger scene and with every entry spoiled in between."""
    rng = np.random.default_rng(7)
    world = CollisionWorld(circles=[(400.0, 0.0, 60.0), (-300.0, 250.0, 40.0)],
                           polygons=[np.array([[0.0, 500.0], [200.0, 500.0], [200.0, 700.0], [0.0, 700.0]])],
                           boundary=np.array([[-2000.0, -2000.0], [2000.0, -2000.0], [2000.0, 2000.0],
                                              [-2000.0, 2000.0]]))
    statics = (world.circles, world.polygon_vertices, world.polygon_offsets, world.polygon_boxes,
               world.land_vertices, world.land_offsets, world.land_boxes, world.boundary)
    per_ship, hulls, moving, flags = collision.check_scratch(12, 3)
    seen = 0
    for n in (12, 3, 7, 1, 12):
        x, y = rng.uniform(-1800.0, 1800.0, n) * 0.4, rng.uniform(-1800.0, 1800.0, n) * 0.4
        psi = rng.uniform(-math.pi, math.pi, n)
        length, beam = rng.uniform(100.0, 300.0, n), rng.uniform(15.0, 40.0, n)
        safety = rng.uniform(0.0, 80.0, n)
        active = rng.random(n) < 0.8
        mxy, mr = rng.uniform(-600.0, 600.0, (2, 2)), np.array([30.0, 50.0])
        args = (x, y, psi, length, beam, world.bow_fraction, safety, active, mxy, mr) + statics + \
            (collision.CONTACT_TOL_M,)
        fresh = np.empty((256, 3), dtype=np.int64)
        count = collision.check_kernel(*args, fresh)
        for a in (per_ship, hulls, moving):
            a[...] = np.nan
        flags[...] = True
        kept = np.empty((256, 3), dtype=np.int64)
        assert collision.check_kernel_into(*args, kept, per_ship, hulls, moving, flags) == count
        np.testing.assert_array_equal(kept[:count], fresh[:count])
        seen += count
    assert seen > 0  # the scenes do meet something


def test_check_kernel_into_refuses_scratch_too_small():
    per_ship, hulls, moving, flags = collision.check_scratch(1, 0)
    z = np.zeros(2)
    with pytest.raises(ValueError, match="scratch"):
        collision.check_kernel_into(z, z, z, z + 230.0, z + 32.2, 0.2, z, np.zeros(0, dtype=np.bool_),
                                    np.zeros((0, 2)), np.zeros(1), np.zeros((0, 3)), np.zeros((0, 2)),
                                    np.zeros(1, dtype=np.int64), np.zeros((0, 4)), np.zeros((0, 2)),
                                    np.zeros(1, dtype=np.int64), np.zeros((0, 4)), np.zeros((0, 2)),
                                    collision.CONTACT_TOL_M, np.empty((8, 3), dtype=np.int64), per_ship, hulls,
                                    moving, flags)
