"""``marinetraffic colregs judge``: bad files and usage errors, the table and the JSON schema; one run in a
subprocess, as a user runs it, the rest in-process."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from marinetraffic.cli import main
from marinetraffic.evaluation import compliance
from marinetraffic.evaluation.metrics import record_from_tracks
from marinetraffic.evaluation.tracklog import load_tracklog, write_tracklog
from marinetraffic.sim.vessels import KCS

HAS_JUDGE = hasattr(compliance, "judge")
needs_judge = pytest.mark.skipif(not HAS_JUDGE, reason="needs compliance v2's judge(tracks, own=...) "
                                                       "(marinetraffic.evaluation.compliance.judge, helper verdicts)")
SITUATIONS = {"head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken", "undecided"}
VERDICTS = {"compliant", "violation", "not-judged"}
L, U = KCS.length_m, KCS.design_speed_mps


def head_on_log(tmp_path, own_turns: bool):
    """Two KCS head-on from 16 L apart at U; own ship turns 40 deg to starboard early when ``own_turns``."""
    dt = 0.25 * L / U
    n = 81
    t = np.arange(n) * dt
    psi_own = np.zeros(n)
    if own_turns:
        psi_own[8:] = np.radians(np.minimum(40.0, 5.0 * np.arange(1, n - 7)))
    own = np.cumsum(np.stack([np.cos(psi_own), np.sin(psi_own)], axis=1) * U * dt, axis=0) - [U * dt, 0]
    target = np.stack([16 * L - U * t, np.zeros(n)], axis=1)
    record = record_from_tracks(t_s=t, position_m=np.stack([own, target], axis=1),
                                heading_rad=np.stack([psi_own, np.full(n, np.pi)], axis=1),
                                names=["own", "target"], agents=["own"], routes_m={"own": [[0, 0], [30 * L, 0]]})
    return write_tracklog(record, tmp_path / "head-on.csv")


def judge(*args):
    return main(["colregs", "judge", *map(str, args)])


# ---- errors -------------------------------------------------------------------------------------------------------

def test_a_bad_file_exits_1_with_file_line_and_column(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("t_s,ship,x_m,y_m,heading_deg,speed_mps\n0,A,0,0,0,5\n1,A,oops,0,0,5\n")
    assert judge(path) == 1
    err = capsys.readouterr().err
    assert err == f"marinetraffic colregs judge: {path}:3:3: not a finite number: 'oops'\n"
    assert judge(tmp_path / "missing.csv") == 1
    assert "missing.csv: cannot read" in capsys.readouterr().err


def test_usage_errors_exit_2(tmp_path, capsys):
    path = head_on_log(tmp_path, own_turns=True)
    with pytest.raises(SystemExit) as stop:
        judge(path, "--own", "onw")
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "marinetraffic colregs judge: error: --own: no ship 'onw'" in err and "did you mean 'own'?" in err
    for origin in ("59.9", "north,east", "95,10"):
        with pytest.raises(SystemExit) as stop:
            judge(path, "--origin", origin)
        assert stop.value.code == 2
        assert "marinetraffic colregs judge: error: argument --origin" in capsys.readouterr().err


def test_an_origin_for_a_metre_log_is_a_file_error(tmp_path, capsys):
    assert judge(head_on_log(tmp_path, own_turns=True), "--origin", "59.9,10.7") == 1
    assert ":2:3: x_m, y_m are local metres already" in capsys.readouterr().err


def test_help_has_an_example():
    done = subprocess.run([sys.executable, "-m", "marinetraffic.cli", "colregs", "judge", "--help"],
                          capture_output=True, text=True)
    assert done.returncode == 0
    assert "examples:" in done.stdout and "marinetraffic colregs judge run.csv --own own" in done.stdout
    assert "--origin LAT,LON" in done.stdout


@pytest.mark.skipif(HAS_JUDGE, reason="compliance v2 is present: the judge runs")
def test_without_compliance_v2_the_judge_says_what_is_missing(tmp_path, capsys):
    assert judge(head_on_log(tmp_path, own_turns=True)) == 1
    assert "needs compliance v2" in capsys.readouterr().err


# ---- output -------------------------------------------------------------------------------------------------------

def _fake_result(own, target, violations):
    full = {"own": own, "target": target, "situation": "head-on", "start_s": 10.0, "cpa_s": 250.5,
            "min_range_m": 812.4, "verdict": "violation" if violations else "compliant",
            "violations": [dict(v, extra="not published") for v in violations],
            "start_step": 2, "min_clearance_L": 3.0}
    return SimpleNamespace(to_dict=lambda: full)


def test_table_and_json_publish_exactly_the_documented_keys(tmp_path, capsys, monkeypatch):
    # The CLI's own work (selection of keys, layout, notes) against a judge of known output.
    calls = []

    def fake_judge(tracks, own=None, params=None):
        calls.append(([t.name for t in tracks], own))
        return [_fake_result("own", "target", [{"rule": "14", "severity": 0.7, "time_s": 60.0,
                                                "reason": "turned to port"}]),
                _fake_result("target", "own", [])]

    monkeypatch.setattr(compliance, "judge", fake_judge, raising=False)
    path = tmp_path / "log.csv"
    path.write_text("t_s,ship,x_m,y_m,heading_deg,speed_mps\n0,own,0,0,0,5\n10,own,50,0,0,5\n"
                    "0,target,900,0,180,5\n10,target,850,0,180,5\n")
    assert judge(path, "--json") == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert set(out) == {"version", "encounters"}
    assert out["version"] == {"compliance": compliance.DEFAULT_COMPLIANCE.version,
                              "colreg": compliance.DEFAULT_COMPLIANCE.colregs.version}
    assert [list(e) for e in out["encounters"]] == [["own", "target", "situation", "start_s", "cpa_s",
                                                     "min_range_m", "verdict", "violations"]] * 2
    assert out["encounters"][0]["violations"] == [{"rule": "14", "severity": 0.7, "time_s": 60.0,
                                                   "reason": "turned to port"}]
    assert "note: no length_m for every ship: assumed 230 m" in captured.err
    assert calls == [(["own", "target"], None)]

    assert judge(path, "--own", "target") == 0
    table = capsys.readouterr().out.splitlines()
    assert calls[-1] == (["own", "target"], "target")
    assert table[0].startswith(f"{path}: 2 ship(s) (own, target), 4 sample(s), t 0 to 10 s")
    assert table[1].startswith("note: no length_m for every ship")
    head = next(k for k, line in enumerate(table) if line.startswith("own "))
    assert table[head].split() == ["own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict",
                                   "rules", "broken"]
    assert table[head + 2].split() == ["own", "target", "head-on", "10.0", "250.5", "812", "violation", "14"]
    assert table[head + 3].split()[-2:] == ["compliant", "-"]
    # Columns aligned: every row's cells start where the header's do.
    assert table[head + 2].index("head-on") == table[head].index("situation")
    assert "  own / target: Rule 14 at 60.0 s, severity 0.70: turned to port" in table
    assert table[-1] == "2 encounter(s): 1 compliant, 1 violation"


@needs_judge
def test_json_schema_on_a_real_judgement(tmp_path, capsys):
    path = head_on_log(tmp_path, own_turns=False)
    assert judge(path, "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"version", "encounters"}
    assert out["version"]["compliance"] == compliance.COMPLIANCE_VERSION
    assert out["encounters"], "two ships meeting head-on at 16 L must be an encounter"
    for e in out["encounters"]:
        assert list(e) == ["own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict",
                           "violations"]
        assert e["situation"] in SITUATIONS and e["verdict"] in VERDICTS
        for v in e["violations"]:
            assert list(v) == ["rule", "severity", "time_s", "reason"] and 0 < v["severity"] <= 1
    by_own = {e["own"]: e for e in out["encounters"]}
    assert set(by_own) == {"own", "target"}
    # Neither ship turns and they meet bow to bow: both are head-on and both break the rules.
    assert by_own["own"]["situation"] == "head-on" and by_own["own"]["verdict"] == "violation"


@needs_judge
def test_a_starboard_turn_head_on_is_judged_for_own_ship_only(tmp_path, capsys):
    path = head_on_log(tmp_path, own_turns=True)
    assert judge(path, "--own", "own", "--json") == 0
    out = json.loads(capsys.readouterr().out)
    assert {e["own"] for e in out["encounters"]} == {"own"}
    assert [e["situation"] for e in out["encounters"]] == ["head-on"]
    assert out["encounters"][0]["verdict"] == "compliant"
    assert judge(path, "--own", "own") == 0
    assert "head-on" in capsys.readouterr().out


# ---- the worked example of docs/scoring.md --------------------------------------------------------------------------

ROOT = Path(__file__).parents[2]
EXAMPLE_COMMAND = "$ marinetraffic colregs judge examples/judge-crossing.csv --origin 59.0,10.6"


def test_the_example_log_is_what_its_script_writes_and_reads(tmp_path):
    spec = importlib.util.spec_from_file_location("judge_crossing_log", ROOT / "examples" / "judge_crossing_log.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    written = script.main(tmp_path / "judge-crossing.csv")
    assert written.read_text() == (ROOT / "examples" / "judge-crossing.csv").read_text()
    log = load_tracklog(written, origin=(59.0, 10.6))
    assert log.names == ["Kari", "Nordic Star", "Odin", "Ferry Bergen"]
    assert [t.length_m for t in log.tracks] == [90.0, 180.0, 120.0, 230.0]
    ferry = log.tracks[3]
    # Set south by the current: its velocity over ground points about 2 deg left of its 270-deg heading.
    course = np.degrees(np.arctan2(ferry.vel_mps[ferry.present, 1], ferry.vel_mps[ferry.present, 0])) % 360
    assert np.allclose(course, 360 - 90 - np.degrees(np.arctan2(0.25, 7.0)), atol=0.05)


@needs_judge
def test_the_docs_example_is_what_the_command_prints(capsys, monkeypatch):
    text = (ROOT / "docs" / "scoring.md").read_text()
    block = text.split(EXAMPLE_COMMAND + "\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(ROOT)
    assert judge("examples/judge-crossing.csv", "--origin", "59.0,10.6") == 0
    assert capsys.readouterr().out == block
