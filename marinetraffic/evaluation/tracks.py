"""Ship tracks on one shared time base: what a COLREG judgement reads, whatever produced the trajectories.

Placeholder of helper "judge" so that the trajectory-log reader runs before helper "verdicts" lands the owner of
this module (same path, same fields as in the shared interfaces); at merge the owner's version is kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ShipTrack:
    name: str
    length_m: float
    speed_mps: float          # reference speed U (design speed; a foreign log: its median speed over ground)
    t_s: np.ndarray           # (T,) time base shared by every track of one judgement
    pos_m: np.ndarray         # (T, 2) x north, y east (m)
    vel_mps: np.ndarray       # (T, 2) velocity over ground
    heading_rad: np.ndarray   # (T,) clockwise from north
    present: np.ndarray       # (T,) bool: the ship is in the water at that sample
    beam_m: float | None = None
    is_circle: bool = False   # an abstract circular obstacle (the paper's), not judged by default
