"""Routes and the rules that move a ship along them: the one home of waypoint switching.

A route is a padded array of waypoints (:class:`Routes`), row 0 the ship's start, and a route state per ship: the
current leg ``leg`` (index k of the leg p_k -> p_k+1) and ``finished`` (the destination has been reached).  The
world advances every ship's route state with one of two rules; observations, rewards, policies, metrics and the
renderer only read it.

``RULE_CIRCLE`` (the seed paper's, for agent ships)
    The leg switches when the ship is inside the waypoint radius of the leg's end (the paper's square test reaches
    every waypoint); the route is finished inside the success radius of the last waypoint.  Several legs may be
    skipped in one call.
``RULE_ALONG_TRACK`` (Fossen 2021 eq. 12.70 and the along-track form of MSS ``LOSchi.m``, for autopilot traffic)
    The leg switches when the along-track distance left, d_k - x_e, is below the switch radius, or inside the
    circle of that radius around the leg's end; the last waypoint counts as reached with the arrival radius.  The
    along-track test keeps a ship from circling back when it misses the circle.  (Inside the circle,
    d_k - x_e <= |p_k+1 - p| < R, so the circle test never fires alone on the current leg; it is kept because it
    states the intent and costs nothing.)

``RULE_PERPENDICULAR`` (agent ships of scenarios with ``termination: {waypoint_acceptance: along-track}``, the
default of scenario format 2)
    An intermediate waypoint is accepted when the ship passes its perpendicular (its along-track distance x_e on
    the leg reaches the leg's length d_k) or enters its circle (the waypoint radius); the route is finished, as in
    the paper's rule, only inside the success radius of the last waypoint.  A ship that misses a corner sails on
    along the next leg instead of being judged against a waypoint behind it; wandering (eq. 11) can then only hold
    on the last leg, against the destination: on an intermediate leg "past the waypoint" is exactly the
    perpendicular test, which has already switched the leg.

The rules are scalar numba functions (:func:`advance_circle`, :func:`advance_along_track`,
:func:`advance_perpendicular`) that the world's step kernel and the guidance kernel inline; :func:`advance` runs
any of them over arrays of ships.  :data:`ACCEPTANCE_RULES` names the rule of each scenario
``waypoint_acceptance``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numba
import numpy as np

from ..geometry import leg_errors_one, track_errors

_jit = numba.njit(cache=True, nogil=True)

RULE_CIRCLE = 0
"""The paper's rule: switch inside the waypoint radius, finish inside the success radius."""
RULE_ALONG_TRACK = 1
"""The autopilot rule: switch when the along-track distance left is below the radius, or inside it."""
RULE_PERPENDICULAR = 2
"""The agents' along-track acceptance: switch past the waypoint's perpendicular or inside its circle; finish inside
the success radius."""
ACCEPTANCE_RULES = {"paper": RULE_CIRCLE, "along-track": RULE_PERPENDICULAR}
"""The agents' rule of each ``termination.waypoint_acceptance``."""


