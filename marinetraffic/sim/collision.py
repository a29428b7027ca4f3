"""Collision detection between ship hulls, obstacles, land and the area boundary.

Shapes (x north, y east, SI):

* ships: the waterline outline of :func:`marinetraffic.geometry.hull_outline` (rectangle with a pointed bow, five
  vertices, convex, centred on midship), to scale;
* circles: static circular obstacles (built once per episode) and circular moving obstacles (passed per step, e.g.
  the paper's dynamic obstacles of size S_obs);
* polygons: static polygon obstacles and land, simple polygons, convex or not (built once per episode);
* the boundary: a simple polygon the hulls must stay inside; any part of a hull outside it is a ``boundary`` event
  (grounding on the chart edge / leaving the area).

A *contact* is an intersection of the closed shapes: touching counts (as in shapely's ``intersects``), to within
:data:`CONTACT_TOL_M`.  A per-ship *safety radius* s_i adds a disc around the ship's centre: ship-ship contact also
when the centre distance is below max(s_i, s_j); ship-obstacle/land contact also when the distance from the ship's
centre to the obstacle's shape is below s_i.  The boundary sees the hull only.

Method.  A broad phase first: every ship's bounding circle (radius max(hull circumradius, s_i)); ship pairs by
a uniform grid of cells one bounding diameter wide (:func:`_ship_contacts`; O(N log N) whatever the layout, where
sorting on x alone is O(N^2) for ships sharing lanes), circles by centre distance, polygons by their bounding
boxes.  Only pairs that survive go to the exact narrow phase, written here in numba: distances between segments
(0 when two segments properly cross), point-in-polygon by crossing number for containment, and for the boundary a
strict test (a hull vertex outside the boundary, a boundary vertex inside the hull, or two edges crossing
properly).  The same tests give hull-to-hull and hull-to-obstacle clearances (:meth:`CollisionWorld.clearance`).
A shapely 2 implementation of the same contract (:func:`check_shapely`) is the test oracle and the benchmark's
comparison (``benchmarks/collision.py``): on this machine the numba path is one to two orders of magnitude faster
per step, so it is the one the world uses.

Events are :class:`Contacts`: parallel arrays (ship, other, kind), sorted by ship, kind, other; a ship-ship contact
is reported from both sides, (i, j) and (j, i), so that every ship's events are the rows with ``ship == i``.
``other`` indexes within its kind: ships; static obstacles numbered circles first, then polygons, in the order
given; moving circles in the per-step arrays; land polygons; and -1 for the boundary.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator, Sequence

import numba
import numpy as np

KIND_SHIP = 0
KIND_STATIC = 1
KIND_MOVING = 2
KIND_LAND = 3
KIND_BOUNDARY = 4
KIND_NAMES = ("ship", "static", "moving", "land", "boundary")

CONTACT_TOL_M = 1e-9
"""Shapes closer than this (m) touch.  Far below any physical scale, above double rounding at harbour coordinates."""

DEFAULT_BOW_FRACTION = 0.2
"""Share of the length taken by the bow taper; the default of :func:`marinetraffic.geometry.hull_outline`."""

_jit = numba.njit(cache=True, nogil=True)
_jit_inline = numba.njit(cache=True, nogil=True, inline="always")


# ---- geometric primitives (numba) ------------------------------------------------------------------------------

@_jit
def _pt_seg_dist(px, py, ax, ay, bx, by):
    """Distance from point p to the closed segment ab."""
    dx, dy = bx - ax, by - ay
    l2 = dx * dx + dy * dy
    t = 0.0
    if l2 > 0.0:
        t = ((px - ax) * dx + (py - ay) * dy) / l2
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return math.sqrt(ex * ex + ey * ey)


@_jit
def _side(px, py, ax, ay, bx, by):
    """Signed distance of p from the line through ab (positive to the left, i.e. counter-clockwise in (x, y))."""
    dx, dy = bx - ax, by - ay
    n = math.sqrt(dx * dx + dy * dy)
    if n == 0.0:
        return 0.0
    return (dx * (py - ay) - dy * (px - ax)) / n


@_jit
def _proper_cross(ax, ay, bx, by, cx, cy, dx, dy, tol):
    """Segments ab and cd cross at one interior point, each endpoint clearly (> tol) off the other's line."""
    s1 = _side(cx, cy, ax, ay, bx, by)
    s2 = _side(dx, dy, ax, ay, bx, by)
    if not ((s1 > tol and s2 < -tol) or (s1 < -tol and s2 > tol)):
        return False
    s3 = _side(ax, ay, cx, cy, dx, dy)
    s4 = _side(bx, by, cx, cy, dx, dy)
    return (s3 > tol and s4 < -tol) or (s3 < -tol and s4 > tol)


@_jit
def _seg_seg_dist(ax, ay, bx, by, cx, cy, dx, dy):
    """Distance between closed segments ab and cd (0 when they cross)."""
    if _proper_cross(ax, ay, bx, by, cx, cy, dx, dy, 0.0):
        return 0.0
    d = _pt_seg_dist(ax, ay, cx, cy, dx, dy)
    d = min(d, _pt_seg_dist(bx, by, cx, cy, dx, dy))
    d = min(d, _pt_seg_dist(cx, cy, ax, ay, bx, by))
    return min(d, _pt_seg_dist(dx, dy, ax, ay, bx, by))


@_jit
def _in_ring(px, py, v, start, end):
    """Point in the simple polygon v[start:end] (crossing number; points on the edge may go either way)."""
    inside = False
    j = end - 1
    for i in range(start, end):
        xi, yi = v[i, 0], v[i, 1]
        xj, yj = v[j, 0], v[j, 1]
        if (yi > py) != (yj > py):
            xc = xi + (py - yi) * (xj - xi) / (yj - yi)
            if px < xc:
                inside = not inside
        j = i
    return inside


@_jit
def _ring_dist(px, py, v, start, end):
    """Distance from a point to the edges of the polygon v[start:end]."""
    d = math.inf
    j = end - 1
    for i in range(start, end):
        d = min(d, _pt_seg_dist(px, py, v[j, 0], v[j, 1], v[i, 0], v[i, 1]))
        j = i
    return d


