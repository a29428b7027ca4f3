"""COLREG compliance v2 (marinetraffic.evaluation.compliance) on episode records: constructed encounters with known
verdicts, the record -> ShipTrack conversion, the judge's API, the 22 Imazu cases classified at the start of real
and constructed records, and real LOS-PID / SB-MPC head-on records.  The labelled trajectory-log set is
test_encounter_set.py."""

from __future__ import annotations

import numpy as np
import pytest

from marinetraffic import scenario
from marinetraffic.evaluation import compliance
from marinetraffic.evaluation.compliance import ComplianceParams, encounters, judge
from marinetraffic.evaluation.metrics import evaluate_record, record_from_tracks
from marinetraffic.evaluation.tracks import from_record
from marinetraffic.sim.vessels import KCS

L, U = KCS.length_m, KCS.design_speed_mps
T = L / U
DT = 0.3 * T


def run(heading_deg, speed_U, start_L):
    """Positions and velocities of a ship sailing per-sample headings (deg) and speeds (U), held over each
    interval of DT."""
    psi = np.radians(np.asarray(heading_deg, dtype=float))
    spd = np.broadcast_to(np.asarray(speed_U, dtype=float) * U, psi.shape)
    vel = np.stack([spd * np.cos(psi), spd * np.sin(psi)], axis=1)
    pos = np.zeros((len(psi), 2))
    pos[0] = np.asarray(start_L, dtype=float) * L
    for k in range(1, len(psi)):
        pos[k] = pos[k - 1] + vel[k - 1] * DT
    return pos, vel, psi


def turn(n, start_deg, changes):
    """Heading profile: ``start_deg`` then, from each (sample, new heading), a turn at 10 deg per sample."""
    h = np.full(n, float(start_deg))
    for k0, goal in changes:
        for k in range(k0, n):
            prev = h[k - 1] if k > 0 else h[0]
            step = np.clip(goal - prev, -10.0, 10.0)
            h[k] = prev + step
    return h


def record(*ships, names=("own", "target")):
    pos = np.stack([s[0] for s in ships], axis=1)
    vel = np.stack([s[1] for s in ships], axis=1)
    psi = np.stack([s[2] for s in ships], axis=1)
    n = pos.shape[0]
    return record_from_tracks(t_s=np.arange(n) * DT, position_m=pos, velocity_mps=vel, heading_rad=psi,
                              names=list(names), agents=["own"],
                              routes_m={"own": np.array([pos[0, 0], pos[0, 0] + [200 * L, 0.0]])})


def only(rec) -> compliance.EncounterResult:
    found = encounters(rec, "own")
    assert len(found) == 1, [e.to_dict() for e in found]
    return found[0]


def rules(e) -> set[str]:
    return set(e.rules_violated)


# ---- head-on --------------------------------------------------------------------------------------------------

def test_head_on_starboard_alteration_is_compliant():
    n = 120
    own = run(turn(n, 0, [(2, 40)]), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (40, 0))
    e = only(record(own, tgt))
    assert e.situation == "head-on" and not e.doubt and e.start_step == 0 and e.end_step is not None
    assert e.tcpa_start_nd == pytest.approx(20.0) and e.range_start_L == pytest.approx(40.0)
    assert {c.name for c in e.checks} >= {"8(d) safe distance", "16 early and substantial", "8(b) readily apparent",
                                          "14 no turn to port", "14 alters to starboard", "14 port to port"}
    assert all(c.ok for c in e.checks), e.to_dict()
    assert e.verdict == compliance.VERDICT_COMPLIANT and e.violations == () and e.severity == 0.0
    d = e.to_dict()
    assert {"own", "target", "situation", "start_s", "cpa_s", "min_range_m", "verdict", "violations"} <= set(d)
    assert d["own"] == "own" and d["situation"] == "head-on" and d["cpa_s"] > d["start_s"]


