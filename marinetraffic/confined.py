"""Reading a file a user's document names (a scenario's replay track, ...): only inside the folders it may use,
only regular files, only up to a size, and errors that never echo what the file holds.

Why: a scenario file is untrusted input (a leaderboard accepts them from anyone), and before these checks a track
``file:`` that was a symlink to ``/proc/self/environ`` printed the environment (with the held-out salt) in an error
message, ``/dev/zero`` ran out of memory and a FIFO hung the loader.  :func:`read_confined` therefore

* resolves the path, symlinks included, and requires the real path to lie inside one of ``roots``;
* opens it without blocking (a FIFO cannot hang the open) and checks the *opened* file's type and size with
  ``fstat`` (no race between a check and the read): a regular file of at most ``max_bytes``;
* reads at most ``max_bytes + 1`` bytes, so a file that grows while it is read is still refused.

:func:`shown_cell` is the one way an error quotes a piece of such a file: one cell, printable characters only, at
most :data:`MAX_SHOWN` of them.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Iterable

MAX_SHOWN = 40


class ConfinedError(ValueError):
    """A file that may not or cannot be read; the message names the file as given, never its content.  ``reason``
    is the message without the file's name, for callers that name the file their own way."""

    def __init__(self, message: str, reason: str | None = None):
        super().__init__(message)
        self.reason = message if reason is None else reason


def shown_cell(text: str, limit: int = MAX_SHOWN) -> str:
    """``text`` quoted for an error message: non-printable characters as '?', at most ``limit`` characters."""
    cleaned = "".join(ch if ch.isprintable() else "?" for ch in str(text)[: limit + 1])
    if len(cleaned) > limit:
        cleaned = cleaned[: limit - 3] + "..."
    return f"'{cleaned}'"


def _inside(path: Path, root: Path) -> bool:
    try:
        path.relative_to(root)
    except ValueError:
        return False
    return True


def resolve_confined(path: str | os.PathLike, roots: Iterable[str | os.PathLike], what: str = "file") -> Path:
    """The real path of ``path`` (symlinks followed), which must lie inside one of ``roots`` (themselves resolved);
    raises :class:`ConfinedError` naming ``path`` as given."""
    given = Path(path)
    try:
        real = given.resolve(strict=True)
    except FileNotFoundError:
        raise ConfinedError(f"cannot read {what} '{given}': no such file") from None
    except (OSError, RuntimeError) as exc:  # RuntimeError: a symlink loop on older Pythons
        raise ConfinedError(f"cannot read {what} '{given}': {getattr(exc, 'strerror', None) or 'unresolvable'}") \
            from None
    real_roots = []
    for root in roots:
        try:
            real_roots.append(Path(root).resolve(strict=True))
        except (OSError, RuntimeError):
            continue
    if not any(_inside(real, root) for root in real_roots):
        raise ConfinedError(f"{what} '{given}' lies outside the folders it may be read from (the scenario's folder"
                            " and the scenario library); copy it next to the scenario file")
    return real


def read_confined(path: str | os.PathLike, roots: Iterable[str | os.PathLike], max_bytes: int,
                  what: str = "file") -> bytes:
    """The bytes of ``path``, a regular file of at most ``max_bytes`` inside one of ``roots`` (see the module
    docstring); any refusal is a :class:`ConfinedError`."""
    given = Path(path)
    return read_regular(resolve_confined(given, roots, what), max_bytes, what, shown=given)


def read_regular(path: str | os.PathLike, max_bytes: int, what: str = "file", shown=None) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``max_bytes``: opened without blocking (a FIFO or a
    device is refused by the type of what was opened, so it cannot hang the reader or be swapped in after a
    check), read no further than the limit.  Any refusal is a :class:`ConfinedError` naming ``shown`` (default
    ``path``)."""
    given = Path(path) if shown is None else Path(shown)

    def refuse(reason: str, message: str) -> ConfinedError:
        return ConfinedError(message, reason)

    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise refuse(f"cannot read ({why})", f"cannot read {what} '{given}': {why}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise refuse("not a regular file (a folder, device, FIFO or socket)",
                         f"{what} '{given}' is not a regular file (a folder, device, FIFO or socket)")
        if info.st_size > max_bytes:
            raise refuse(f"larger than {max_bytes} bytes, the limit of a {what}",
                         f"{what} '{given}' is {info.st_size} bytes, above the limit of {max_bytes} bytes")
        chunks, total = [], 0
        while total <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise refuse(f"cannot read ({why})", f"cannot read {what} '{given}': {why}") from None
    finally:
        os.close(fd)
    if total > max_bytes:
        raise refuse(f"larger than {max_bytes} bytes, the limit of a {what} (it grew while it was read)",
                     f"{what} '{given}' grew above the limit of {max_bytes} bytes while it was read")
    return b"".join(chunks)