@_jit
def _point_region_dist(px, py, v, start, end):
    """Distance from a point to the polygon region v[start:end] (0 inside)."""
    if _in_ring(px, py, v, start, end):
        return 0.0
    return _ring_dist(px, py, v, start, end)


@_jit
def _poly_poly_dist(h, hs, he, v, start, end, stop_below):
    """Distance between polygon regions h[hs:he] and v[start:end] (0 when they overlap).

    Returns as soon as a distance <= ``stop_below`` is found (contact tests need no more than that).
    """
    d = math.inf
    j = he - 1
    for i in range(hs, he):
        ax, ay, bx, by = h[j, 0], h[j, 1], h[i, 0], h[i, 1]
        m = end - 1
        for k in range(start, end):
            d = min(d, _seg_seg_dist(ax, ay, bx, by, v[m, 0], v[m, 1], v[k, 0], v[k, 1]))
            if d <= stop_below:
                return d
            m = k
        j = i
    # No edges meet: either disjoint, or one polygon lies inside the other.
    if _in_ring(h[hs, 0], h[hs, 1], v, start, end) or _in_ring(v[start, 0], v[start, 1], h, hs, he):
        return 0.0
    return d


@_jit
def _leaves_region(h, hs, he, v, start, end, tol):
    """Part of the convex hull h[hs:he] lies strictly outside the simple polygon region v[start:end]."""
    for i in range(hs, he):
        if not _in_ring(h[i, 0], h[i, 1], v, start, end) and _ring_dist(h[i, 0], h[i, 1], v, start, end) > tol:
            return True
    # A boundary vertex strictly inside the (convex, counter-clockwise or clockwise) hull.
    for k in range(start, end):
        pos, neg = True, True
        j = he - 1
        for i in range(hs, he):
            s = _side(v[k, 0], v[k, 1], h[j, 0], h[j, 1], h[i, 0], h[i, 1])
            pos = pos and s > tol
            neg = neg and s < -tol
            j = i
        if pos or neg:
            return True
    # Edges crossing properly (a strip of outside cutting through the hull with all vertices on either side).
    j = he - 1
    for i in range(hs, he):
        m = end - 1
        for k in range(start, end):
            if _proper_cross(h[j, 0], h[j, 1], h[i, 0], h[i, 1], v[m, 0], v[m, 1], v[k, 0], v[k, 1], tol):
                return True
            m = k
        j = i
    return False


@_jit
def _hull_meets_polygon(cx, cy, circumradius, safety, h, hs, he, v, start, end, tol):
    """Contact of a hull (or its safety disc) with a polygon region.

    The centre's distance to the region decides most cases in O(K) point-segment distances (centre inside, or the
    polygon beyond the hull's circumcircle); only the rest pay the O(5 K) exact hull test.
    """
    dc = _point_region_dist(cx, cy, v, start, end)
    if dc == 0.0 or dc < safety:
        return True
    if dc > circumradius + tol:
        return False
    return _poly_poly_dist(h, hs, he, v, start, end, tol) <= tol


@_jit
def _build_hulls(x, y, psi, length, beam, bow_fraction, hulls, radius):
    """Fill hulls (N*5, 2) with the outlines of geometry.hull_outline and radius (N,) with their circumradii."""
    for n in range(x.shape[0]):
        _build_hull(n, x, y, psi, length, beam, bow_fraction, hulls)
        radius[n] = _hull_radius(length[n], beam[n], bow_fraction)


@_jit
def _hull_corner(k, hl, hb, sh):
    """Corner ``k`` (bow, starboard shoulder, starboard quarter, port quarter, port shoulder) of a hull in its body
    frame."""
    if k == 0:
        return hl, 0.0
    if k == 1:
        return sh, hb
    if k == 2:
        return -hl, hb
    if k == 3:
        return -hl, -hb
    return sh, -hb


@_jit
def _build_hull(n, x, y, psi, length, beam, bow_fraction, hulls):
    """Rows 5 n .. 5 n + 4 of ``hulls``: ship n's outline over ground."""
    hl = 0.5 * length[n]
    hb = 0.5 * beam[n]
    sh = hl - bow_fraction * length[n]
    c, s = math.cos(psi[n]), math.sin(psi[n])
    for k in range(5):
        bx, by = _hull_corner(k, hl, hb, sh)
        hulls[5 * n + k, 0] = x[n] + bx * c - by * s
        hulls[5 * n + k, 1] = y[n] + bx * s + by * c


@_jit
def _hull_radius(length, beam, bow_fraction):
    """A hull's circumradius about its midship: it does not depend on the pose, so no outline is needed for it."""
    hl = 0.5 * length
    hb = 0.5 * beam
    sh = hl - bow_fraction * length
    r = 0.0
    for k in range(5):
        bx, by = _hull_corner(k, hl, hb, sh)
        r = max(r, math.sqrt(bx * bx + by * by))
    return r


@_jit
def _outline(i, poses, hulls, built):
    """Ship i's outline in ``hulls`` (rows 5 i .. 5 i + 4), built the first time a narrow phase needs it:
    ``poses`` = (x, y, psi, length, beam, bow fraction).  Most ships meet nothing in most steps, and their
    outlines (a cosine and a sine each) were most of the check at 1 000 ships."""
    if not built[i]:
        x, y, psi, length, beam, bow_fraction = poses
        _build_hull(i, x, y, psi, length, beam, bow_fraction, hulls)
        built[i] = True


@_jit
def _sort_rows(out, count):
    """Sort the first ``count`` rows by (ship, kind, other) through one packed int64 key."""
    if count < 2:
        return
    span = 2
    for a in range(count):
        span = max(span, out[a, 1] + 2)
    keys = np.empty(count, dtype=np.int64)
    for a in range(count):
        keys[a] = (out[a, 0] * 5 + out[a, 2]) * span + out[a, 1] + 1
    order = np.argsort(keys)
    rows = out[:count].copy()
    for a in range(count):
        for c in range(3):
            out[a, c] = rows[order[a], c]