def test_head_on_port_turn_is_a_violation():
    n = 120
    own = run(turn(n, 0, [(2, -40)]), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (40, 0))
    e = only(record(own, tgt))
    assert e.situation == "head-on" and rules(e) == {"14"}
    assert e.check("14 no turn to port").ok is False
    assert "starboard to starboard" in e.check("14 port to port").reason
    assert e.verdict == compliance.VERDICT_VIOLATION
    v = e.to_dict()["violations"]
    assert all(set(x) == {"rule", "severity", "time_s", "reason"} and 0 < x["severity"] <= 1 for x in v)


def test_head_on_resuming_course_after_a_safe_passing_is_not_a_port_turn():
    # 40 deg to starboard at once, then back to 0 deg and beyond (-10 deg) once the passing distance is safe.
    n = 120
    own = run(turn(n, 0, [(1, 40), (45, -10)]), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (40, 0))
    e = only(record(own, tgt))
    assert own[0][45, 1] / L > 8.0  # well clear when the swing back starts
    assert e.check("14 no turn to port").ok is True
    assert e.verdict == compliance.VERDICT_COMPLIANT


@pytest.mark.parametrize("k_turn, stage", [(20, "late"), (45, "too late")])
def test_late_starboard_alteration_is_a_rule_16_violation(k_turn, stage):
    # Head-on at 40 L: turning at sample 20 (range 24 L, TCPA 12 L/U) is late, at sample 45 (TCPA 6.5) too late.
    n = 120
    own = run(turn(n, 0, [(k_turn, 40)]), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (40, 0))
    e = only(record(own, tgt))
    early = e.check("16 early and substantial")
    assert early.ok is False and early.reason.startswith(stage + ":")
    assert "16" in rules(e)
    sev = [v.severity for v in e.violations if v.rule == "16"][0]
    assert (0.3 <= sev <= 0.5) if stage == "late" else sev == 0.6


# ---- crossing -------------------------------------------------------------------------------------------------

def test_give_way_crossing_ahead_of_the_stand_on_ship():
    # Target from starboard heading west; own ship at 1.5 U keeps its course and crosses the target's track
    # 6.7 L ahead of it.
    n = 100
    own = run(np.zeros(n), 1.5, (0, 0))
    tgt = run(np.full(n, 270.0), 1.0, (20, 20))
    e = only(record(own, tgt))
    assert e.situation == "crossing-give-way"
    ahead = e.check("15 does not cross ahead")
    assert ahead.ok is False and f"{20 - 20 / 1.5 - 0.5:.1f} L ahead of its bow" in ahead.reason
    # The passing itself is at the preferred distance, so no action was needed (Rule 16 kept); crossing ahead is
    # still what Rule 15 asks to avoid.
    assert rules(e) == {"15"} and e.check("16 early and substantial").ok is True


def test_a_crossing_through_the_hull_is_judged_the_same_however_the_heading_is_written():
    # Both ships hold course into a collision at (10, 0): own ship's track crosses the other's hull, which is a
    # contact (8(d)), not a "crossing ahead" decided by the rounding of the heading's representation.
    n = 100
    own = run(np.zeros(n), 1.0, (0, 0))
    verdicts = []
    for heading in (270.0, -90.0):
        e = only(record(own, run(np.full(n, heading), 1.0, (10, 10))))
        verdicts.append((e.situation, e.verdict, rules(e)))
    assert verdicts[0] == verdicts[1]
    assert "15" not in verdicts[0][2] and "8(d)" in verdicts[0][2]


def test_give_way_early_starboard_turn_passing_astern_is_compliant():
    n = 200
    own = run(turn(n, 0, [(2, 60)]), 1.0, (0, 0))
    tgt = run(np.full(n, 270.0), 1.0, (20, 20))
    e = only(record(own, tgt))
    assert e.situation == "crossing-give-way"
    assert all(c.ok for c in e.checks), e.to_dict()
    assert e.check("15 does not cross ahead").ok is True