@dataclass(frozen=True)
class Routes:
    """Padded waypoint arrays: ``waypoints_m`` (N, K, 2) x north / y east, ``count`` (N,) valid waypoints.

    Rows past ``count`` repeat the last valid waypoint, so that any gather stays finite.  A route needs at least two
    waypoints (one leg); a ship with fewer holds its heading and counts as finished.
    """

    waypoints_m: np.ndarray
    count: np.ndarray

    def __post_init__(self):
        wp = np.asarray(self.waypoints_m, dtype=float)
        count = np.asarray(self.count, dtype=np.int64)
        if wp.ndim != 3 or wp.shape[2] != 2:
            raise ValueError(f"waypoints_m must have shape (N, K, 2), got {wp.shape}")
        if count.shape != (wp.shape[0],):
            raise ValueError(f"count must have shape ({wp.shape[0]},), got {count.shape}")
        if count.size and (count.min() < 0 or count.max() > wp.shape[1]):
            raise ValueError("count must lie in [0, K]")
        object.__setattr__(self, "waypoints_m", wp)
        object.__setattr__(self, "count", count)

    @property
    def n(self) -> int:
        return self.waypoints_m.shape[0]

    @staticmethod
    def from_lists(routes_m: Sequence, starts_m=None) -> "Routes":
        """Pad a list of (K_i, 2) waypoint arrays.  ``starts_m`` (N, 2), if given, is prepended to every route
        (a ship's start position as the first waypoint, so that a one-waypoint route has a leg)."""
        arrays = [np.asarray(r, dtype=float).reshape(-1, 2) for r in routes_m]
        first = 0
        if starts_m is not None:
            starts = np.asarray(starts_m, dtype=float).reshape(-1, 2)
            if len(starts) != len(arrays):
                raise ValueError("starts_m needs one position per route")
            first = 1
        n = len(arrays)
        count = np.array([first + len(a) for a in arrays], dtype=np.int64)
        k = max(count.tolist() + [1])
        # Filled row by row (an env builds these at every reset: no per-route vstack).
        wp = np.zeros((n, k, 2))
        for i, a in enumerate(arrays):
            if first:
                wp[i, 0] = starts[i]
            wp[i, first:first + len(a)] = a
            if count[i]:
                wp[i, count[i]:] = wp[i, count[i] - 1]
        return Routes(wp, count)

    def leg(self, leg_index) -> tuple[np.ndarray, np.ndarray]:
        """Start and end points (N, 2) of leg ``leg_index`` (N,) of every route (clamped to the valid legs)."""
        idx = np.clip(np.asarray(leg_index, dtype=np.int64), 0, np.maximum(self.count - 2, 0))
        rows = np.arange(self.n)
        start = self.waypoints_m[rows, idx]
        end = self.waypoints_m[rows, np.minimum(idx + 1, np.maximum(self.count - 1, 0))]
        return start, end


@_jit
def leg_points(waypoints, count, i, leg):
    """Start and end (sx, sy, ex, ey) of leg ``leg`` of route ``i``, clamped to its valid legs
    (:meth:`Routes.leg`)."""
    last_leg = max(count[i] - 2, 0)
    k = min(max(leg, 0), last_leg)
    e = min(k + 1, max(count[i] - 1, 0))
    return waypoints[i, k, 0], waypoints[i, k, 1], waypoints[i, e, 0], waypoints[i, e, 1]


@_jit
def advance_along_track(waypoints, count, i, leg, finished, x, y, switch_radius, arrival_radius):
    """``RULE_ALONG_TRACK`` for route ``i`` at (x, y): the new (leg, finished) after as many switches as the
    position allows, intermediate waypoints with ``switch_radius``, the last one with ``arrival_radius``."""
    finished = finished or count[i] < 2
    last_leg = max(count[i] - 2, 0)
    for _ in range(max(waypoints.shape[1] - 1, 1)):
        if finished:
            break
        on_last = leg >= last_leg
        radius = arrival_radius if on_last else switch_radius
        sx, sy, ex, ey = leg_points(waypoints, count, i, leg)
        x_e, _, d_k = leg_errors_one(x, y, sx, sy, ex, ey)
        if not (d_k - x_e < radius or math.hypot(x - ex, y - ey) < radius):
            break
        if on_last:
            finished = True
        else:
            leg = leg + 1
    return leg, finished


@_jit
def advance_circle(waypoints, count, i, leg, finished, x, y, waypoint_radius, success_radius):
    """``RULE_CIRCLE`` for route ``i`` at (x, y): the new (leg, finished); intermediate waypoints switch inside
    ``waypoint_radius`` (several in one call if the ship is inside more than one), the last one finishes the route
    inside ``success_radius``."""
    finished = finished or count[i] < 2
    last_leg = max(count[i] - 2, 0)
    while not finished:
        end = min(leg + 1, count[i] - 1)
        on_last = leg >= last_leg
        radius = success_radius if on_last else waypoint_radius
        if math.hypot(x - waypoints[i, end, 0], y - waypoints[i, end, 1]) > radius:
            break
        if on_last:
            finished = True
        else:
            leg = leg + 1
    return leg, finished