@_jit
def _circle_within_reach(x, y, rb, cx, cy, r):
    """:func:`_hull_meets_circle`'s bounding-circle test alone (False: no contact, no outline needed)."""
    dx, dy = cx - x, cy - y
    reach = rb + r
    return not dx * dx + dy * dy > reach * reach


@_jit
def _hull_meets_circle(x, y, rb, safety, hulls, hs, he, cx, cy, r, tol):
    """Contact of one hull (centre (x, y), bounding radius ``rb``, safety radius ``safety``) with a circle: a
    bounding-circle broad phase, then the centre distance against the safety radius or the exact hull distance."""
    dx, dy = cx - x, cy - y
    reach = rb + r
    if dx * dx + dy * dy > reach * reach:
        return False
    return math.sqrt(dx * dx + dy * dy) - r < safety or _point_region_dist(cx, cy, hulls, hs, he) <= r + tol


@_jit
def _emit(out, count, i, j, kind):
    if count < out.shape[0]:
        out[count, 0] = i
        out[count, 1] = j
        out[count, 2] = kind
    return count + 1


@_jit
def _ship_pair(i, j, x, y, rb, safety, hulls, tol, out, count, poses=None, built=None):
    """The narrow phase of one ship pair whose cells neighbour: a bounding-circle test, then the safety discs or
    the exact hulls; a contact is emitted from both sides.  The test is symmetric in (i, j), so the order in which
    a broad phase meets the pair does not matter.  ``poses`` and ``built`` (:func:`_outline`'s) build the two
    outlines when the exact test needs them; without them every outline must be in ``hulls`` already."""
    dx, dy = x[j] - x[i], y[j] - y[i]
    reach = rb[i] + rb[j]
    if dx * dx + dy * dy > reach * reach:
        return count
    hit = math.sqrt(dx * dx + dy * dy) < max(safety[i], safety[j])
    if not hit:
        if built is not None:  # None: the caller built every outline
            _outline(i, poses, hulls, built)
            _outline(j, poses, hulls, built)
        hit = _poly_poly_dist(hulls, 5 * i, 5 * i + 5, hulls, 5 * j, 5 * j + 5, tol) <= tol
    if hit:
        count = _emit(out, count, i, j, 0)
        count = _emit(out, count, j, i, 0)
    return count


_GRID_MAX_CELLS = 1 << 26
"""Cells per axis beyond which the grid falls back to the sweep (the cell index of a ship far out would lose the
precision that keeps touching pairs in neighbouring cells; no real scenario comes near it)."""


_ALL_PAIRS_MAX = 16
"""Active ships up to which :func:`_ship_contacts` tests every pair instead of building the grid (finite positions):
at 4 hulls (imazu-14) the grid's six small arrays, sort and searches were most of the contact check."""


@_jit
def _ship_contacts_sweep(x, y, rb, safety, active, hulls, tol, out, count, ids, poses, built):
    """Ship pairs by sort-and-sweep on x of the bounding circles (the fallback of :func:`_ship_contacts`)."""
    lo = np.empty(ids.shape[0])
    for a in range(ids.shape[0]):
        lo[a] = x[ids[a]] - rb[ids[a]]
    order = np.argsort(lo)
    for a in range(ids.shape[0]):
        i = ids[order[a]]
        hi = x[i] + rb[i]
        for b in range(a + 1, ids.shape[0]):
            if lo[order[b]] > hi:
                break
            count = _ship_pair(i, ids[order[b]], x, y, rb, safety, hulls, tol, out, count, poses, built)
    return count


@_jit
def _ship_contacts(x, y, rb, safety, active, hulls, tol, out, count, poses, built, only=-1):
    """Every contact between two active ships, through a 2-D broad phase: a uniform grid whose cells are a little
    wider than the largest bounding circle's diameter, so that two bounding circles that meet lie in the same or
    neighbouring cells (3 x 3); occupied cells are found in the ships' sorted cell keys by pointers that only
    advance (below).  Each ship looks at the keys of its own and the eight neighbouring cells and keeps the pairs
    (i, j > i).  O(N log N) for any layout (the sort); sorting on x alone degrades to O(N^2) when ships share a lane
    across x (ships on parallel lanes at the same x: the benchmarks' fleets).  Non-finite positions (a state the world rejects before this point) and
    layouts too wide for the cell indices fall back to the sweep on x.  ``only`` >= 0: the pairs of ship ``only``
    alone (each tested as (lower, higher) index, as every broad phase does)."""
    n = x.shape[0]
    if only >= 0:
        if not active[only]:
            return count
        for j in range(n):
            if j != only and active[j]:
                count = _ship_pair(min(only, j), max(only, j), x, y, rb, safety, hulls, tol, out, count, poses,
                                   built)
        return count
    m = 0
    biggest = 0.0
    finite = True
    for i in range(n):
        if active[i]:
            m += 1
            biggest = max(biggest, rb[i])
            finite = finite and math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(rb[i])
    if m < 2:
        return count
    if finite and m <= _ALL_PAIRS_MAX:
        # A few ships: every pair, with no allocation, sort or search (the grid's arrays cost more than the pairs).
        # The grid and the sweep only leave out pairs whose bounding circles cannot meet, which _ship_pair rejects
        # too, so the same pairs are emitted (and sorted by the caller): the same contacts.
        for i in range(n):
            if not active[i]:
                continue
            for j in range(i + 1, n):
                if active[j]:
                    count = _ship_pair(i, j, x, y, rb, safety, hulls, tol, out, count, poses, built)
        return count
    ids = np.empty(m, dtype=np.int64)
    m = 0
    for i in range(n):
        if active[i]:
            ids[m] = i
            m += 1
    if not finite:
        return _ship_contacts_sweep(x, y, rb, safety, active, hulls, tol, out, count, ids, poses, built)
    x0, x1, y0, y1 = x[ids[0]], x[ids[0]], y[ids[0]], y[ids[0]]
    for a in range(m):
        x0 = min(x0, x[ids[a]])
        x1 = max(x1, x[ids[a]])
        y0 = min(y0, y[ids[a]])
        y1 = max(y1, y[ids[a]])
    # A reach |dx| <= rb_i + rb_j <= 2 max rb stays below one cell by a margin far above the rounding of the cell
    # index (relative 1e-16 of at most 2^26 cells).
    cell = max(2.0 * biggest * (1.0 + 1e-6), 1e-9)
    if (x1 - x0) / cell > _GRID_MAX_CELLS or (y1 - y0) / cell > _GRID_MAX_CELLS:
        return _ship_contacts_sweep(x, y, rb, safety, active, hulls, tol, out, count, ids, poses, built)
    stride = int((y1 - y0) / cell) + 3  # rows 1 .. ny + 1 are occupied; 0 and ny + 2 pad the 3 x 3 look-up
    keys = np.empty(m, dtype=np.int64)
    for a in range(m):
        keys[a] = int((x[ids[a]] - x0) / cell) * stride + int((y[ids[a]] - y0) / cell) + 1
    order = np.argsort(keys)
    sorted_keys = keys[order]
    # The ships in key order: the key range [base - 1, base + 1] of each neighbouring column (base = key + dcx
    # stride) only moves up from one ship to the next, so three pairs of pointers that only advance find the ranges
    # a binary search would (start: the first key >= base - 1, stop: the first key > base + 1) in O(N) in all,
    # instead of six searches per ship (measured: most of the broad phase at 1 000 ships).  The same pairs are
    # tested, in another order; the caller sorts the rows.
    start = np.zeros(3, dtype=np.int64)
    stop = np.zeros(3, dtype=np.int64)
    for q in range(m):
        a = order[q]
        i = ids[a]
        for d in range(3):
            base = sorted_keys[q] + (d - 1) * stride
            s = start[d]
            while s < m and sorted_keys[s] < base - 1:
                s += 1
            start[d] = s
            e = max(stop[d], s)
            while e < m and sorted_keys[e] <= base + 1:
                e += 1
            stop[d] = e
            for p in range(s, e):
                j = ids[order[p]]
                if j > i:
                    count = _ship_pair(i, j, x, y, rb, safety, hulls, tol, out, count, poses, built)
    return count