def test_give_way_turning_to_port_is_a_violation():
    n = 200
    own = run(turn(n, 0, [(2, -45)]), 1.0, (0, 0))
    tgt = run(np.full(n, 270.0), 1.0, (20, 20))
    e = only(record(own, tgt))
    assert e.check("15 no turn to port").ok is False and "15" in rules(e)


def test_stand_on_holding_course_while_the_give_way_ship_acts():
    n = 200
    own = run(np.zeros(n), 1.0, (0, 0))
    tgt = run(turn(n, 90, [(2, 150)]), 1.0, (20, -20))  # give-way ship turns to starboard early
    e = only(record(own, tgt))
    assert e.situation == "crossing-stand-on"
    assert e.check("17(a)(i) keeps course and speed").ok is True and e.verdict == compliance.VERDICT_COMPLIANT


def test_stand_on_altering_early_is_a_violation():
    n = 200
    own = run(turn(n, 0, [(2, 30)]), 1.0, (0, 0))
    tgt = run(np.full(n, 90.0), 1.0, (20, -20))
    e = only(record(own, tgt))
    hold = e.check("17(a)(i) keeps course and speed")
    assert e.situation == "crossing-stand-on" and hold.ok is False and "still expected to act" in hold.reason


def test_stand_on_may_act_once_the_give_way_ship_fails_to_act():
    # The give-way ship holds its collision course; own ship stands on until TCPA ~ 6 L/U, then turns to
    # starboard (Rule 17(a)(ii)); turning to port instead breaks Rule 17(c).
    n = 200
    tgt = run(np.full(n, 90.0), 1.0, (20, -20))
    e = only(record(run(turn(n, 0, [(47, 60)]), 1.0, (0, 0)), tgt))
    assert e.check("17(a)(i) keeps course and speed").ok is True and "17(a)(ii)" in e.check(
        "17(a)(i) keeps course and speed").reason
    assert e.check("17(c) no port turn for a vessel to port").ok is True
    port = only(record(run(turn(n, 0, [(47, -60)]), 1.0, (0, 0)), tgt))
    assert "17(c)" in rules(port)


def test_stand_on_holding_into_a_collision_breaks_rule_17b():
    n = 100
    own = run(np.zeros(n), 1.0, (0, 0))
    tgt = run(np.full(n, 90.0), 1.0, (20, -20))
    e = only(record(own, tgt))
    assert rules(e) == {"8(d)", "17(b)"} and e.severity == 1.0
    assert e.min_clearance_L == 0.0


# ---- overtaking -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("offset_L, ok", [(6.0, True), (1.5, False)])
def test_overtaking_keeps_clear(offset_L, ok):
    n = 120
    own = run(np.zeros(n), 1.0, (0, 0))
    tgt = run(np.zeros(n), 0.5, (10, offset_L))
    e = only(record(own, tgt))
    assert e.situation == "overtaking"
    assert e.check("13 keeps out of the way").ok is ok
    assert offset_L <= e.min_range_m / L <= np.hypot(offset_L, 0.075)


def test_being_overtaken_holds_course():
    n = 120
    own = run(np.zeros(n), 0.5, (10, 3))
    tgt = run(np.zeros(n), 1.0, (0, 0))
    e = only(record(own, tgt))
    assert e.situation == "being-overtaken" and e.check("17(a)(i) keeps course and speed").ok is True


# ---- the judge, the windows, the tracks ---------------------------------------------------------------------------

