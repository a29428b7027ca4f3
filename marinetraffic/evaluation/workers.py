"""Worker processes of an evaluation: how many to start, and that none outlives the run.

:func:`bounded_workers` caps a requested count by the episodes left to play (an idle worker costs a process and
its memory, ~170 MB) and by the CPUs this process may use (``os.sched_getaffinity`` where there is one, so a
container or ``taskset`` limit counts; else ``os.cpu_count``).  A Ray cluster named by ``RAY_ADDRESS`` has CPUs of
its own: there only the episodes bound it.

:func:`bind_to_parent` runs first in every local worker.  On Linux it asks the kernel to ``SIGKILL`` the worker
when its parent dies (``prctl(PR_SET_PDEATHSIG)`` through ctypes): the only way that also covers ``kill -9`` of
the parent, which runs no clean-up code.  It then checks that the parent is still the one that started it (it may
have died before the call).  Elsewhere, or if ``prctl`` is unavailable, a daemon thread polls ``os.getppid()``
once a second and ends the worker when the parent has changed (re-parenting to init or a sub-reaper is what a
parent's death looks like).  Ray's workers belong to Ray, which ends a dead driver's tasks itself.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

PR_SET_PDEATHSIG = 1
POLL_S = 1.0


def usable_cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def bounded_workers(requested: int, backend: str, episodes: int) -> int:
    """The workers a run actually uses: 1 for the serial backend, else ``requested`` capped by ``episodes`` and
    (except on a named Ray cluster) by :func:`usable_cpus`.  ``requested`` must be at least 1."""
    if backend == "serial":
        return 1
    bound = min(int(requested), max(1, int(episodes)))
    if not (backend == "ray" and os.environ.get("RAY_ADDRESS")):
        bound = min(bound, usable_cpus())
    return max(1, bound)


def _parent_death_signal() -> bool:
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(1)
        time.sleep(POLL_S)


def bind_to_parent(parent_pid: int) -> str:
    """End this process when ``parent_pid`` dies; returns how (``"pdeathsig"`` or ``"poll"``)."""
    how = "pdeathsig" if _parent_death_signal() else "poll"
    if os.getppid() != parent_pid:  # the parent died before the kernel was told
        os._exit(1)
    if how == "poll":
        threading.Thread(target=_watch, args=(parent_pid,), name="marinetraffic-parent-watch", daemon=True).start()
    return how