@_jit
def check_kernel(x, y, psi, length_in, beam_in, bow_fraction, safety_in, active_in, moving_xy, moving_r,
                 circles, pv, poff, pbox, lv, loff, lbox, bv, tol, out):
    """All contacts of one step; writes rows (ship, other, kind) into ``out``, sorted, and returns how many there
    are (which may exceed ``out``'s capacity: the caller then grows it and calls again).

    Broadcasting happens here rather than in numpy: numpy's small-array calls cost more than the whole check.
    ``length_in``, ``beam_in``, ``safety_in`` have one entry or one per ship; ``active_in`` none (all active) or one
    per ship; ``moving_r`` one entry or one per moving circle.  :func:`check_kernel_into` with scratch arrays of
    its own (:func:`check_scratch`).
    """
    per_ship, hulls, moving, flags = check_scratch(x.shape[0], moving_xy.shape[0])
    return check_kernel_into(x, y, psi, length_in, beam_in, bow_fraction, safety_in, active_in, moving_xy, moving_r,
                             circles, pv, poff, pbox, lv, loff, lbox, bv, tol, out, per_ship, hulls, moving, flags)


@_jit
def check_scratch(n, n_moving):
    """Scratch arrays for :func:`check_kernel_into` with room for ``n`` ships and ``n_moving`` moving circles:
    per-ship floats (5, n), outlines (5 n, 2), moving circles (n_moving, 3), per-ship flags (2, n)."""
    return (np.empty((5, n)), np.empty((5 * n, 2)), np.empty((n_moving, 3)), np.empty((2, n), dtype=np.bool_))


@_jit
def _broadcast_into(a, n, dst):
    """``dst[:n]`` = a per-ship (or per-circle) input given with n entries or one."""
    if a.shape[0] != n and a.shape[0] != 1:
        raise ValueError("per-ship inputs need one value or one per ship")
    for i in range(n):
        dst[i] = a[i] if a.shape[0] == n else a[0]


@_jit
def check_kernel_into(x, y, psi, length_in, beam_in, bow_fraction, safety_in, active_in, moving_xy, moving_r,
                      circles, pv, poff, pbox, lv, loff, lbox, bv, tol, out, per_ship, hulls, moving_buf, flags):
    """:func:`check_kernel` on the caller's scratch arrays (:func:`check_scratch`'s shapes, or larger): a caller
    that checks every step keeps them, instead of nine small allocations per call.  Every entry the check reads is
    written first in this call, so the scratch carries nothing from one call to the next."""
    return check_ship_into(-1, x, y, psi, length_in, beam_in, bow_fraction, safety_in, active_in, moving_xy,
                           moving_r, circles, pv, poff, pbox, lv, loff, lbox, bv, tol, out, per_ship, hulls,
                           moving_buf, flags)