@_jit
def advance_perpendicular(waypoints, count, i, leg, finished, x, y, waypoint_radius, success_radius):
    """``RULE_PERPENDICULAR`` for route ``i`` at (x, y): the new (leg, finished); an intermediate waypoint is passed
    once the ship is abreast of it or beyond (x_e >= d_k on the leg) or inside ``waypoint_radius`` of it (several
    in one call if the position allows), the last one finishes the route inside ``success_radius`` only."""
    finished = finished or count[i] < 2
    last_leg = max(count[i] - 2, 0)
    while not finished:
        sx, sy, ex, ey = leg_points(waypoints, count, i, leg)
        if leg >= last_leg:
            if math.hypot(x - ex, y - ey) <= success_radius:
                finished = True
            break
        x_e, _, d_k = leg_errors_one(x, y, sx, sy, ex, ey)
        if x_e < d_k and math.hypot(x - ex, y - ey) > waypoint_radius:
            break
        leg = leg + 1
    return leg, finished


@_jit
def advance_one(rule, waypoints, count, i, leg, finished, x, y, switch_radius, arrival_radius):
    """Any rule for route ``i`` (``rule`` = ``RULE_CIRCLE``, ``RULE_ALONG_TRACK`` or ``RULE_PERPENDICULAR``)."""
    if rule == RULE_CIRCLE:
        return advance_circle(waypoints, count, i, leg, finished, x, y, switch_radius, arrival_radius)
    if rule == RULE_PERPENDICULAR:
        return advance_perpendicular(waypoints, count, i, leg, finished, x, y, switch_radius, arrival_radius)
    return advance_along_track(waypoints, count, i, leg, finished, x, y, switch_radius, arrival_radius)


@_jit
def _advance_kernel(rule, waypoints, count, leg, finished, x, y, switch_radius, arrival_radius, leg_out,
                    finished_out):
    for i in range(x.shape[0]):
        leg_out[i], finished_out[i] = advance_one(rule[i], waypoints, count, i, leg[i], finished[i], x[i], y[i],
                                                  switch_radius[i], arrival_radius[i])


def _column(a, n: int, dtype) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=dtype), (n,)))


def advance(rule, routes: Routes, leg, finished, x_m, y_m, switch_radius_m, arrival_radius_m
            ) -> tuple[np.ndarray, np.ndarray]:
    """The new (leg, finished) of every route after as many switches as the positions allow; ``rule``,
    the radii, ``leg``, ``finished`` and the positions are scalars or (N,) arrays."""
    n = routes.n
    leg_out = np.empty(n, dtype=np.int64)
    finished_out = np.empty(n, dtype=bool)
    _advance_kernel(_column(rule, n, np.int64), routes.waypoints_m, routes.count, _column(leg, n, np.int64),
                    _column(finished, n, np.bool_), _column(x_m, n, np.float64), _column(y_m, n, np.float64),
                    _column(switch_radius_m, n, np.float64), _column(arrival_radius_m, n, np.float64), leg_out,
                    finished_out)
    return leg_out, finished_out


def current_leg(routes: Routes, leg) -> tuple[np.ndarray, np.ndarray]:
    """Start and end (N, 2) of every route's current leg (a reader: nothing advances)."""
    return routes.leg(leg)


def cross_track(routes: Routes, leg, x_m, y_m) -> np.ndarray:
    """Cross-track error y_e (m, + to starboard) of every ship from its current leg
    (:func:`marinetraffic.geometry.track_errors`)."""
    start, end = routes.leg(leg)
    return track_errors(start, end, x_m, y_m)[1]
