"""The files an evaluation writes: checked before any episode runs, and locked for the length of the run.

:func:`output_problem` says why a result path (and its records folder and checkpoint) cannot be written, before
anything is simulated: an empty path, a path that is a folder, a path under a file, a folder that cannot be
created or written to (a read-only or full disk is found by creating and removing a probe file there).

:class:`OutputLock` keeps two evaluations from writing the same result, checkpoint or records at once (they used to
mix their records): an exclusive, non-blocking ``flock`` on a hidden ``.NAME.lock`` file beside each path it
guards.  The kernel drops a ``flock`` when its holder dies, even by ``kill -9``, so a crashed run never leaves a
stale lock behind; the lock file is removed on release, and a run that opened a lock file removed under it retries
on the new one (otherwise two runs could each hold a lock on a different inode of the same name).  ``flock`` is
POSIX; on Windows (no ``fcntl``) an ``O_EXCL`` lock file stands in, which a crash leaves behind (the message names
it, to delete).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None


class OutputBusy(RuntimeError):
    """Another evaluation holds the lock of an output path."""


def _nearest_existing(path: Path) -> Path:
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return probe


def _folder_problem(option: str, folder: Path) -> str | None:
    """Why files cannot be created in ``folder`` (created on demand by the writers), or None."""
    base = _nearest_existing(folder)
    if not base.is_dir():
        return f"{option}: {base} is a file, not a folder"
    try:  # the only test that tells a read-only mount, a full disk or missing rights (even for root)
        fd, probe = tempfile.mkstemp(prefix=".marinetraffic-probe-", dir=base)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        return f"{option}: cannot write in {base} ({exc.strerror or exc})"
    return None


def output_problem(out: str | os.PathLike, records: str | os.PathLike | None = None,
                   checkpoint: str | os.PathLike | None = None, *, option: str = "--out") -> str | None:
    """Why the result file ``out``, the records folder or the checkpoint file cannot be written, or None."""
    if str(out).strip() == "":
        return f"{option} is empty: name the result file (e.g. policy.suite.json)"
    out = Path(out)
    if out.is_dir():
        return f"{option}: {out} is a folder; name a file inside it (e.g. {out / 'result.json'})"
    problem = _folder_problem(option, out.parent)
    if problem:
        return problem
    if checkpoint is not None and Path(checkpoint).is_dir():
        return f"{option}: the checkpoint path {checkpoint} is a folder; move it away"
    if records is not None:
        records = Path(records)
        if records.exists() and not records.is_dir():
            return f"--records: {records} is a file, not a folder"
        return _folder_problem("--records", records)
    return None


def _lock_path(path: Path) -> Path:
    return path.with_name(f".{path.name}.lock")


class OutputLock:
    """Exclusive locks on output paths for one run: ``with OutputLock(out, records): ...``.  Raises
    :class:`OutputBusy` at once (it never waits) when another run holds one of them."""

    def __init__(self, *paths: str | os.PathLike | None):
        self.paths = [Path(p) for p in paths if p is not None]
        self._held: list[tuple[Path, int]] = []

    def __enter__(self) -> "OutputLock":
        try:
            for path in self.paths:
                self._held.append((_lock_path(path), self._acquire(path)))
        except BaseException:
            self.release()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    @staticmethod
    def _acquire(path: Path) -> int:
        lock = _lock_path(path)
        lock.parent.mkdir(parents=True, exist_ok=True)
        if fcntl is None:  # pragma: no cover - Windows
            try:
                return os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                raise OutputBusy(f"{path} is in use by another evaluation (lock file {lock}; delete it if no "
                                 "evaluation is running)") from None
        while True:
            fd = os.open(lock, os.O_CREAT | os.O_RDWR, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                holder = _holder(lock)
                raise OutputBusy(f"{path} is in use by another evaluation{holder}; wait for it to finish or give "
                                 "another --out") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(lock).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode("ascii"))
                return fd
            os.close(fd)  # the holder released and removed it between our open and flock: lock the new file

    def release(self) -> None:
        while self._held:
            lock, fd = self._held.pop()
            with contextlib.suppress(OSError):
                os.unlink(lock)  # while still holding it: a waiting opener then sees another inode and retries
            with contextlib.suppress(OSError):
                os.close(fd)


def _holder(lock: Path) -> str:
    """`` (process 1234)`` from the lock file, when it holds a process id."""
    try:
        text = lock.read_text(encoding="ascii", errors="replace").strip()
    except OSError:
        return ""
    return f" (process {text})" if text.isdigit() else ""