@_jit_inline
def check_ship_into(only, x, y, psi, length_in, beam_in, bow_fraction, safety_in, active_in, moving_xy, moving_r,
                    circles, pv, poff, pbox, lv, loff, lbox, bv, tol, out, per_ship, hulls, moving_buf, flags):
    """:func:`check_kernel_into` (``only`` = -1), or with ``only`` >= 0 the contacts of ship ``only`` alone: the
    rows whose first column is ``only`` are exactly :func:`check_kernel_into`'s (its ship pairs, static shapes,
    moving circles, land and boundary), and the only other rows are their mirrors (other, ``only``) of ship pairs;
    no other ship's shapes are tested.  The batched env's kernel (:mod:`marinetraffic.envs.vector_kernel`) reads
    only its agent's rows: scripted ships touching each other or land change no observation, reward or ending
    there."""
    n = x.shape[0]
    if y.shape[0] != n or psi.shape[0] != n:
        raise ValueError("x_m, y_m and psi_rad need one entry per ship")
    nm = moving_xy.shape[0]
    if per_ship.shape[0] < 5 or per_ship.shape[1] < n or hulls.shape[0] < 5 * n or moving_buf.shape[0] < nm \
            or flags.shape[0] < 2 or flags.shape[1] < n:
        raise ValueError("check_kernel_into: scratch arrays too small")
    length = per_ship[0, :n]
    beam = per_ship[1, :n]
    safety = per_ship[2, :n]
    hr = per_ship[3, :n]
    rb = per_ship[4, :n]
    active = flags[0, :n]
    built = flags[1, :n]
    _broadcast_into(length_in, n, length)
    _broadcast_into(beam_in, n, beam)
    _broadcast_into(safety_in, n, safety)
    if active_in.shape[0] != 0:
        if active_in.shape[0] != n:
            raise ValueError("active needs one entry per ship")
        for i in range(n):
            active[i] = active_in[i]
    else:
        for i in range(n):
            active[i] = True
    moving = moving_buf[:nm]
    if nm > 0:
        _broadcast_into(moving_r, nm, moving[:, 2])
        for k in range(nm):
            moving[k, 0] = moving_xy[k, 0]
            moving[k, 1] = moving_xy[k, 1]
    # Outlines only where a narrow phase needs them (_outline); the circumradii need none.
    for i in range(n):
        built[i] = False
    poses = (x, y, psi, length, beam, bow_fraction)
    for i in range(n):
        hr[i] = _hull_radius(length[i], beam[i], bow_fraction)
        rb[i] = max(hr[i], safety[i])
    count = 0

    count = _ship_contacts(x, y, rb, safety, active, hulls, tol, out, count, poses, built, only)

    nc = circles.shape[0]
    npoly = poff.shape[0] - 1
    for i in range(n):
        if not active[i] or (only >= 0 and i != only):
            continue
        hs, he = 5 * i, 5 * i + 5
        # Static circles, then static polygons (numbered after the circles).
        for k in range(nc):
            if not _circle_within_reach(x[i], y[i], rb[i], circles[k, 0], circles[k, 1], circles[k, 2]):
                continue
            _outline(i, poses, hulls, built)
            if _hull_meets_circle(x[i], y[i], rb[i], safety[i], hulls, hs, he, circles[k, 0], circles[k, 1],
                                  circles[k, 2], tol):
                count = _emit(out, count, i, k, 1)
        for k in range(npoly):
            if x[i] + rb[i] < pbox[k, 0] or x[i] - rb[i] > pbox[k, 2] or \
                    y[i] + rb[i] < pbox[k, 1] or y[i] - rb[i] > pbox[k, 3]:
                continue
            _outline(i, poses, hulls, built)
            if _hull_meets_polygon(x[i], y[i], hr[i], safety[i], hulls, hs, he, pv, poff[k], poff[k + 1], tol):
                count = _emit(out, count, i, nc + k, 1)
        # Moving circles.
        for k in range(moving.shape[0]):
            if not _circle_within_reach(x[i], y[i], rb[i], moving[k, 0], moving[k, 1], moving[k, 2]):
                continue
            _outline(i, poses, hulls, built)
            if _hull_meets_circle(x[i], y[i], rb[i], safety[i], hulls, hs, he, moving[k, 0], moving[k, 1],
                                  moving[k, 2], tol):
                count = _emit(out, count, i, k, 2)
        # Land.
        for k in range(loff.shape[0] - 1):
            if x[i] + rb[i] < lbox[k, 0] or x[i] - rb[i] > lbox[k, 2] or \
                    y[i] + rb[i] < lbox[k, 1] or y[i] - rb[i] > lbox[k, 3]:
                continue
            _outline(i, poses, hulls, built)
            if _hull_meets_polygon(x[i], y[i], hr[i], safety[i], hulls, hs, he, lv, loff[k], loff[k + 1], tol):
                count = _emit(out, count, i, k, 3)
        # Boundary: a bounding circle well inside needs no exact test.
        nb = bv.shape[0]
        if nb > 0:
            if not (_in_ring(x[i], y[i], bv, 0, nb) and _ring_dist(x[i], y[i], bv, 0, nb) > hr[i] + tol):
                _outline(i, poses, hulls, built)
                if _leaves_region(hulls, hs, he, bv, 0, nb, tol):
                    count = _emit(out, count, i, -1, 4)
    if count <= out.shape[0]:
        _sort_rows(out, count)
    return count


@_jit
def _clearance_kernel(x, y, psi, length, beam, bow_fraction, active, moving, circles, pv, poff, lv, loff, bv,
                      ship, static, mov, land, bnd):
    """Hull-to-shape distances (m, 0 on contact) of every active ship; inactive rows and columns stay NaN."""
    n = x.shape[0]
    hulls = np.empty((5 * n, 2))
    hr = np.empty(n)
    _build_hulls(x, y, psi, length, beam, bow_fraction, hulls, hr)
    nc = circles.shape[0]
    for i in range(n):
        if not active[i]:
            continue
        hs, he = 5 * i, 5 * i + 5
        for j in range(i + 1, n):
            if active[j]:
                d = _poly_poly_dist(hulls, hs, he, hulls, 5 * j, 5 * j + 5, -1.0)
                ship[i, j] = d
                ship[j, i] = d
        for k in range(nc):
            static[i, k] = max(_point_region_dist(circles[k, 0], circles[k, 1], hulls, hs, he) - circles[k, 2], 0.0)
        for k in range(poff.shape[0] - 1):
            static[i, nc + k] = _poly_poly_dist(hulls, hs, he, pv, poff[k], poff[k + 1], -1.0)
        for k in range(moving.shape[0]):
            mov[i, k] = max(_point_region_dist(moving[k, 0], moving[k, 1], hulls, hs, he) - moving[k, 2], 0.0)
        for k in range(loff.shape[0] - 1):
            land[i, k] = _poly_poly_dist(hulls, hs, he, lv, loff[k], loff[k + 1], -1.0)
        nb = bv.shape[0]
        if nb > 0:
            if _leaves_region(hulls, hs, he, bv, 0, nb, CONTACT_TOL_M):
                bnd[i] = 0.0
            else:
                d = math.inf
                for k in range(hs, he):
                    d = min(d, _ring_dist(hulls[k, 0], hulls[k, 1], bv, 0, nb))
                # A boundary vertex may come closer to the hull than any hull vertex does to the boundary.
                j = nb - 1
                for k in range(nb):
                    m = he - 1
                    for q in range(hs, he):
                        d = min(d, _seg_seg_dist(bv[j, 0], bv[j, 1], bv[k, 0], bv[k, 1],
                                                 hulls[m, 0], hulls[m, 1], hulls[q, 0], hulls[q, 1]))
                        m = q
                    j = k
                bnd[i] = d


