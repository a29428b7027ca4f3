"""Ship tracks: the one form in which compliance (and the trajectory-log judge) sees ships, whatever produced them.

:class:`ShipTrack` is one ship on a time base shared by every track of one judgement: positions, velocities over
ground, headings, and a ``present`` mask (the ship is in the water at that sample).  :func:`from_record` builds
them from an :class:`~marinetraffic.evaluation.record.EpisodeRecord` (cached on the record); a trajectory log
(:mod:`.tracklog`) builds them from a CSV of any origin.

Record conventions.  A ship retired by the env (goal, collision, grounding) keeps its pose at the sample of the
step that retired it (where it touched, if it collided) and the world zeroes its velocity from that sample.  Its
track is *present* up to and including that sample, so that a contact is seen at 0 clearance, and its velocity
there is the one of the sample before (the motion with which it arrived; the zero the world writes is the
bookkeeping of a ship that has left).  :class:`RecordTrack` keeps the record's own indices for the record-based
metrics (:mod:`.clearance`, :mod:`.paper`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ShipTrack", "from_record", "RecordTrack", "record_tracks"]


@dataclass(frozen=True)
class ShipTrack:
    """One ship over the shared time base ``t_s`` (T,): x north, y east (m), heading clockwise from north."""

    name: str
    length_m: float
    speed_mps: float  # reference speed U (design speed; a foreign log: its median speed over ground)
    t_s: np.ndarray  # (T,)
    pos_m: np.ndarray  # (T, 2)
    vel_mps: np.ndarray  # (T, 2) velocity over ground
    heading_rad: np.ndarray  # (T,)
    present: np.ndarray  # (T,) bool
    beam_m: float | None = None
    is_circle: bool = False  # an abstract circular obstacle (the seed paper's), not judged by default

    def __post_init__(self):
        t = self.t_s.shape[0]
        if self.pos_m.shape != (t, 2) or self.vel_mps.shape != (t, 2):
            raise ValueError(f"track {self.name!r}: pos_m and vel_mps must be ({t}, 2)")
        if self.heading_rad.shape != (t,) or self.present.shape != (t,):
            raise ValueError(f"track {self.name!r}: heading_rad and present must be ({t},)")
        if not (self.length_m > 0.0 and self.speed_mps > 0.0):
            raise ValueError(f"track {self.name!r}: length_m and speed_mps must be positive")

    @property
    def moves(self) -> bool:
        """The ship moves at some sample while present (a stationary body is not a ship the rules speak of)."""
        v = self.vel_mps[self.present]
        return bool(v.size) and bool(np.nanmax(np.hypot(v[:, 0], v[:, 1])) > 0.0)


@dataclass(frozen=True)
class RecordTrack:
    """One vessel's samples from a record, with the record's indices.  ``pos_end``: samples [0, pos_end) carry
    its pose (a retired ship keeps its final pose at the sample it left); ``vel_end``: samples [0, vel_end) carry
    its velocity (the world zeroes it on retirement)."""

    index: int
    name: str
    length_m: float
    speed_mps: float
    is_circle: bool
    pos: np.ndarray
    vel: np.ndarray
    psi: np.ndarray
    pos_end: int
    vel_end: int

    @property
    def moves(self) -> bool:
        v = self.vel[:self.vel_end]
        return bool(v.size) and bool(np.nanmax(np.hypot(v[:, 0], v[:, 1])) > 0.0)


def record_tracks(record) -> list[RecordTrack]:
    """Every vessel's :class:`RecordTrack` (computed once per record)."""
    return record.cached("record_tracks", _record_tracks)


def _record_tracks(record) -> list[RecordTrack]:
    v = record.meta["vessels"]
    t1 = record.t_s.shape[0]
    circles = v.get("is_circle", [False] * len(v["names"]))
    out = []
    for i, name in enumerate(v["names"]):
        gone = np.flatnonzero(~record.active[:, i].astype(bool))
        first_gone = int(gone[0]) if gone.size else t1
        out.append(RecordTrack(index=i, name=name, length_m=float(v["length_m"][i]),
                               speed_mps=float(v["design_speed_mps"][i]), is_circle=bool(circles[i]),
                               pos=record.position_m[:, i], vel=record.velocity_mps[:, i],
                               psi=record.heading_rad[:, i], pos_end=min(first_gone + 1, t1), vel_end=first_gone))
    return out


def from_record(record) -> list[ShipTrack]:
    """The record's ships as :class:`ShipTrack` s (module docstring; computed once per record)."""
    return record.cached("ship_tracks", _from_record)


def _from_record(record) -> list[ShipTrack]:
    v = record.meta["vessels"]
    beams = v.get("beam_m")
    t = np.asarray(record.t_s, dtype=np.float64)
    out = []
    for tr in record_tracks(record):
        present = np.arange(t.shape[0]) < tr.pos_end
        vel = np.array(tr.vel, dtype=np.float64)
        if tr.vel_end < tr.pos_end and tr.vel_end > 0:
            vel[tr.vel_end] = vel[tr.vel_end - 1]  # the motion it arrived with at the sample it left
        beam = None if beams is None or tr.is_circle else float(beams[tr.index])
        # a circular body's length is its diameter (its extent for the clearance of tracks without outlines)
        length = 2.0 * float(v["size_m"][tr.index]) if tr.is_circle and "size_m" in v else tr.length_m
        out.append(ShipTrack(name=tr.name, length_m=length, speed_mps=tr.speed_mps, t_s=t,
                             pos_m=np.asarray(tr.pos, dtype=np.float64), vel_mps=vel,
                             heading_rad=np.asarray(tr.psi, dtype=np.float64), present=present, beam_m=beam,
                             is_circle=tr.is_circle))
    return out
