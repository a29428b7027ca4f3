"""Range rays: how far the static world is along fixed bearings from the bow (the ``rays`` observation option).

The ``neighbours`` rows show ships, static circles and static polygons (as bounding circles), never land, so a
coast, a channel or the mouth of a bay is invisible to them.  ``rays=K`` appends K values to any observation mode:
the distance from the ship's centre to the first static surface along the bearings ``2 pi i / K`` relative to the bow
(i = 0 .. K-1: ray 0 dead ahead, then clockwise, i.e. to starboard first), capped at ``ray_range_L``, in the
observing ship's L.  The surfaces are every edge of land, static polygons and the area boundary, and every static
circle: exactly what :class:`marinetraffic.sim.collision.CollisionWorld` holds, so a ray ends where the hull check
would meet something (ships are not on the chart: the ``neighbours`` rows see them).  A ship whose centre is
inside land, a static polygon or a circle, or outside the boundary, reads 0 on every ray.

Method.  Exact ray-segment and ray-circle intersections in numba (no raster, no resolution to choose).  Polygons
whose bounding box lies beyond the range are skipped whole; circles likewise.  The standard env
(:class:`~marinetraffic.envs.parallel.MarineTrafficEnv`) and the batched kernel (:mod:`.vector_kernel`) call the
same :func:`ray_row` on the same arrays, so their rays are the same to the bit.
Coordinates SI (x north, y east; heading clockwise from north).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..sim.collision import _in_ring

DEFAULT_RANGE_L = 10.0
"""Default ``ray_range_L``: 10 L (2.3 km for KCS) shows a coast several turning-circle diameters ahead."""

_jit = numba.njit(cache=True, nogil=True)
_PARALLEL_EPS = 1e-12
"""|cross(d, e)| / |e| below this (a ray parallel to an edge) is no crossing: the edges it meets end to end are."""


def ray_names(count: int) -> tuple[str, ...]:
    """Column names of the ``rays`` option: ``ray0`` .. ``ray{K-1}``."""
    return tuple(f"ray{i}" for i in range(count))


def check_ray_options(rays, ray_range_L) -> tuple[int, float]:
    """The env's ``rays`` and ``ray_range_L`` arguments, checked: (count, range in L)."""
    if type(rays) is bool or not isinstance(rays, (int, np.integer)) or rays < 0:
        raise ValueError(f"rays must be a whole number >= 0 (0: off), got {rays!r}")
    if type(ray_range_L) is bool or not isinstance(ray_range_L, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(ray_range_L)) or float(ray_range_L) <= 0.0:
        raise ValueError(f"ray_range_L must be a finite number > 0 (lengths of the own ship), got {ray_range_L!r}")
    return int(rays), float(ray_range_L)


@_jit
def _box_distance(px, py, box):
    """Distance from (px, py) to the axis-aligned box (xmin, ymin, xmax, ymax); 0 inside."""
    dx = max(box[0] - px, 0.0, px - box[2])
    dy = max(box[1] - py, 0.0, py - box[3])
    return math.sqrt(dx * dx + dy * dy)


@_jit
def _rays_to_ring(px, py, dirs, v, start, end, out):
    """Shorten ``out[i]`` (m) to the nearest crossing of ray i (unit direction ``dirs[i]``) with the closed ring
    ``v[start:end]``."""
    j = end - 1
    for s in range(start, end):
        ax, ay = v[j, 0], v[j, 1]
        ex, ey = v[s, 0] - ax, v[s, 1] - ay
        wx, wy = ax - px, ay - py
        elen = math.sqrt(ex * ex + ey * ey)
        w_e = wx * ey - wy * ex
        for i in range(dirs.shape[0]):
            dx, dy = dirs[i, 0], dirs[i, 1]
            denom = dx * ey - dy * ex
            if abs(denom) <= _PARALLEL_EPS * elen:
                continue
            t = w_e / denom
            if t < 0.0 or t >= out[i]:
                continue
            u = (wx * dy - wy * dx) / denom
            if 0.0 <= u <= 1.0:
                out[i] = t
        j = s


@_jit
def _rays_to_polygons(px, py, dirs, reach, v, offsets, boxes, out) -> bool:
    """Every polygon of a packed set (``collision._pack_polygons``) within ``reach``; True if (px, py) is inside
    one (then ``out`` is left as it is)."""
    for g in range(offsets.shape[0] - 1):
        if _box_distance(px, py, boxes[g]) > reach:
            continue
        start, end = offsets[g], offsets[g + 1]
        if _in_ring(px, py, v, start, end):
            return True
        _rays_to_ring(px, py, dirs, v, start, end, out)
    return False


@_jit
def ray_row(px, py, heading, length_m, range_L, circles, pv, poff, pbox, lv, loff, lbox, bv, out):
    """``out[i]`` = the distance (in L = ``length_m``) from (px, py) to the first static surface along the bearing
    ``2 pi i / K`` relative to ``heading`` (K = ``out.shape[0]``), at most ``range_L``; 0 on every ray when the
    point is inside a body or outside the boundary (module docstring).  Arrays as
    :class:`marinetraffic.sim.collision.CollisionWorld` packs them (circles (C, 3); polygon and land vertices,
    offsets and boxes; boundary vertices (B, 2), (0, 2) for none)."""
    k = out.shape[0]
    if k == 0:
        return
    reach = range_L * length_m
    dirs = np.empty((k, 2))
    dist = np.empty(k)
    for i in range(k):
        a = heading + 2.0 * math.pi * i / k
        dirs[i, 0] = math.cos(a)
        dirs[i, 1] = math.sin(a)
        dist[i] = reach
    inside = False
    for q in range(circles.shape[0]):
        cx, cy, r = circles[q, 0], circles[q, 1], circles[q, 2]
        fx, fy = px - cx, py - cy
        ff = fx * fx + fy * fy
        if ff <= r * r:
            inside = True
            break
        if math.sqrt(ff) - r > reach:
            continue
        for i in range(k):
            b = fx * dirs[i, 0] + fy * dirs[i, 1]
            disc = b * b - (ff - r * r)
            if disc < 0.0:
                continue
            t = -b - math.sqrt(disc)
            if 0.0 <= t < dist[i]:
                dist[i] = t
    if not inside:
        inside = _rays_to_polygons(px, py, dirs, reach, pv, poff, pbox, dist)
    if not inside:
        inside = _rays_to_polygons(px, py, dirs, reach, lv, loff, lbox, dist)
    if not inside and bv.shape[0] >= 3:
        if not _in_ring(px, py, bv, 0, bv.shape[0]):
            inside = True
        else:
            _rays_to_ring(px, py, dirs, bv, 0, bv.shape[0], dist)
    for i in range(k):
        out[i] = 0.0 if inside else dist[i] / length_m


@_jit
def ray_rows(alive, ship, length, pos, heading, range_L, circles, pv, poff, pbox, lv, loff, lbox, bv, out):
    """:func:`ray_row` of every live agent: row a of ``out`` (A, K) for agent a (world ship ``ship[a]``, length
    ``length[a]`` m); rows of retired agents are left as they are."""
    for a in range(out.shape[0]):
        if alive[a]:
            s = ship[a]
            ray_row(pos[s, 0], pos[s, 1], heading[s], length[a], range_L, circles, pv, poff, pbox, lv, loff, lbox,
                    bv, out[a])


__all__ = ["DEFAULT_RANGE_L", "check_ray_options", "ray_names", "ray_row", "ray_rows"]