# ---- public API ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Contacts:
    """Contacts of one step as parallel arrays, sorted by (ship, kind, other).

    ``ship``: index of the ship; ``other``: index within its kind (see the module docstring; -1 for the boundary);
    ``kind``: one of the ``KIND_*`` codes, names in :data:`KIND_NAMES`.
    """

    rows: np.ndarray  # (K, 3) int64: ship, other, kind

    @property
    def ship(self) -> np.ndarray:
        return self.rows[:, 0]

    @property
    def other(self) -> np.ndarray:
        return self.rows[:, 1]

    @property
    def kind(self) -> np.ndarray:
        return self.rows[:, 2]

    def __len__(self) -> int:
        return int(self.rows.shape[0])

    def __iter__(self) -> Iterator[tuple[int, int, str]]:
        for i, j, k in zip(self.ship.tolist(), self.other.tolist(), self.kind.tolist()):
            yield i, j, KIND_NAMES[k]

    def of_ship(self, i: int) -> list[tuple[int, str]]:
        """(other, kind name) of every contact of ship ``i``."""
        sel = self.ship == i
        return [(j, KIND_NAMES[k]) for j, k in zip(self.other[sel].tolist(), self.kind[sel].tolist())]

    def collided(self, n_ships: int) -> np.ndarray:
        """(n_ships,) bool: the ship has at least one contact of any kind."""
        out = np.zeros(n_ships, dtype=bool)
        out[self.ship] = True
        return out


@dataclass(frozen=True)
class Clearance:
    """Hull-to-shape distances in metres, 0 on contact; NaN for inactive ships (and the diagonal of ``ship``).

    ``ship`` (N, N), ``static`` (N, S) in static numbering, ``moving`` (N, M), ``land`` (N, K); ``boundary`` (N,)
    is the distance from the hull to the boundary's edge while inside, 0 once any part is outside, inf without a
    boundary.
    """

    ship: np.ndarray
    static: np.ndarray
    moving: np.ndarray
    land: np.ndarray
    boundary: np.ndarray


def _circle_rows(circles) -> np.ndarray:
    rows = []
    for c in circles:
        if hasattr(c, "radius_m"):
            rows.append((c.x_m, c.y_m, c.radius_m))
        else:
            x, y, r = (float(v) for v in c)
            rows.append((x, y, r))
    out = np.array(rows, dtype=np.float64).reshape(-1, 3)
    if np.any(out[:, 2] < 0.0) or not np.all(np.isfinite(out)):
        raise ValueError("circle obstacles need finite centres and radii >= 0")
    return out


def _polygon_vertices(p) -> np.ndarray:
    v = np.asarray(getattr(p, "vertices_m", p), dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
        raise ValueError(f"a polygon needs at least 3 finite (x, y) vertices, got shape {v.shape}")
    if np.allclose(v[0], v[-1]):
        v = v[:-1]  # a closed ring repeats its first vertex; the kernels close rings themselves
    return v


def _pack_polygons(polygons) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    verts = [_polygon_vertices(p) for p in polygons]
    offsets = np.zeros(len(verts) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(v) for v in verts]) if verts else []
    stacked = np.concatenate(verts) if verts else np.zeros((0, 2))
    boxes = np.array([[v[:, 0].min(), v[:, 1].min(), v[:, 0].max(), v[:, 1].max()] for v in verts],
                     dtype=np.float64).reshape(-1, 4)
    return np.ascontiguousarray(stacked), offsets, boxes


