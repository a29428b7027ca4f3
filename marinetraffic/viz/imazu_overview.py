"""The Imazu overview: one small panel per Imazu case (22), each an episode record drawn in ship lengths.

Each panel shows the agent's track, the other ships' tracks (dotted) with their hulls' positions at the agent's
closest approach, the agent's destination and the track's ending marker, and a title with the case, the ending and
the minimum hull clearance.  Used by ``docs/figures.py`` (``imazu_sbmpc.png``).  matplotlib is imported lazily;
the file is written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ..evaluation.clearance import min_clearance
from ..evaluation.record import EpisodeRecord
from ..files import atomic_write_bytes
from .colours import AGENT_TRACK_COLOUR, OTHER_SHIP_COLOUR
from .paper_figures import END_STYLE, _png_bytes

__all__ = ["imazu_overview"]


def _panel(ax, case: int, record: EpisodeRecord) -> None:
    agent = record.agents[0]
    i = record.vessel_index(agent)
    length = record.meta["vessels"]["length_m"][i]
    pos = record.position_m / length
    active = record.active
    clear = min_clearance(record, agent)
    closest = clear.sample if clear.sample is not None else pos.shape[0] - 1
    for j in range(pos.shape[1]):
        if j == i:
            continue
        live = active[:, j]
        ax.plot(pos[live, j, 1], pos[live, j, 0], ":", color=OTHER_SHIP_COLOUR, lw=0.9)
        if live[closest]:
            ax.plot(pos[closest, j, 1], pos[closest, j, 0], "o", color=OTHER_SHIP_COLOUR, ms=2.5)
    live = active[:, i]
    ax.plot(pos[live, i, 1], pos[live, i, 0], "-", color=AGENT_TRACK_COLOUR, lw=1.3)
    ax.plot(pos[closest, i, 1], pos[closest, i, 0], "o", color=AGENT_TRACK_COLOUR, ms=2.5)
    goal = record.route(agent)[-1] / length
    ax.plot(goal[1], goal[0], "x", color="black", ms=4)
    end = record.ending(agent)["end"]
    marker, colour, _ = END_STYLE.get(end, ("o", "black", end))
    last = int(np.flatnonzero(live)[-1]) if live.any() else 0
    ax.plot(pos[last, i, 1], pos[last, i, 0], marker, color=colour, ms=5)
    ax.set_aspect("equal")
    ax.set_xlim(-60, 60)
    ax.set_ylim(-60, 60)
    ax.tick_params(labelsize=5)
    shown = "-" if not math.isfinite(clear.distance_m) else f"{clear.distance_m / length:.1f} L"
    ax.set_title(f"case {case}: {END_STYLE.get(end, (0, 0, end))[2]}, {shown}", fontsize=6.5)


def imazu_overview(records: Sequence[tuple[int, EpisodeRecord]], path: str | Path, *, title: str,
                   dpi: int = 110) -> Path:
    """Write the panels of ``records`` ((case, record) pairs, six per row) as a PNG, atomically."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(records)
    cols = min(6, max(n, 1))
    rows = max(1, math.ceil(n / cols))
    figure = Figure(figsize=(2.1 * cols, 2.25 * rows + 0.5), dpi=dpi)
    FigureCanvasAgg(figure)
    for k, (case, record) in enumerate(records):
        _panel(figure.add_subplot(rows, cols, k + 1), case, record)
    figure.suptitle(title, fontsize=9)
    figure.subplots_adjust(left=0.04, right=0.99, bottom=0.04, top=1.0 - 0.45 / (2.25 * rows + 0.5),
                           wspace=0.25, hspace=0.4)
    return atomic_write_bytes(Path(path), _png_bytes(figure, dpi))
