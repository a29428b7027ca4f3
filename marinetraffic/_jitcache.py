"""numba's on-disk cache for this package's kernels: keyed per kernel module, and a one-line notice when it is cold.

numba invalidates a cached kernel when the file that defines it changes, but several kernels here inline kernels of
other modules (the world step inlines guidance, control and dynamics; the sensing kernel inlines risk), so a stamp
of the defining file alone would keep a stale compiled kernel after an edit to one of those.  :class:`KernelLocator`
stamps each kernel with a digest of its own module and of every module of this package that module imports at its
top level, transitively: an edit recompiles the kernels of the edited module and of the modules that import it, and
nothing else (an edit to the CLI or the evaluation code recompiles nothing).  The cache lives in
``$XDG_CACHE_HOME/marinetraffic/numba/<version>/`` (or ``NUMBA_CACHE_DIR``), one folder per package folder.

numba finds the locator through ``NUMBA_CACHE_LOCATOR_CLASSES`` (set by :func:`configure`, from the package's
``__init__``, before numba reads its configuration), followed by numba's own locators for everyone else's code.
The variable is inherited by child processes (the evaluation's workers need it); a child numba program in an
environment without marinetraffic would fail to import the locator, so unset it there.

When numba compiles a kernel of this package (a cache miss), :func:`_notice` prints once per process::

    marinetraffic: compiling kernels (first run only, about 15 s)

on stderr; the estimate is the last measured compile time on this machine, else :data:`DEFAULT_COMPILE_S`.
:func:`compiling` tells whether a compile is under way or happened (progress bars use it to start their clock
after the compile).
"""

from __future__ import annotations

import ast
import atexit
import hashlib
import os
import sys
import threading
import time
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parent
DEFAULT_COMPILE_S = 30
"""The notice's estimate before any compile has been timed here: the main job's kernels (``run imazu-14-v1 --policy
sbmpc``) took 33 CPU s to compile on the 2-core development machine (numba 0.68)."""
LOCATOR = "marinetraffic._jitcache.KernelLocator"
NUMBA_LOCATORS = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator", "IPythonCacheLocator",
                  "ZipCacheLocator")
"""numba's own locators, in numba's order, for every function outside this package."""
TIMING_FILE = "last-compile-s"

_state = {"noticed": False, "depth": 0, "started": None, "compile_s": 0.0, "compiled": False}
_lock = threading.Lock()


