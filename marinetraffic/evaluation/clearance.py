"""Hull clearance over an episode: the one measurement behind the metrics' ``min_clearance_L`` (and its per-body
split) and the paper table's minimum clearance.

At every sample, the distance between each hull ship's outline (to scale, as the collision check sees it) and every
other body: the other hulls, the circular ships and the static obstacles (land among the polygons), 0 on contact
(:meth:`marinetraffic.sim.collision.CollisionWorld.clearance`).  A ship takes part in the samples that carry its
pose (:attr:`.tracks.RecordTrack.pos_end`): while it is in the water, and at the sample of the step that retired it
(where it touched, if it collided).  The area boundary is not part of it (the episode record does not keep it).
Bodies are named as the env names them (:attr:`.record.EpisodeRecord.static_names`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..sim import collision
from .tracks import record_tracks as tracks
from .record import EpisodeRecord

__all__ = ["PassingBands", "DEFAULT_BANDS", "BAND_NAMES", "Clearances", "clearances", "Clearance", "min_clearance"]

BANDS_VERSION = "1"
BAND_NAMES = ("safe", "acceptable", "close", "near-miss", "collision")
"""The passing-distance bands from widest to none (:meth:`PassingBands.band`)."""


@dataclass(frozen=True)
class PassingBands:
    """Graded passing distances (COLREG Rule 8(d), "pass at a safe distance"), in own ship lengths L of hull
    clearance, the one definition that compliance (Rule 8(d)), the metrics (near misses) and the score (clearance
    credit) all grade with, for ships, static bodies and land alike.

    Version "1" (the reasons and sources are in ``docs/scoring.md``): ``preferred_L`` 4 (920 m, half a nautical mile
    for KCS: the passing distance masters of large ships aim for in open water), ``minimum_L`` 2 (a quarter of a
    mile: the least a mariner accepts outside harbour limits), ``near_miss_L`` 1 (230 m, an eighth of a mile:
    a close-quarters situation that masters report).  A clearance of 0 is contact.
    """

    version: str = BANDS_VERSION
    preferred_L: float = 4.0
    minimum_L: float = 2.0
    near_miss_L: float = 1.0

    def __post_init__(self):
        if not 0.0 < self.near_miss_L < self.minimum_L < self.preferred_L:
            raise ValueError("need 0 < near_miss_L < minimum_L < preferred_L")

    def band(self, clearance_L: float) -> str:
        """The band of a hull clearance (L): ``safe`` (>= preferred), ``acceptable`` (>= minimum), ``close``
        (>= near miss), ``near-miss`` (> 0) or ``collision`` (0: contact)."""
        if clearance_L >= self.preferred_L:
            return "safe"
        if clearance_L >= self.minimum_L:
            return "acceptable"
        if clearance_L >= self.near_miss_L:
            return "close"
        return "near-miss" if clearance_L > 0.0 else "collision"

    def as_dict(self) -> dict:
        return {"version": self.version, "preferred_L": self.preferred_L, "minimum_L": self.minimum_L,
                "near_miss_L": self.near_miss_L}


DEFAULT_BANDS = PassingBands()


@dataclass(frozen=True)
class Clearances:
    """Hull clearance of every hull ship to every body at every sample: ``dist_m`` (T+1, N, N + S), NaN where
    either is out of the water (and in the rows of circular ships); bodies are the N vessels then the S static
    obstacles, named in ``names``."""

    names: list[str]
    dist_m: np.ndarray


def clearances(record: EpisodeRecord) -> Clearances:
    """The :class:`Clearances` of ``record`` (computed once per record, then kept with it)."""
    return record.cached("clearance", _clearances)


def _clearances(record: EpisodeRecord) -> Clearances:
    tr = tracks(record)
    v = record.meta["vessels"]
    n = len(tr)
    is_circle = np.array([t.is_circle for t in tr], dtype=bool)
    hulls = np.flatnonzero(~is_circle)
    circ = np.flatnonzero(is_circle)
    length = np.array(v["length_m"], dtype=np.float64)[hulls]
    beam = np.array(v["beam_m"], dtype=np.float64)[hulls]
    radius = np.array(v["size_m"], dtype=np.float64)[circ]
    world = collision.CollisionWorld(record.circles, record.polygons)
    s = world.n_static
    t1 = record.t_s.shape[0]
    pos_end = np.array([t.pos_end for t in tr])
    dist = np.full((t1, n, n + s), np.nan)
    for k in range(t1):
        valid = k < pos_end
        act_h = valid[hulls]
        if not act_h.any():
            continue
        live_c = circ[valid[circ]]
        c = world.clearance(record.position_m[k, hulls, 0], record.position_m[k, hulls, 1],
                            record.heading_rad[k, hulls], length, beam, active=act_h,
                            moving_xy_m=record.position_m[k, live_c], moving_radius_m=radius[valid[circ]])
        block = dist[k]
        block[np.ix_(hulls, hulls)] = c.ship
        if live_c.size:
            block[np.ix_(hulls, live_c)] = c.moving
        if s:
            block[hulls, n:] = c.static
    return Clearances(names=list(v["names"]) + record.static_names, dist_m=dist)


@dataclass(frozen=True)
class Clearance:
    """The closest approach of one ship: distance (m) from its hull to the nearest body, that body's name, and
    the sample at which it happened.  ``distance_m`` is inf (body None) when there is nothing else."""

    distance_m: float
    body: str | None
    sample: int | None


def min_clearance(record: EpisodeRecord, agent: str | None = None) -> Clearance:
    """The minimum hull clearance of ``agent`` (default: the first agent) over its samples; the earliest sample
    and then the first body (vessels in record order, then static bodies) on a tie."""
    agent = record.agents[0] if agent is None else agent
    i = record.vessel_index(agent)
    c = clearances(record)
    d = c.dist_m[:tracks(record)[i].pos_end, i, :].copy()
    d[:, i] = np.nan
    d[~np.isfinite(d)] = math.inf
    if d.size == 0 or not np.isfinite(d).any():
        return Clearance(math.inf, None, None)
    t, b = np.unravel_index(int(np.argmin(d)), d.shape)
    return Clearance(float(d[t, b]), c.names[b], int(t))
