"""``marinetraffic scenario``: a few runs in a subprocess, as a user runs it, the rest in-process."""

import subprocess
import sys
from pathlib import Path

from marinetraffic.cli import main
from marinetraffic.scenario import library_ids

BROKEN = Path(__file__).parent / "broken"
ROOT = Path(__file__).parents[2]


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "marinetraffic.cli", "scenario", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_validate_in_a_subprocess():
    bad = run("validate", str(BROKEN / "unit-missing-v1.yaml"), "head-on-v1", "scenarios/paper/square-v1.yaml",
              cwd=ROOT)
    assert bad.returncode == 1
    assert ("unit-missing-v1.yaml:14:5: vessels[1].speed: expected a speed with a unit ('12 kn'), got '12'"
            in bad.stderr)
    assert "ok  head-on-v1" in bad.stdout and "square-v1, fixed" in bad.stdout
    assert "1 of 3 file(s) invalid" in bad.stderr


def test_show_in_a_subprocess(tmp_path):
    out = tmp_path / "chart.png"
    done = run("show", "narrow-channel-v1", "--out", str(out), "--dpi", "40")
    assert done.returncode == 0, done.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_validate_exit_codes(capsys):
    assert main(["scenario", "validate", "head-on-v1", "imazu-01-v1"]) == 0
    assert capsys.readouterr().out.count("ok  ") == 2
    assert main(["scenario", "validate", str(BROKEN / "no-agent-v1.yaml")]) == 1
    assert "no agent vessel" in capsys.readouterr().err


def test_list_is_a_table_of_the_library(capsys):
    assert main(["scenario", "list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["id", "family", "vessels", "description"]
    rows = {line.split()[0]: line.split()[1:3] for line in lines[2:-1]}
    assert rows["imazu-13-v1"] == ["imazu", "4"]
    assert rows["paper-dynamic-v1"] == ["training", "2-5"]
    assert rows["narrow-channel-v1"] == ["multi", "4"]
    assert lines[-1] == f"{len(rows)} scenario(s)" and sorted(rows) == library_ids()
    assert main(["scenario", "list", "--family", "imazu"]) == 0
    assert capsys.readouterr().out.strip().endswith("22 scenario(s)")


def test_show_seeds_and_errors(tmp_path, capsys):
    assert main(["scenario", "show", str(ROOT / "scenarios/training/paper-static-v1.yaml"), "--seed", "3",
                 "--out", str(tmp_path / "s.png"), "--dpi", "40", "--unit", "nmi"]) == 0
    assert (tmp_path / "s.png").stat().st_size > 1000
    assert main(["scenario", "show", "no-such-scenario-v1", "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("marinetraffic scenario show: error: ") and "no scenario 'no-such-scenario-v1'" in err
    assert not (tmp_path / "x.png").exists()
    assert main(["scenario", "show", "paper-static-v1", "--seed", "-2", "--out", str(tmp_path / "y.png")]) == 2