def test_both_ships_are_judged_with_complementary_situations():
    n = 200
    rec = record(run(turn(n, 0, [(2, 60)]), 1.0, (0, 0)), run(np.full(n, 270.0), 1.0, (20, 20)))
    tracks = from_record(rec)
    assert from_record(rec) is tracks  # cached on the record
    both = judge(tracks)
    assert [(e.own, e.target, e.situation) for e in both] == [("own", "target", "crossing-give-way"),
                                                              ("target", "own", "crossing-stand-on")]
    assert [e.to_dict() for e in judge(tracks, "own")] == [e.to_dict() for e in encounters(rec, "own")]
    with pytest.raises(ValueError, match="no track named 'nobody'"):
        judge(tracks, "nobody")
    with pytest.raises(ValueError, match="unique"):
        judge([tracks[0], tracks[0]])


def test_from_record_keeps_the_contact_sample_with_the_arrival_velocity():
    n = 60
    own = run(np.zeros(n), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (20, 0))
    rec = record(own, tgt)
    rec2 = record_from_tracks(t_s=rec.t_s, position_m=rec.position_m, velocity_mps=rec.velocity_mps,
                              heading_rad=rec.heading_rad, names=["own", "target"], agents=["own"],
                              routes_m={"own": [(0, 0), (200 * L, 0)]},
                              endings={"own": {"end": "collision", "step": 30, "collisions": ["target"]}})
    tr = from_record(rec2)[0]
    assert tr.present[:31].all() and not tr.present[31:].any()
    assert np.array_equal(tr.vel_mps[30], tr.vel_mps[29]) and np.any(tr.vel_mps[30] != 0.0)
    assert rec2.velocity_mps[30, 0].tolist() == [0.0, 0.0]  # the record itself is left alone
    assert tr.beam_m == pytest.approx(KCS.beam_m) and tr.length_m == KCS.length_m


def test_windows_do_not_end_on_a_brief_divergence():
    t = np.arange(40) * 1.0
    tcpa = np.ones(40)
    tcpa[10:12] = -1.0  # two samples diverging, then closing again
    tcpa[25:] = -1.0
    code = np.where(tcpa > 0, 3, 0)  # the risk gate needs TCPA > 0
    assert compliance._windows(code, tcpa, t, hold_s=5.0) == [(0, 25)]
    assert compliance._windows(code, tcpa, t, hold_s=1.0) == [(0, 10), (12, 25)]
    code[:] = 0
    assert compliance._windows(code, tcpa, t, hold_s=5.0) == []


def test_zigzag_filter_counts_reversals_above_the_hysteresis():
    h = np.radians([0, 10, 20, 30, 20, 10, 12, 10, 25, 30, 29])
    assert compliance._zigzag_reversals(h, np.radians(5.0)) == [3, 5]  # the first sample of the trough
    assert compliance._zigzag_reversals(h, np.radians(25.0)) == []


def test_params_and_records_are_validated_and_versioned():
    with pytest.raises(ValueError):
        ComplianceParams(turn_detect_deg=30.0, apparent_course_change_deg=20.0)
    with pytest.raises(ValueError):
        ComplianceParams(hold_speed_change=1.5)
    with pytest.raises(ValueError):
        ComplianceParams(late_range_L=30.0)
    d = ComplianceParams().as_dict()
    assert d["version"] == "2" and d["colregs"]["version"] == "2" and d["bands"]["preferred_L"] == 4.0
    with pytest.raises(ValueError, match="unknown rule"):
        compliance.Violation("99", 0.5, 0.0, "x")
    with pytest.raises(ValueError, match="severity"):
        compliance.Violation("14", 0.0, 0.0, "x")


def test_circle_targets_are_not_judged_by_default():
    n = 120
    own = run(np.zeros(n), 1.0, (0, 0))
    tgt = run(np.full(n, 180.0), 1.0, (40, 0))
    pos = np.stack([own[0], tgt[0]], axis=1)
    rec = record_from_tracks(t_s=np.arange(n) * DT, position_m=pos, velocity_mps=np.stack([own[1], tgt[1]], 1),
                             heading_rad=np.stack([own[2], tgt[2]], 1), names=["own", "obstacle"], agents=["own"],
                             routes_m={"own": [(0, 0), (200 * L, 0)]}, radius_m=[None, 0.5 * L])
    assert encounters(rec, "own") == []
    assert [e.situation for e in encounters(rec, "own", ComplianceParams(judge_circle_targets=True))] == ["head-on"]


