"""Training curves: the PNG every trainer writes beside its checkpoints (``OUT/training.png``).

One figure helper for every trainer (the DQN of the seed paper, the RLlib example, any trainer registered later), so
that their curves look alike: one panel per quantity, each against the same x axis (episodes or iterations), raw
values faint and a trailing mean over ``window`` points on top (the seed paper's Figs. 3-4 average over 100
episodes).  A panel may carry a second quantity on a right-hand axis (the success rate beside the return).

matplotlib is imported inside the function and only through ``matplotlib.figure.Figure`` (no pyplot, so no global
figure state and no GUI backend: safe in a Ray worker or on a headless machine); the file is written atomically.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..files import atomic_path


@dataclass(frozen=True)
class Curve:
    """One quantity against the figure's x values; ``log`` draws it on a log axis (a loss)."""

    label: str
    values: Sequence[float]
    colour: str = "tab:blue"
    log: bool = False


@dataclass(frozen=True)
class Panel:
    """One axes: a curve, and optionally a second one on a right-hand axis with its own scale (``twin_limits``)."""

    curve: Curve
    twin: Curve | None = None
    twin_limits: tuple[float, float] | None = None


def moving_average(values, window: int) -> np.ndarray:
    """Trailing mean over up to ``window`` finite values (fewer at the start), NaN where none is finite."""
    x = np.asarray(values, dtype=float)
    ok = np.isfinite(x)
    cs = np.concatenate([[0.0], np.cumsum(np.where(ok, x, 0.0))])
    cn = np.concatenate([[0], np.cumsum(ok)])
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - int(window), 0)
    n = cn[idx] - cn[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, (cs[idx] - cs[lo]) / np.maximum(n, 1), np.nan)


def _draw(ax, x: np.ndarray, curve: Curve, window: int, *, faint: bool) -> None:
    y = np.asarray(curve.values, dtype=float)
    if len(y) != len(x):
        raise ValueError(f"curve {curve.label!r} has {len(y)} values for {len(x)} x values")
    if curve.log:
        # A log axis cannot show zero or negative values; they are left out rather than clipped to a made-up floor.
        y = np.where(y > 0, y, np.nan)
        ax.set_yscale("log")
    if faint and window > 1:
        ax.plot(x, y, color=curve.colour, lw=0.6, alpha=0.25)
    ax.plot(x, moving_average(y, window) if window > 1 else y, color=curve.colour, lw=1.3)
    ax.set_ylabel(curve.label + (f" (mean of {window})" if window > 1 else ""), color=curve.colour)


def training_curves(x, panels: Sequence[Panel], path, *, title: str, xlabel: str, window: int = 1) -> Path:
    """Write the panels side by side to ``path`` (a ``.png``) and return it.

    ``x`` are the points' positions (episode or iteration numbers), one per value of every curve.  ``window`` > 1
    draws the raw values faint and their trailing mean (over up to ``window`` finite values) on top."""
    from matplotlib.figure import Figure

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"a training curve is written as .png, not {path.name!r}")
    if not panels:
        raise ValueError("training_curves needs at least one panel")
    x = np.asarray(x, dtype=float)
    fig = Figure(figsize=(5.0 * len(panels), 3.6), layout="constrained")  # makes room for right-hand axes too
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, panel in zip(axes, panels):
        _draw(ax, x, panel.curve, window, faint=True)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        if panel.twin is not None:
            right = ax.twinx()
            _draw(right, x, panel.twin, window, faint=False)
            if panel.twin_limits is not None:
                right.set_ylim(*panel.twin_limits)
    fig.suptitle(title)
    with atomic_path(path) as tmp:  # same suffix, so savefig picks the format
        fig.savefig(tmp, dpi=110)
    return path
