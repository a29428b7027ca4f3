"""Where results come from: the git commit of the source checkout the package runs from."""

from __future__ import annotations

import subprocess
from pathlib import Path

_CHECKOUT = Path(__file__).resolve().parents[1]

OUTPUT_FOLDERS = ("leaderboard/results",)
"""Folders of generated outputs: rewriting them does not make the code that produced them dirty."""


def inside_checkout(path) -> bool:
    """Whether ``path`` (resolved, symlinks followed) lies in the git checkout the package runs from (False for a
    wheel install, which has no checkout).  Held-out records must not: they would enter the repository."""
    if not (_CHECKOUT / ".git").exists():
        return False
    resolved = Path(path).resolve()
    return resolved == _CHECKOUT or _CHECKOUT in resolved.parents


def git_commit() -> tuple[str | None, bool | None]:
    """(commit, dirty) of the source checkout the package runs from, or (None, None) outside a git checkout (a
    wheel install) or when git is missing.  ``dirty`` ignores untracked files and :data:`OUTPUT_FOLDERS`."""
    if not (_CHECKOUT / ".git").exists():
        return None, None
    try:
        commit = subprocess.run(["git", "-C", str(_CHECKOUT), "rev-parse", "HEAD"], capture_output=True, text=True,
                                timeout=10, check=True).stdout.strip()
        status = subprocess.run(["git", "-C", str(_CHECKOUT), "status", "--porcelain", "--untracked-files=no", "--",
                                 ".", *(f":(exclude){folder}" for folder in OUTPUT_FOLDERS)],
                                capture_output=True, text=True, timeout=30, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None, None
    return (commit if len(commit) == 40 else None), bool(status.strip())