# ---- Imazu ------------------------------------------------------------------------------------------------------

HO, GW, SO, OT = "head-on", "crossing-give-way", "crossing-stand-on", "overtaking"
IMAZU_LABELS = {
    1: [HO], 2: [GW], 3: [OT], 4: [SO], 5: [HO, GW], 6: [GW, GW], 7: [OT, GW], 8: [HO, GW], 9: [GW, GW],
    10: [GW, SO], 11: [SO, GW], 12: [GW, GW], 13: [HO, SO, SO], 14: [GW, GW, GW], 15: [OT, GW, GW], 16: [SO, SO, GW],
    17: [OT, SO, GW], 18: [GW, GW, GW], 19: [SO, GW, GW], 20: [OT, GW, GW], 21: [GW, SO, GW], 22: [OT, GW, GW],
}  # reference/guidance_colregs.md, the Imazu table (Sawada, Sato & Majima 2021, Table 4)


def straight_record(instance, n=3):
    """The scenario's ships sailing straight from their initial states for n samples."""
    ships = [run(np.full(n, np.degrees(v.psi_rad)), v.speed_mps / U, (v.x_m / L, v.y_m / L))
             for v in instance.vessels]
    return record(*ships, names=[v.name for v in instance.vessels])


@pytest.mark.parametrize("case", sorted(IMAZU_LABELS))
def test_imazu_roles_at_the_start(case):
    inst = scenario.load(f"imazu-{case:02d}-v1").sample(0)
    found = encounters(straight_record(inst), "own")
    assert all(e.start_step == 0 for e in found)
    targets = [v.name for v in inst.vessels if v.name != "own"]
    assert [e.target for e in found] == targets
    assert [e.situation for e in found] == IMAZU_LABELS[case]


@pytest.fixture(scope="module")
def hold_rudder_imazu_13():
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy

    return run_episode("imazu-13-v1", load_policy("hold-rudder"), 0)


def test_imazu_real_episode_classified_at_its_first_sample(hold_rudder_imazu_13):
    rec = hold_rudder_imazu_13
    found = encounters(rec, "own")
    first = [e for e in found if e.start_step == 0]
    assert [e.situation for e in first] == IMAZU_LABELS[13]
    # Holding course: the stand-on duties are kept, the head-on duty (alter to starboard) is not.
    by_target = {e.target: e for e in first}
    assert "14" in by_target["target1"].rules_violated
    assert by_target["target2"].check("17(a)(i) keeps course and speed").ok is True


# ---- real head-on records ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def head_on_records():
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy

    return {name: run_episode("head-on-v1", load_policy(name), 0) for name in ("los-pid", "sbmpc")}


def test_los_pid_head_on_collides_or_violates(head_on_records):
    (r,) = evaluate_record(head_on_records["los-pid"])
    ho = [e for e in r.colreg if e["situation"] == "head-on"]
    assert len(ho) == 1
    assert r.collision or ho[0]["verdict"] == "violation"
    assert "14" in {v["rule"] for v in ho[0]["violations"]}  # LOS-PID keeps its track: no alteration at all
    assert r.colreg_violations >= 1


def test_sbmpc_head_on_alters_to_starboard_early_and_passes_port_to_port(head_on_records):
    (r,) = evaluate_record(head_on_records["sbmpc"])
    assert not r.collision and r.success
    ho = [e for e in r.colreg if e["situation"] == "head-on"]
    assert len(ho) == 1 and ho[0]["finished"]
    checks = {c["name"]: c["ok"] for c in ho[0]["checks"]}
    assert checks["14 alters to starboard"] is True
    assert checks["16 early and substantial"] is True
    assert checks["14 port to port"] is True
