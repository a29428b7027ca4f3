"""The static map a planner steers by: land, static polygons and circles, and the area boundary of a scenario.

:meth:`Chart.from_instance` packs them once per scenario into flat arrays that compiled code reads:

* ``segments`` (S, 4): every edge (ax, ay, bx, by) of land, static polygons and the boundary, for distances;
* ``vertices`` / ``offsets`` / ``boxes``: land and static polygons as rings with bounding boxes, for
  point-in-polygon (a point inside land is aground, whatever its distance to the edges);
* ``circles`` (C, 3): static circles (x, y, r);
* ``boundary`` (B, 2): the area's polygon, (0, 2) when none (a point outside it is aground).

:func:`clearance_one` (numba) is the signed clearance of a point: its distance to the nearest shape, negative when
inside land or a static body or outside the boundary (-1 m: the planner only needs the sign there).  The SB-MPC v2
grounding cost (:mod:`.sbmpc`) evaluates it along every candidate's predicted path.

Method.  Exact segment distances in numba, with a per-plan cull of the segments the ship cannot reach within the
horizon (:func:`near_segments`).  Measured against a shapely 2 STRtree / prepared-geometry query of the same points
and against a precomputed distance field (``benchmarks/sbmpc_speed.py``, the "chart" lines); the figures are in
the module docstring of :mod:`.sbmpc` and the CHANGELOG.  Exact distances won and need no resolution choice.
Coordinates SI (x north, y east).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..sim.collision import _circle_rows, _in_ring, _pack_polygons, _polygon_vertices, _pt_seg_dist

_jit = numba.njit(cache=True, nogil=True)

INSIDE_M = -1.0
"""The clearance reported for a point inside land or a static body, or outside the boundary."""


def _ring_segments(v: np.ndarray) -> np.ndarray:
    return np.column_stack([v, np.roll(v, -1, axis=0)])


@dataclass(frozen=True)
class Chart:
    """Packed static shapes (module docstring).  Build with :meth:`from_instance` or :meth:`from_shapes`."""

    segments: np.ndarray
    vertices: np.ndarray
    offsets: np.ndarray
    boxes: np.ndarray
    circles: np.ndarray
    boundary: np.ndarray

    @classmethod
    def from_shapes(cls, land=(), polygons=(), circles=(), boundary=None) -> "Chart":
        """``land`` and ``polygons``: PolygonObstacle-like objects or (K, 2) vertex arrays (both are solid to the
        planner); ``circles``: CircleObstacle-like objects or (x, y, r) rows; ``boundary``: a polygon or None."""
        solid = list(land) + list(polygons)
        vertices, offsets, boxes = _pack_polygons(solid)
        rings = [_ring_segments(_polygon_vertices(p)) for p in solid]
        bnd = np.zeros((0, 2)) if boundary is None else np.ascontiguousarray(_polygon_vertices(boundary))
        if len(bnd):
            rings.append(_ring_segments(bnd))
        segments = np.ascontiguousarray(np.concatenate(rings) if rings else np.zeros((0, 4)))
        chart = cls(segments, vertices, offsets, boxes, np.ascontiguousarray(_circle_rows(circles)), bnd)
        for a in (chart.segments, chart.vertices, chart.offsets, chart.boxes, chart.circles, chart.boundary):
            a.setflags(write=False)
        return chart

    @classmethod
    def from_instance(cls, instance) -> "Chart":
        """The chart of a compiled :class:`marinetraffic.scenario.compiled.ScenarioInstance`: its land, static
        polygons, static circles and boundary."""
        return cls.from_shapes(instance.land, instance.polygons, instance.circles, instance.boundary)

    @property
    def is_empty(self) -> bool:
        return self.segments.shape[0] == 0 and self.circles.shape[0] == 0

    def clearance(self, points_m) -> np.ndarray:
        """Signed clearance (m) of points (..., 2) (module docstring)."""
        p = np.ascontiguousarray(np.asarray(points_m, dtype=np.float64).reshape(-1, 2))
        out = np.empty(p.shape[0])
        _clearance_many(p, self.segments, self.vertices, self.offsets, self.boxes, self.circles, self.boundary,
                        out)
        return out.reshape(np.shape(points_m)[:-1])


EMPTY = Chart.from_shapes()
"""A chart with nothing on it (open sea)."""


@_jit
def clearance_one(px, py, segments, seg_index, n_seg, vertices, offsets, boxes, circles, boundary):
    """Signed clearance of (px, py) against the segments ``segments[seg_index[:n_seg]]``, every solid ring and
    circle and the boundary (module docstring)."""
    for p in range(boxes.shape[0]):
        if boxes[p, 0] <= px <= boxes[p, 2] and boxes[p, 1] <= py <= boxes[p, 3]:
            if _in_ring(px, py, vertices, offsets[p], offsets[p + 1]):
                return INSIDE_M
    if boundary.shape[0] > 0 and not _in_ring(px, py, boundary, 0, boundary.shape[0]):
        return INSIDE_M
    d = math.inf
    for c in range(circles.shape[0]):
        dc = math.hypot(px - circles[c, 0], py - circles[c, 1]) - circles[c, 2]
        if dc <= 0.0:
            return INSIDE_M
        d = min(d, dc)
    for q in range(n_seg):
        s = seg_index[q]
        d = min(d, _pt_seg_dist(px, py, segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3]))
    return d


@_jit
def near_segments(px, py, reach_m, segments, out):
    """Indices of the segments within ``reach_m`` of (px, py) into ``out``; returns their count.  A segment
    farther than the ship can travel in the horizon (plus the clearance that still costs) cannot change a
    candidate's clearance below that margin."""
    n = 0
    for s in range(segments.shape[0]):
        if _pt_seg_dist(px, py, segments[s, 0], segments[s, 1], segments[s, 2], segments[s, 3]) <= reach_m:
            out[n] = s
            n += 1
    return n


@_jit
def _clearance_many(points, segments, vertices, offsets, boxes, circles, boundary, out):
    idx = np.arange(segments.shape[0])
    for k in range(points.shape[0]):
        out[k] = clearance_one(points[k, 0], points[k, 1], segments, idx, segments.shape[0], vertices, offsets,
                               boxes, circles, boundary)
