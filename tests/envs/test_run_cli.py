"""``marinetraffic run``: real files (PNG, GIF, MP4) from one recorded episode, a summary, atomic writes, and exit
code 2 with a message for bad input."""

from __future__ import annotations

import subprocess
import sys

import pytest

from marinetraffic.cli import main

SCENARIO = "head-on-v1"


def _run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "marinetraffic.cli", "run", *args], capture_output=True, text=True,
                          timeout=240)


def _leftovers(folder):
    return [p.name for p in folder.iterdir() if p.name.startswith(".")]


def test_png_of_a_whole_episode(tmp_path):
    out = tmp_path / "run.png"
    result = _run_cli(SCENARIO, "--policy", "hold-rudder", "--max-steps", "12", "--out", str(out), "--no-progress")
    assert result.returncode == 0, result.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image

    with Image.open(out) as image:
        assert image.size[0] > 400 and image.size[1] > 400
    assert "12 step(s)" in result.stdout
    assert "own" in result.stdout and "unfinished" in result.stdout  # stopped by --max-steps, still under way
    assert f"wrote {out}" in result.stdout
    assert not _leftovers(tmp_path)


def test_gif_has_one_frame_per_step_plus_the_start(tmp_path):
    out = tmp_path / "run.gif"
    result = _run_cli(SCENARIO, "--policy", "random", "--seed", "1", "--max-steps", "7", "--fps", "10",
                      "--out", str(out))
    assert result.returncode == 0, result.stderr
    data = out.read_bytes()
    assert data[:6] == b"GIF89a"
    from PIL import Image

    with Image.open(out) as image:
        assert image.n_frames == 8
        assert image.info["duration"] == 100
        image.seek(0)
        first = image.convert("RGB").tobytes()
        image.seek(7)
        last = image.convert("RGB").tobytes()
    assert first != last  # the ships moved
    assert "(8 frames, 10 fps)" in result.stdout
    assert "step" in result.stderr  # the progress bar
    assert not _leftovers(tmp_path)


def test_mp4(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "run.mp4"
    assert main(["run", SCENARIO, "--policy", "hold-rudder", "--max-steps", "5", "--out", str(out),
                 "--no-progress"]) == 0
    data = out.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    assert not _leftovers(tmp_path)


def test_continuous_action_override_rebuilds_the_policy(tmp_path, capsys):
    out = tmp_path / "run.png"
    assert main(["run", SCENARIO, "--policy", "random", "--action", "continuous", "--max-steps", "3",
                 "--out", str(out), "--no-progress"]) == 0
    assert "action continuous" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["no-such-scenario-v1", "--policy", "random"], "no-such-scenario-v1"),
    ([SCENARIO, "--policy", "no-such-policy"], "unknown policy"),
    ([SCENARIO, "--policy", "random", "--observation", "pixels"], "--observation"),
    ([SCENARIO, "--policy", "random", "--action", "throttle"], "--action"),
    ([SCENARIO, "--policy", "hold-rudder", "--action", "paper"], "cannot be built"),
    ([SCENARIO, "--policy", "random", "--max-steps", "0"], "--max-steps"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, args, message):
    out = tmp_path / "run.png"
    assert main(["run", *args, "--out", str(out), "--no-progress"]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() and not _leftovers(tmp_path)


def test_bad_output_suffix_and_folder(tmp_path, capsys):
    assert main(["run", SCENARIO, "--policy", "random", "--out", str(tmp_path / "run.jpg")]) == 2
    assert ".png, .gif, .mp4" in capsys.readouterr().err
    assert main(["run", SCENARIO, "--policy", "random", "--out", str(tmp_path / "missing" / "run.gif")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_mp4_without_imageio_ffmpeg_names_the_package(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import now raises ImportError
    assert main(["run", SCENARIO, "--policy", "random", "--out", str(tmp_path / "run.mp4")]) == 2
    err = capsys.readouterr().err
    assert "pip install 'marinetraffic[video]'" in err and "imageio_ffmpeg" in err
    assert err.startswith("marinetraffic run: error: ") and len(err.strip().splitlines()) == 1
