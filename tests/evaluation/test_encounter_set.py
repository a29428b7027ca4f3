"""The labelled set of constructed encounters (tests/evaluation/encounters): every trajectory log judged by
compliance v2 and compared with its hand-written labels (situation, doubt, verdict and violated rules of every
encounter of every ship); the set covers every rule, both verdicts, the doubt band and undecided pairs; the CSVs
are what generate.py builds."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

from marinetraffic.evaluation import compliance
from marinetraffic.evaluation.tracklog import TrackLogError, read_tracklog
from marinetraffic.evaluation.tracks import ShipTrack

HERE = Path(__file__).resolve().parent / "encounters"
LABELS = yaml.safe_load((HERE / "labels.yaml").read_text())["encounters"]


def load_log(path: Path) -> list[ShipTrack]:
    """A labelled trajectory log, read by the package's own reader of the format (one owner of the CSV)."""
    return read_tracklog(path)


def _judged(name: str) -> list[dict]:
    return [{"own": r.own, "target": r.target, "situation": r.situation, "doubt": r.doubt, "verdict": r.verdict,
             "rules": sorted(set(r.rules_violated))} for r in compliance.judge(load_log(HERE / f"{name}.csv"))]


def test_the_set_is_large_enough_and_every_file_is_labelled():
    files = sorted(p.stem for p in HERE.glob("*.csv"))
    assert files == sorted(LABELS)
    assert len(files) >= 30


@pytest.mark.parametrize("name", sorted(LABELS))
def test_judgement_matches_the_labels(name):
    expected = [dict(e, rules=sorted(e["rules"])) for e in LABELS[name]["expected"]]
    assert _judged(name) == expected, LABELS[name]["reason"]


def test_the_set_covers_every_rule_both_verdicts_the_doubt_band_and_undecided_pairs():
    seen_rules, verdicts, situations = set(), set(), set()
    doubt = set()
    for name, lab in LABELS.items():
        for e in lab["expected"]:
            seen_rules |= set(e["rules"])
            verdicts.add(e["verdict"])
            situations.add(e["situation"])
            if e["doubt"]:
                doubt.add(e["verdict"])
    assert seen_rules == set(compliance.RULES)
    assert verdicts == set(compliance.VERDICTS)
    assert situations == {"head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken",
                          "undecided"}
    assert doubt == {"compliant", "violation"}
    # compliant and violating examples of every situation that has duties
    for sit in ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken"):
        got = {e["verdict"] for lab in LABELS.values() for e in lab["expected"] if e["situation"] == sit}
        assert {"compliant", "violation"} <= got, sit


def test_severities_are_graded():
    # a collision weighs 1, a near miss less, the stand-on wiggle little
    sev = {n: max((r.severity for r in compliance.judge(load_log(HERE / f"{n}.csv")) if r.own == o), default=0.0)
           for n, o in (("ho_both_hold_collision", "own"), ("ot_too_close", "own"), ("cr_so_small_wiggle", "target"),
                        ("cr_gw_holds_crosses_ahead", "own"), ("cr_gw_early_starboard_astern", "own"))}
    assert sev["ho_both_hold_collision"] == 1.0
    assert 0.7 <= sev["ot_too_close"] < 1.0
    assert 0.0 < sev["cr_so_small_wiggle"] < 0.4 < sev["cr_gw_holds_crosses_ahead"]
    assert sev["cr_gw_early_starboard_astern"] == 0.0


def test_the_csvs_are_what_the_generator_builds(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location("encounter_generator", HERE / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, gen)  # its dataclasses look their module up
    spec.loader.exec_module(gen)
    assert sorted(gen.CASES) == sorted(LABELS)
    for name in ("ho_doubt_own_holds", "cr_gw_chattering", "ot_from_port_quarter"):
        built = gen.write(name, gen.CASES[name], tmp_path)
        assert built.read_text() == (HERE / f"{name}.csv").read_text()


def test_a_bad_row_names_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,ship,x_m,y_m,heading_deg,speed_mps,length_m\n0,a,0,0,0,1,230\n1,a,x,0,0,1,230\n")
    with pytest.raises(TrackLogError, match=r"bad.csv:3"):
        load_log(bad)