def _ships(value, n, name) -> np.ndarray:
    """A per-ship float64 (n,) array.  Arrays of the right kind pass through untouched: numpy's small-array calls
    cost microseconds each here, a large share of one step's collision check."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (n,) and value.flags.c_contiguous:
        return value
    a = np.asarray(value, dtype=np.float64)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or shape ({n},), got {a.shape}")
    return np.ascontiguousarray(a)


_NO_MOVING = np.zeros((0, 3))
_NO_MOVING_XY = np.zeros((0, 2))
_ALL_ACTIVE = np.zeros(0, dtype=np.bool_)  # the kernel reads an empty mask as "every ship is active"
_NO_ROWS = np.zeros((0, 3), dtype=np.int64)
_NO_ROWS.setflags(write=False)


class CollisionWorld:
    """The static shapes of an episode, packed once; :meth:`check` then runs every decision step.

    ``circles``: CircleObstacle-like objects (``x_m``, ``y_m``, ``radius_m``) or (x, y, r) rows; ``polygons`` and
    ``land``: PolygonObstacle-like objects (``vertices_m``) or (K, 2) vertex arrays, simple polygons, convex or
    not; ``boundary``: one such polygon or None.  ``bow_fraction`` shapes every hull as
    :func:`marinetraffic.geometry.hull_outline` does.
    """

    def __init__(self, circles: Sequence = (), polygons: Sequence = (), land: Sequence = (), boundary=None, *,
                 bow_fraction: float = DEFAULT_BOW_FRACTION):
        self.circles = _circle_rows(circles)
        self.polygon_vertices, self.polygon_offsets, self.polygon_boxes = _pack_polygons(polygons)
        self.land_vertices, self.land_offsets, self.land_boxes = _pack_polygons(land)
        self.boundary = np.zeros((0, 2)) if boundary is None else np.ascontiguousarray(_polygon_vertices(boundary))
        self.bow_fraction = float(bow_fraction)
        self._out = np.empty((64, 3), dtype=np.int64)
        self._all_active: dict[int, np.ndarray] = {}
        self._scalars: dict[float, np.ndarray] = {}
        for a in (self.circles, self.polygon_vertices, self.polygon_boxes, self.land_vertices, self.land_boxes,
                  self.boundary):
            a.setflags(write=False)

    @classmethod
    def from_scenario(cls, instance, *, bow_fraction: float = DEFAULT_BOW_FRACTION) -> CollisionWorld:
        """The static shapes of a compiled :class:`marinetraffic.scenario.compiled.ScenarioInstance`."""
        return cls(instance.circles, instance.polygons, instance.land, instance.boundary, bow_fraction=bow_fraction)

    @property
    def n_static(self) -> int:
        """Number of static obstacles: circles first, then polygons."""
        return self.circles.shape[0] + self.polygon_offsets.shape[0] - 1

    @property
    def n_land(self) -> int:
        return self.land_offsets.shape[0] - 1

    def static_polygon_index(self, k: int) -> int:
        """Static index of the k-th static polygon (they are numbered after the circles)."""
        return self.circles.shape[0] + k

    def _inputs(self, x_m, y_m, psi_rad, length_m, beam_m, safety_radius_m, active, moving_xy_m, moving_radius_m):
        x = x_m if type(x_m) is np.ndarray and x_m.ndim == 1 else np.asarray(x_m, dtype=np.float64).reshape(-1)
        n = x.shape[0]
        x = _ships(x, n, "x_m")
        y = _ships(y_m, n, "y_m")
        psi = _ships(psi_rad, n, "psi_rad")
        length = _ships(length_m, n, "length_m")
        beam = _ships(beam_m, n, "beam_m")
        safety = _ships(safety_radius_m, n, "safety_radius_m")
        if active is None:
            act = self._all_active.get(n)
            if act is None:
                act = self._all_active[n] = np.ones(n, dtype=np.bool_)
        else:
            act = np.ascontiguousarray(active, dtype=np.bool_)
            if act.shape != (n,):
                raise ValueError(f"active must have shape ({n},)")
        if moving_xy_m is None:
            moving = _NO_MOVING
        else:
            mxy = np.asarray(moving_xy_m, dtype=np.float64).reshape(-1, 2)
            moving = np.empty((mxy.shape[0], 3))
            moving[:, :2] = mxy
            moving[:, 2] = _ships(0.0 if moving_radius_m is None else moving_radius_m, mxy.shape[0],
                                  "moving_radius_m")
        return x, y, psi, length, beam, safety, act, moving

    def check(self, x_m, y_m, psi_rad, length_m, beam_m, *, safety_radius_m=0.0, active=None, moving_xy_m=None,
              moving_radius_m=0.0) -> Contacts:
        """Every contact of the ships (arrays (N,): midship position, heading; length, beam: (N,) or scalars).

        ``safety_radius_m``: scalar or (N,); ``active``: (N,) bool, inactive ships take no part; ``moving_xy_m``
        (M, 2) and ``moving_radius_m`` (M,) or scalar: the circular moving obstacles at this step.  Arrays (column
        views of the world state included) go to the kernel as they are, so per-step arrays cost nothing extra.
        """
        args = (self._vec(x_m), self._vec(y_m), self._vec(psi_rad), self._vec(length_m), self._vec(beam_m),
                self.bow_fraction, self._vec(safety_radius_m),
                _ALL_ACTIVE if active is None else np.asarray(active, dtype=np.bool_).reshape(-1),
                _NO_MOVING_XY if moving_xy_m is None else np.asarray(moving_xy_m, dtype=np.float64).reshape(-1, 2),
                self._vec(0.0 if moving_radius_m is None else moving_radius_m), self.circles,
                self.polygon_vertices, self.polygon_offsets, self.polygon_boxes, self.land_vertices,
                self.land_offsets, self.land_boxes, self.boundary,
                CONTACT_TOL_M)
        count = check_kernel(*args, self._out)
        if count > self._out.shape[0]:
            self._out = np.empty((2 * count, 3), dtype=np.int64)
            count = check_kernel(*args, self._out)
        if count == 0:
            return Contacts(_NO_ROWS)
        # The kernel sorted the rows by (ship, kind, other).
        return Contacts(self._out[:count].copy())

    def _vec(self, value) -> np.ndarray:
        """1-D arrays pass through; scalars become cached one-element arrays (the kernel broadcasts them)."""
        if type(value) is np.ndarray and value.ndim == 1:
            return value
        if isinstance(value, (float, int)):
            a = self._scalars.get(value)
            if a is None:
                if len(self._scalars) > 256:
                    self._scalars.clear()
                a = self._scalars[value] = np.array([float(value)])
            return a
        return np.asarray(value, dtype=np.float64).reshape(-1)

    def clearance(self, x_m, y_m, psi_rad, length_m, beam_m, *, active=None, moving_xy_m=None,
                  moving_radius_m=0.0) -> Clearance:
        """Hull-to-shape distances of every ship (O(N^2) exact, no broad phase: for metrics, not every step)."""
        x, y, psi, length, beam, _, act, moving = self._inputs(
            x_m, y_m, psi_rad, length_m, beam_m, 0.0, active, moving_xy_m, moving_radius_m)
        n = x.shape[0]
        ship = np.full((n, n), np.nan)
        static = np.full((n, self.n_static), np.nan)
        mov = np.full((n, moving.shape[0]), np.nan)
        land = np.full((n, self.n_land), np.nan)
        bnd = np.full(n, np.inf if self.boundary.shape[0] == 0 else np.nan)
        _clearance_kernel(x, y, psi, length, beam, self.bow_fraction, act, moving, self.circles,
                          self.polygon_vertices, self.polygon_offsets, self.land_vertices, self.land_offsets,
                          self.boundary, ship, static, mov, land, bnd)
        bnd[~act] = np.nan
        return Clearance(ship=ship, static=static, moving=mov, land=land, boundary=bnd)


def hull_polygons(x_m, y_m, psi_rad, length_m, beam_m, *, bow_fraction: float = DEFAULT_BOW_FRACTION) -> np.ndarray:
    """(N, 5, 2) hull outlines, vectorised (the same vertices as :func:`marinetraffic.geometry.hull_outline`)."""
    x = np.ascontiguousarray(x_m, dtype=np.float64).reshape(-1)
    n = x.shape[0]
    hulls = np.empty((5 * n, 2))
    radius = np.empty(n)
    _build_hulls(x, _ships(y_m, n, "y_m"), _ships(psi_rad, n, "psi_rad"), _ships(length_m, n, "length_m"),
                 _ships(beam_m, n, "beam_m"), float(bow_fraction), hulls, radius)
    return hulls.reshape(n, 5, 2)


class ShapelyCollisionWorld:
    """The same contract as :class:`CollisionWorld`, in shapely 2 (prepared geometries and an STRtree).

    The reference implementation: the tests use it as the oracle, the benchmark as the comparison.
    """

    def __init__(self, circles: Sequence = (), polygons: Sequence = (), land: Sequence = (), boundary=None, *,
                 bow_fraction: float = DEFAULT_BOW_FRACTION):
        import shapely

        self._shapely = shapely
        self.bow_fraction = float(bow_fraction)
        rows = _circle_rows(circles)
        # Circles are tested exactly by centre-to-hull distance, not as buffered polygons.
        self._circle_rows = rows
        self._n_circles = len(rows)
        self._static_polys = [shapely.Polygon(_polygon_vertices(p)) for p in polygons]
        self._land = [shapely.Polygon(_polygon_vertices(p)) for p in land]
        self._static_tree = shapely.STRtree(self._static_polys) if self._static_polys else None
        self._land_tree = shapely.STRtree(self._land) if self._land else None
        for g in self._static_polys + self._land:
            shapely.prepare(g)
        self._boundary = None if boundary is None else shapely.Polygon(_polygon_vertices(boundary))
        if self._boundary is not None:
            shapely.prepare(self._boundary)

    def check(self, x_m, y_m, psi_rad, length_m, beam_m, *, safety_radius_m=0.0, active=None, moving_xy_m=None,
              moving_radius_m=0.0) -> Contacts:
        shp = self._shapely
        x = np.asarray(x_m, dtype=np.float64).reshape(-1)
        n = x.shape[0]
        safety = _ships(safety_radius_m, n, "safety_radius_m")
        act = np.ones(n, bool) if active is None else np.asarray(active, bool)
        hull_xy = hull_polygons(x, y_m, psi_rad, length_m, beam_m, bow_fraction=self.bow_fraction)
        centres = np.column_stack([x, _ships(y_m, n, "y_m")])
        idx = np.flatnonzero(act)
        hulls = shp.polygons(hull_xy[idx])
        points = shp.points(centres[idx])
        rows: list[tuple[int, int, int]] = []
        # Ships: STRtree over the hulls themselves.
        if len(idx) > 1:
            tree = shp.STRtree(hulls)
            a, b = tree.query(hulls, predicate="intersects")
            pairs = {(int(idx[p]), int(idx[q])) for p, q in zip(a, b) if p != q}
            if np.any(safety > 0):
                rel = centres[idx, None, :] - centres[None, idx, :]
                d = np.hypot(rel[..., 0], rel[..., 1])
                s = np.maximum(safety[idx, None], safety[None, idx])
                p, q = np.nonzero(d < s)
                pairs |= {(int(idx[u]), int(idx[v])) for u, v in zip(p, q) if u != v}
            rows += [(i, j, KIND_SHIP) for i, j in pairs]
        # Circles (static and moving): exact distances to the hull.
        moving = np.zeros((0, 3))
        if moving_xy_m is not None:
            mxy = np.asarray(moving_xy_m, dtype=np.float64).reshape(-1, 2)
            moving = np.column_stack([mxy, _ships(0.0 if moving_radius_m is None else moving_radius_m, len(mxy), "r")])
        for circles, kind in ((self._circle_rows, KIND_STATIC), (moving, KIND_MOVING)):
            if len(circles) and len(idx):
                cpts = shp.points(circles[:, :2])
                dist = shp.distance(hulls[:, None], cpts[None, :])
                rel = centres[idx, None, :] - circles[None, :, :2]
                cdist = np.hypot(rel[..., 0], rel[..., 1])
                hit = (dist <= circles[None, :, 2] + CONTACT_TOL_M) | (cdist - circles[None, :, 2] < safety[idx, None])
                p, q = np.nonzero(hit)
                rows += [(int(idx[u]), int(v), kind) for u, v in zip(p, q)]
        # Static polygons and land through their trees; safety discs as point distances.
        for tree, geoms, kind, offset in ((self._static_tree, self._static_polys, KIND_STATIC, self._n_circles),
                                          (self._land_tree, self._land, KIND_LAND, 0)):
            if tree is None or not len(idx):
                continue
            a, b = tree.query(hulls, predicate="intersects")
            hits = {(int(idx[u]), int(v) + offset) for u, v in zip(a, b)}
            if np.any(safety[idx] > 0):
                dist = shp.distance(points[:, None], np.array(geoms, dtype=object)[None, :])
                p, q = np.nonzero(dist < safety[idx, None])
                hits |= {(int(idx[u]), int(v) + offset) for u, v in zip(p, q)}
            rows += [(i, j, kind) for i, j in hits]
        if self._boundary is not None and len(idx):
            inside = shp.covers(self._boundary, hulls)
            rows += [(int(idx[u]), -1, KIND_BOUNDARY) for u in np.flatnonzero(~inside)]
        return Contacts(np.array(sorted(rows, key=lambda r: (r[0], r[2], r[1])), dtype=np.int64).reshape(-1, 3))
