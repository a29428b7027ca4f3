"""numba's cache: stamped per kernel module (an edit recompiles only the kernels that can see it) and a one-line
notice when a kernel of the package compiles."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

from marinetraffic import _jitcache

KERNEL_MODULES = ("sim/world.py", "gnc/guidance.py", "gnc/risk.py", "gnc/route.py", "gnc/control.py", "geometry.py",
                  "envs/rewards.py", "envs/observations.py", "envs/parallel.py", "sim/dynamics/kernel.py")


def _stamps(root, monkeypatch) -> dict[str, str]:
    monkeypatch.setattr(_jitcache, "PACKAGE_ROOT", root)
    monkeypatch.setattr(_jitcache, "_STAMPS", {})
    return {m: _jitcache.module_stamp(root / m) for m in KERNEL_MODULES}


def test_an_edit_changes_the_stamps_of_the_modules_that_can_see_it_only(tmp_path, monkeypatch):
    root = tmp_path / "marinetraffic"
    shutil.copytree(_jitcache.PACKAGE_ROOT, root, ignore=shutil.ignore_patterns("__pycache__", "*.yaml", "*.pt"))
    before = _stamps(root, monkeypatch)
    with open(root / "gnc" / "guidance.py", "a") as fh:
        fh.write("\n# an edit\n")
    after = _stamps(root, monkeypatch)
    changed = {m for m in KERNEL_MODULES if before[m] != after[m]}
    # guidance itself, the world step that inlines it, and the env that imports the world
    assert changed == {"gnc/guidance.py", "sim/world.py", "envs/parallel.py"}
    with open(root / "cli" / "run.py", "a") as fh:  # not imported by any kernel module
        fh.write("\n# an edit\n")
    assert _stamps(root, monkeypatch) == after


def test_top_level_imports_follow_submodules_not_package_inits():
    root = _jitcache.PACKAGE_ROOT
    names = {p.relative_to(root).as_posix() for p in _jitcache.top_level_imports(root / "envs" / "observations.py")}
    assert names == {"geometry.py", "gnc/risk.py", "gnc/route.py"}


SNIPPET = "import marinetraffic\nfrom marinetraffic import geometry\nprint(geometry.ssa_one(4.0))\n"


def _python(env) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", SNIPPET], capture_output=True, text=True, env=env, timeout=300)


def test_cold_cache_notice_once_then_silence(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"), XDG_CACHE_HOME=str(tmp_path / "xdg"))
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
    cold = _python(env)
    assert cold.returncode == 0, cold.stderr
    notices = [line for line in cold.stderr.splitlines() if "compiling kernels" in line]
    assert len(notices) == 1 and notices[0].startswith("marinetraffic: compiling kernels (first run only, about ")
    assert list((tmp_path / "numba" / "kernels").glob("geometry*.nbi"))  # cached by our locator, in our folder
    warm = _python(env)
    assert warm.returncode == 0 and "compiling kernels" not in warm.stderr
    assert warm.stdout == cold.stdout
