"""Placing small text labels beside points so that they do not cover each other or the points.

Where two wakes cross, their time labels used to land on top of each other.  :func:`place` chooses, label by label
in the order given (the most important first), the first of a few positions around its point whose box overlaps no
box placed before it and no other point; a label with no free position is left out (its point stays drawn, and the
reader still has the neighbouring labels).  Greedy, deterministic, and in display pixels, so it is independent of
the data's units; O(n^2) in the labels, which is fine for the few dozen a chart carries.
"""

from __future__ import annotations

import numpy as np

# Offsets of the label's anchor from its point, in units of the label's own box (dx in widths, dy in heights),
# tried in order: upper left first (where the charts always put them), then the other corners and sides, then a
# ring one label further out (parallel wakes close together leave no room right beside the dots).
CANDIDATES = ((-1.0, 0.0), (0.0, 0.0), (-1.0, -1.0), (0.0, -1.0), (-0.5, 0.3), (-0.5, -1.3),
              (-0.5, 1.2), (-0.5, -2.2), (-1.4, 0.9), (0.4, 0.9), (-1.4, -1.9), (0.4, -1.9))
CHAR_WIDTH_EM = 0.6  # a digit in the charts' sans-serif font, as a fraction of the font size
POINT_RADIUS_PX = 3.0
GAP_PX = 2.0  # between a label and its own dot


def text_box_px(text: str, fontsize_pt: float, dpi: float) -> tuple[float, float]:
    """An estimate of a one-line label's (width, height) in pixels: digits and points are about 0.6 em wide."""
    em = fontsize_pt * dpi / 72.0
    return CHAR_WIDTH_EM * em * len(text), 1.2 * em


def _overlaps(box, boxes: np.ndarray) -> bool:
    if len(boxes) == 0:
        return False
    x0, y0, x1, y1 = box
    return bool(np.any((boxes[:, 0] < x1) & (boxes[:, 2] > x0) & (boxes[:, 1] < y1) & (boxes[:, 3] > y0)))


def place(points_px: np.ndarray, sizes_px: np.ndarray, obstacles_px: np.ndarray | None = None) -> list:
    """For each point ``i`` (pixels, (n, 2)) and its label size ``sizes_px[i]`` (width, height), the lower-left
    corner of its label box in pixels, or None where every candidate position is taken.

    A box is free when it overlaps no box placed earlier, no disc of :data:`POINT_RADIUS_PX` around another point
    or obstacle (``obstacles_px``, (m, 2): dots of other wakes), and keeps :data:`GAP_PX` from its own point.
    """
    points = np.asarray(points_px, dtype=float).reshape(-1, 2)
    sizes = np.asarray(sizes_px, dtype=float).reshape(-1, 2)
    others = points if obstacles_px is None else np.vstack([points, np.asarray(obstacles_px, float).reshape(-1, 2)])
    r = POINT_RADIUS_PX
    dots = np.column_stack([others - r, others + r])  # every point's disc as a box
    placed: list = []
    taken = np.empty((0, 4))
    for (px, py), (w, h) in zip(points, sizes):
        own = (others[:, 0] == px) & (others[:, 1] == py)  # its own dot (listed once, or again as an obstacle)
        blockers = np.vstack([taken, dots[~own]])
        corner = None
        for dx, dy in CANDIDATES:
            x0 = px + dx * w + (GAP_PX if dx >= 0 else -GAP_PX)
            y0 = py + dy * h + (GAP_PX if dy >= 0 else -GAP_PX)
            box = (x0, y0, x0 + w, y0 + h)
            if not _overlaps(box, blockers):
                corner = (x0, y0)
                taken = np.vstack([taken, box])
                break
        placed.append(corner)
    return placed


__all__ = ["place", "text_box_px", "CANDIDATES"]
