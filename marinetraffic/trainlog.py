"""What every trainer logs besides its own CSV and checkpoints: TensorBoard scalars and the training-curve PNG.

The convention (``marinetraffic train NAME --help`` shows it for each registered trainer):

* ``--tensorboard`` writes TensorBoard event files to ``OUT/tensorboard`` (:data:`TENSORBOARD_DIR`), ``--tensorboard
  DIR`` to ``DIR``; view them with ``tensorboard --logdir DIR``.  They are written by
  ``torch.utils.tensorboard.SummaryWriter``, which needs the ``tensorboard`` package (the ``tensorboard`` extra,
  ``pip install 'marinetraffic[tensorboard]'``); without it the option fails at once, before training, in one line
  naming the extra.
* ``OUT/training.png`` (:data:`CURVE_NAME`) is always written at the end of a run, by
  :func:`marinetraffic.viz.training_curves.training_curves` (matplotlib is a core dependency).

:func:`add_tensorboard_option` adds the option to a trainer's parser, :func:`tensorboard_dir` resolves it against the
run's output folder and :class:`TensorBoardLog` writes the scalars.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import Mapping

from .extras import require

TENSORBOARD_DIR = "tensorboard"
"""Where ``--tensorboard`` without a folder writes, inside the run's output folder."""
CURVE_NAME = "training.png"
"""The training-curve PNG every trainer writes in its output folder."""
_IN_OUT = "OUT/" + TENSORBOARD_DIR  # the option's value when no folder is given


def add_tensorboard_option(parser: argparse.ArgumentParser) -> None:
    """``--tensorboard [DIR]``: TensorBoard logs to DIR, or to OUT/tensorboard when no folder is given."""
    parser.add_argument("--tensorboard", nargs="?", const=_IN_OUT, default=None, metavar="DIR",
                        help=f"also write TensorBoard logs, to DIR or (no DIR) to {_IN_OUT}; needs the tensorboard "
                             "extra: pip install 'marinetraffic[tensorboard]'")


def tensorboard_dir(option: str | None, out: str | os.PathLike) -> Path | None:
    """The folder that ``--tensorboard`` (its parsed value ``option``) names for a run writing to ``out``."""
    if option is None:
        return None
    return Path(out) / TENSORBOARD_DIR if option == _IN_OUT else Path(option)


def tensorboard_argv(option: str | None) -> list[str]:
    """The command-line words that give ``option`` again (for a printed resume command)."""
    if option is None:
        return []
    return ["--tensorboard"] if option == _IN_OUT else ["--tensorboard", str(option)]


def require_tensorboard():
    """The ``SummaryWriter`` class, or :class:`marinetraffic.extras.MissingExtra` naming the extra to install.

    torch's writer imports the ``tensorboard`` package lazily (only when a writer is made), so the package is checked
    first: otherwise a missing tensorboard would surface as an ImportError from inside torch, mid-run."""
    require("torch", "TensorBoard logging (--tensorboard)")
    require("tensorboard", "TensorBoard logging (--tensorboard)")
    return require("torch.utils.tensorboard", "TensorBoard logging (--tensorboard)").SummaryWriter


class TensorBoardLog:
    """Scalars of a training run in TensorBoard event files under ``logdir``.

    ``purge_step``: on a resumed run, TensorBoard hides the events a previous, interrupted run wrote at or after this
    step (they are written again), so that the curves do not double back."""

    def __init__(self, logdir: str | os.PathLike, *, purge_step: int | None = None):
        writer = require_tensorboard()
        self.logdir = Path(logdir)
        self.logdir.mkdir(parents=True, exist_ok=True)
        self._writer = writer(str(self.logdir), purge_step=purge_step or None)

    def scalars(self, step: int, values: Mapping[str, float]) -> None:
        """One point of each named scalar at ``step``; NaN and infinite values (a loss before the first gradient
        step) are left out, not drawn as gaps or spikes."""
        for name, value in values.items():
            value = float(value)
            if math.isfinite(value):
                self._writer.add_scalar(name, value, int(step))

    def flush(self) -> None:
        self._writer.flush()

    def close(self) -> None:
        self._writer.close()

    def __enter__(self) -> "TensorBoardLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
