"""Atomic file writes: the one home of "readers see the old file or the new one, never a half-written one".

Every file the package writes for a user (episode records, result files, resume checkpoints, pictures and videos,
DQN checkpoints, the leaderboard page) goes through :func:`atomic_path` or :func:`atomic_write_bytes`: the content
is written to a temporary file in the target's own folder (so that the final ``os.replace`` is a rename within one
file system), flushed to disk, given the permissions a plain ``open()`` would (``mkstemp`` makes files owner-only),
and renamed over the target.  An error or an interrupt removes the temporary file and leaves the target as it was.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path
from typing import Iterator


def _plain_permissions(path: str) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, so that writers that go by the extension pick the right
    format) to write to; on a clean exit it replaces ``path``, on an error it is removed.  The parent folder is
    created if missing."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        with open(tmp, "rb+") as handle:  # the writer may have closed its own handle without syncing
            os.fsync(handle.fileno())
        _plain_permissions(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_path`); returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def replace_marked_block(path: str | os.PathLike, marker: str, body: str) -> Path:
    """Replace what stands between ``<!-- MARKER:begin -->`` and ``<!-- MARKER:end -->`` in the text file ``path``
    with ``body`` (exactly, so a caller that wants the block on lines of its own passes the newlines), atomically:
    how scripts regenerate a table or a sentence inside a hand-written page.  ``ValueError`` unless the file has
    exactly one such pair, in order."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    begin, end = f"<!-- {marker}:begin -->", f"<!-- {marker}:end -->"
    if text.count(begin) != 1 or text.count(end) != 1 or text.index(begin) > text.index(end):
        raise ValueError(f"{path}: needs exactly one {begin} ... {end} pair")
    head, rest = text.split(begin)
    _, tail = rest.split(end)
    return atomic_write_text(path, f"{head}{begin}{body}{end}{tail}")