def cache_dir() -> Path:
    """Where the kernels are cached: ``NUMBA_CACHE_DIR`` if set, else a folder per package version."""
    from . import __version__

    explicit = os.environ.get("NUMBA_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "marinetraffic" / "numba" / __version__


def configure() -> None:
    """Point numba at :func:`cache_dir` and at :class:`KernelLocator`; also when numba was imported first (its
    configuration has then been read already, so it is updated in place).  An explicit
    ``NUMBA_CACHE_LOCATOR_CLASSES`` is respected."""
    folder = str(cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = folder
    os.environ.setdefault("NUMBA_CACHE_LOCATOR_CLASSES", ",".join((LOCATOR, *NUMBA_LOCATORS)))
    numba = sys.modules.get("numba")
    if numba is not None:
        numba.config.CACHE_DIR = folder
        if not getattr(numba.config, "CACHE_LOCATOR_CLASSES", ""):
            numba.config.CACHE_LOCATOR_CLASSES = os.environ["NUMBA_CACHE_LOCATOR_CLASSES"]


# ---- the per-module stamp -------------------------------------------------------------------------------------------

def _module_file(name: str) -> Path | None:
    """The source file of ``marinetraffic.a.b`` inside this package (a module or a package's ``__init__``)."""
    parts = name.split(".")
    if parts[0] != "marinetraffic":
        return None
    base = PACKAGE_ROOT.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE_ROOT).with_suffix("")
    parts = ["marinetraffic", *rel.parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def top_level_imports(path: Path) -> set[Path]:
    """The files of this package whose names ``path`` takes at module level (in ``if``/``try`` blocks too; imports
    inside functions are not followed: a kernel can only inline what its module's globals hold).  A package's
    ``__init__`` counts only when names are taken from it, not when it merely runs on the way to a submodule."""
    tree = ast.parse(path.read_bytes(), filename=str(path))
    package = _module_name(path) if path.name == "__init__.py" else _module_name(path).rpartition(".")[0]
    found: set[Path] = set()
    statements = list(tree.body)
    while statements:
        node = statements.pop()
        if isinstance(node, (ast.If, ast.Try)):
            statements.extend(node.body + node.orelse + getattr(node, "finalbody", [])
                              + [s for h in getattr(node, "handlers", []) for s in h.body])
            continue
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - (node.level - 1)]
                module = ".".join(anchor + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            # `from pkg import mod` binds the submodule: its file is what a kernel can reach, not pkg/__init__.py
            # (which runs, but whose names are not taken); `from mod import name` takes names of mod itself.
            for alias in node.names:
                names.append(f"{module}.{alias.name}" if _module_file(f"{module}.{alias.name}") else module)
        for name in names:
            target = _module_file(name)
            if target is not None and target != path:
                found.add(target)
    return found


_STAMPS: dict[Path, str] = {}


def module_stamp(path: str | os.PathLike) -> str:
    """A digest of ``path`` and of every package module it imports at top level, transitively (sha256 hex)."""
    path = Path(path).resolve()
    if path in _STAMPS:
        return _STAMPS[path]
    seen: set[Path] = set()
    todo = [path]
    while todo:
        current = todo.pop()
        if current in seen:
            continue
        seen.add(current)
        todo.extend(top_level_imports(current) - seen)
    digest = hashlib.sha256()
    for file in sorted(seen):
        digest.update(file.relative_to(PACKAGE_ROOT).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(file.read_bytes()).digest())
    _STAMPS[path] = digest.hexdigest()
    return _STAMPS[path]


def _locator_base():
    from numba.core.caching import UserProvidedCacheLocator

    return UserProvidedCacheLocator


def __getattr__(name: str):
    # KernelLocator is built on numba's UserProvidedCacheLocator the first time numba asks for it, so that importing
    # this module (from the package's __init__) does not import numba.
    if name == "KernelLocator":
        cls = _make_locator()
        globals()["KernelLocator"] = cls
        return cls
    raise AttributeError(name)


def _make_locator():
    base = _locator_base()

    class KernelLocator(base):
        """numba cache locator for kernels defined in this package: stamp = :func:`module_stamp` of the defining
        module; cache folder = ``cache_dir()/<package folder>``.  Returns None (numba tries its own locators) for
        any other file."""

        def __init__(self, py_func, py_file):
            super().__init__(py_func, py_file)
            rel = Path(py_file).resolve().parent.relative_to(PACKAGE_ROOT)
            self._cache_path = str(Path(base_config().CACHE_DIR) / "kernels" / rel)

        def get_source_stamp(self):
            return module_stamp(self._py_file)

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                Path(py_file).resolve().relative_to(PACKAGE_ROOT)
            except ValueError:
                return None
            if not base_config().CACHE_DIR:
                return None
            _listen()
            return super().from_function(py_func, py_file)

    return KernelLocator


def base_config():
    from numba.core import config

    return config


# ---- the notice -----------------------------------------------------------------------------------------------------

def _estimate_s() -> int:
    try:
        return max(1, int(round(float((cache_dir() / TIMING_FILE).read_text()))))
    except (OSError, ValueError):
        return DEFAULT_COMPILE_S


def _ours(event) -> bool:
    dispatcher = (event.data or {}).get("dispatcher")
    module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
    return module == "marinetraffic" or module.startswith("marinetraffic.")


def _listen() -> None:
    """Register the compile listener once (numba's event API; a no-op on numba versions without it)."""
    if _state.get("listening"):
        return
    _state["listening"] = True
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - very old numba
        return

    class _CompileListener(event.Listener):
        def on_start(self, ev):
            if not _ours(ev):
                return
            with _lock:
                if _state["depth"] == 0:
                    _state["started"] = time.perf_counter()
                _state["depth"] += 1
                _state["compiled"] = True
                if not _state["noticed"]:
                    _state["noticed"] = True
                    print(f"marinetraffic: compiling kernels (first run only, about {_estimate_s()} s)",
                          file=sys.stderr, flush=True)

        def on_end(self, ev):
            if not _ours(ev):
                return
            with _lock:
                _state["depth"] -= 1
                if _state["depth"] == 0 and _state["started"] is not None:
                    _state["compile_s"] += time.perf_counter() - _state["started"]
                    _state["started"] = None

    event.register("numba:compile", _CompileListener())
    atexit.register(_save_timing)


def _save_timing() -> None:
    """Keep this process's compile time as the next notice's estimate (only after a substantial compile)."""
    if _state["compile_s"] < 2.0:
        return
    try:
        folder = cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        (folder / TIMING_FILE).write_text(f"{_state['compile_s']:.1f}\n")
    except OSError:
        pass


def compiling() -> bool:
    """Whether a kernel of this package is compiling right now."""
    return _state["depth"] > 0


def compile_seconds() -> float:
    """Seconds this process has spent compiling this package's kernels so far (finished compiles)."""
    return float(_state["compile_s"])
