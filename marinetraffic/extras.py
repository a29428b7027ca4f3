"""Optional dependencies: every import of a package that comes with an extra goes through :func:`require`, so that
a plain ``pip install marinetraffic`` says in one line which extra to install instead of a ModuleNotFoundError.

>>> torch = require("torch", "the DQN baseline")       # doctest: +SKIP
MissingExtra: the DQN baseline needs torch, which is not installed: pip install 'marinetraffic[rl]'
"""

from __future__ import annotations

import importlib
from types import ModuleType

EXTRAS = {
    "torch": "rl",
    "tensorboard": "tensorboard",
    "stable_baselines3": "sb3",
    "imageio_ffmpeg": "video",
    "ray": "ray",
    "highway_env": "bench",
    "mpe2": "bench",
}
"""Top-level module -> the extra of pyproject.toml that installs it."""


class MissingExtra(ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


def install_hint(module: str) -> str:
    top = module.split(".")[0]
    extra = EXTRAS.get(top)
    return f"pip install 'marinetraffic[{extra}]'" if extra else f"pip install {top}"


def require(module: str, purpose: str) -> ModuleType:
    """Import ``module`` (it may be dotted: ``torch.utils.tensorboard``) or raise :class:`MissingExtra` saying that
    ``purpose`` needs it and how to install it.  A module missing *inside* an installed package is not ours to
    explain and propagates unchanged."""
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        missing = (exc.name or "").split(".")[0]
        if missing != module.split(".")[0] and missing not in EXTRAS:
            raise
        raise MissingExtra(f"{purpose} needs {missing}, which is not installed: {install_hint(missing)}") from None
