"""The built wheel works outside the repository (issue 14): installed into a fresh virtual environment with
``--no-deps`` (its dependencies come from this environment's site-packages, as ``.ci/run``'s non-editable check
installs over an environment that has them), it runs the README's main job and ``leaderboard check`` on a copy of
the committed board (its held-out results and one public result), from a folder outside the checkout.  Skipped
outside a git checkout (the wheel is built from the tracked files)."""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _source_files() -> list[str]:
    """Tracked and new (not ignored) files: the tree a clean clone with this change would have."""
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the wheel is built from the tracked files")
    listed = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    return [name for name in listed if name and (ROOT / name).is_file()]


def _dependency_dirs() -> list[str]:
    """This interpreter's site-packages folders (the venv's own and any it chains to), for the fresh venv's .pth."""
    found = [*site.getsitepackages(), sysconfig.get_paths()["purelib"]]
    found += [p for p in sys.path if p.endswith("site-packages")]
    return list(dict.fromkeys(str(Path(p)) for p in found if Path(p).is_dir()))


def _version(text: str) -> tuple[int, ...]:
    return tuple(int(part) for part in text.split(".")[:3] if part.isdigit())


def _build_path() -> dict[str, str]:
    """The environment for a build without isolation (no network): the newest setuptools this environment can see
    first on the path, since a venv's own (Python 3.11 bundles 65.5) may be older than pyproject.toml asks for and
    would shadow a newer one its dependencies folder holds."""
    best: tuple[tuple[int, ...], str] | None = None
    for folder in [p for p in sys.path if p and Path(p).is_dir()]:
        for info in Path(folder).glob("setuptools-*.dist-info"):
            version = _version(info.name.removeprefix("setuptools-").removesuffix(".dist-info"))
            if best is None or version > best[0]:
                best = (version, folder)
    if best is None or best[0] < (68,):
        pytest.skip("no setuptools >= 68 in this environment to build the wheel without network")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONHOME",)}
    env["PYTHONPATH"] = os.pathsep.join([best[1], *filter(None, [os.environ.get("PYTHONPATH")])])
    return env


def _build_wheel(tmp_path: Path) -> Path:
    source = tmp_path / "source"
    for name in _source_files():
        target = source / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    dist = tmp_path / "dist"
    # no build isolation: setuptools and wheel come from this environment (no network)
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
                            str(dist), str(source)], capture_output=True, text=True, timeout=300, env=_build_path())
    assert built.returncode == 0, built.stderr[-2000:]
    wheels = sorted(dist.glob("marinetraffic-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


def _fresh_venv(tmp_path: Path, wheel: Path) -> Path:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    # dependencies from this environment, after the venv's own site-packages (so the wheel's package wins)
    Path(purelib, "deps-from-test-environment.pth").write_text("\n".join(_dependency_dirs()) + "\n")
    subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)], check=True,
                   capture_output=True, timeout=300)
    return python


def test_the_wheel_runs_the_main_job_and_checks_the_board_outside_the_repository(tmp_path):
    wheel = _build_wheel(tmp_path)
    python = _fresh_venv(tmp_path, wheel)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    cli = python.parent / ("marinetraffic.exe" if os.name == "nt" else "marinetraffic")

    where = subprocess.run([str(python), "-c", "import marinetraffic; print(marinetraffic.__file__)"], cwd=work,
                           env=env, capture_output=True, text=True, check=True).stdout.strip()
    assert Path(where).is_relative_to(tmp_path / "venv"), where  # the installed wheel, not the checkout

    run = subprocess.run([str(cli), "run", "imazu-14-v1", "--policy", "sbmpc", "--out", "x.png"], cwd=work, env=env,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert (work / "x.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # The committed board's held-out results and one public result with its compact records (every public result
    # plays the same suite, so one replays every public scenario from the wheel's library; the whole board's full
    # check, about 40 CPU s, is test_leaderboard's test_committed_leaderboard_is_built_from_the_committed_results).
    board = work / "board"
    shutil.copytree(ROOT / "leaderboard", board,
                    ignore=lambda folder, names: [n for n in names if Path(folder).name == "results"
                                                  and ".public-" in n and not n.startswith("los-pid.")])
    check = subprocess.run([str(cli), "leaderboard", "check", "--dir", str(board)], cwd=work, env=env,
                           capture_output=True, text=True, timeout=600)
    results = len(list((board / "results").glob("*.json")))
    assert (board / "results" / "los-pid.public-v3.json").exists() and results > 1
    assert check.returncode == 0, check.stderr
    assert f"{results} result file(s) fine" in check.stdout
    # without --dir it looks at ./leaderboard of the working directory (none here): a failure, not "0 files fine"
    nothing = subprocess.run([str(cli), "leaderboard", "check"], cwd=work, env=env, capture_output=True, text=True,
                             timeout=600)
    assert nothing.returncode == 1 and "no such folder" in nothing.stderr
