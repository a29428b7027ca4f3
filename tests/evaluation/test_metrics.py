"""Metrics from episode records (marinetraffic.evaluation.metrics): constructed trajectories with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from marinetraffic.evaluation import metrics
from marinetraffic.evaluation.clearance import DEFAULT_BANDS, PassingBands
from marinetraffic.evaluation.score import ScoreParams
from marinetraffic.evaluation.metrics import DEFAULT_PARAMS, evaluate_record, record_from_tracks
from marinetraffic.evaluation.record import EpisodeRecord
from marinetraffic.gnc.risk import cpa, cpa_relative
from marinetraffic.sim.vessels import KCS

L, U, B = KCS.length_m, KCS.design_speed_mps, KCS.beam_m
T = L / U
DT = 0.3 * T  # the paper's decision interval


def run(heading_deg, speed_U, start_L=(0.0, 0.0)):
    """Positions (m) of a ship sailing the given per-sample headings at the given speeds (straight segments,
    heading and speed held over each interval), and its velocities over ground."""
    psi = np.radians(np.asarray(heading_deg, dtype=float))
    spd = np.broadcast_to(np.asarray(speed_U, dtype=float) * U, psi.shape)
    vel = np.stack([spd * np.cos(psi), spd * np.sin(psi)], axis=1)
    pos = np.zeros((len(psi), 2))
    pos[0] = np.asarray(start_L) * L
    for k in range(1, len(psi)):
        pos[k] = pos[k - 1] + vel[k - 1] * DT
    return pos, vel, psi


def single(pos, vel, psi, route_L, *, end="goal", step=None, rudder=None, collisions=(), legs=None, **kw):
    n = len(psi)
    step = n - 1 if step is None else step
    return record_from_tracks(
        t_s=np.arange(n) * DT, position_m=pos[:, None, :], velocity_mps=vel[:, None, :], heading_rad=psi[:, None],
        names=["own"], agents=["own"], routes_m={"own": np.asarray(route_L, dtype=float) * L},
        rudder_rad=None if rudder is None else np.asarray(rudder)[:, None], legs=legs,
        endings={"own": {"end": end, "step": step, "collisions": list(collisions)}}, **kw)


def test_straight_run_to_the_goal():
    # 0.3 L per sample at 1 U: 65 intervals = 19.5 L, inside the 0.5 L success radius of the waypoint at 20 L.
    pos, vel, psi = run(np.zeros(66), 1.0)
    rec = single(pos, vel, psi, [(0, 0), (20, 0)])
    (r,) = evaluate_record(rec)
    assert r.success and not r.collision and not r.grounding and r.end == "goal"
    assert r.time_to_goal_s == pytest.approx(65 * DT)
    assert r.time_to_goal_nd == pytest.approx(19.5)
    assert r.route_length_L == pytest.approx(20.0)
    assert r.sailed_length_L == pytest.approx(19.5)
    assert r.path_length_ratio == pytest.approx(19.5 / 20.0)
    assert r.route_completion == 1.0
    assert r.path_efficiency == 1.0 and r.time_efficiency == 1.0
    assert r.cross_track_rms_L == pytest.approx(0.0, abs=1e-12)
    assert r.rudder_effort == 0.0 and r.rudder_reversals == 0
    assert r.min_clearance_L is None and r.min_dcpa_L is None and r.near_misses == 0
    assert r.colreg_encounters == 0 and r.colreg_violations == 0
    assert r.score == pytest.approx(100.0)


def test_slow_ship_time_efficiency():
    # Half speed on the track: 130 intervals of 0.15 L reach 19.5 L; the route at design speed takes 20 L/U.
    pos, vel, psi = run(np.zeros(131), 0.5)
    (r,) = evaluate_record(single(pos, vel, psi, [(0, 0), (20, 0)]))
    assert r.time_to_goal_nd == pytest.approx(39.0)
    assert r.time_efficiency == pytest.approx(20.0 / 39.0)
    assert r.score_terms["Q_time"] == pytest.approx(20.0 / 39.0)


def test_oblique_leg_cross_track():
    # Sailing north along y = 1 L on a leg from (0, 1) to (20, 0): the distance to the leg's line grows as
    # x / hypot(20, 1).
    pos, vel, psi = run(np.zeros(41), 1.0, start_L=(0.0, 1.0))
    (r,) = evaluate_record(single(pos, vel, psi, [(0, 1), (20, 0)], end="time_limit"))
    x = pos[:, 0] / L
    assert r.cross_track_rms_L == pytest.approx(np.sqrt(np.mean((x / math.hypot(20, 1)) ** 2)), rel=1e-9)


def test_constant_offset_rms_is_the_offset():
    pos, vel, psi = run(np.zeros(41), 1.0, start_L=(0.0, 1.0))
    rec = single(pos, vel, psi, [(0, 0), (20, 0)], end="time_limit")
    (r,) = evaluate_record(rec)
    assert r.cross_track_rms_L == pytest.approx(1.0)
    # time-out at x = 12 L, 1 L off the waypoint's line: completion = (20 - |(20, 0) - (12, 1)|) / 20
    assert r.end == "time_limit" and not r.success and r.time_to_goal_s is None
    left = math.hypot(20 - 12.0, 1.0)
    assert r.route_completion == pytest.approx((20 - left) / 20)
    assert r.score_terms["R"] == pytest.approx((20 - left) / 20)
    # A failure is graded in the failure band: failure_cap x R x Q (Q < 1 here: 1 L off the track).
    cap = DEFAULT_PARAMS.score.failure_cap
    assert r.score_terms["B"] == pytest.approx(cap * r.route_completion * r.score_terms["Q"])
    assert r.score == pytest.approx(100 * r.score_terms["B"])


def test_legs_of_a_square_route_and_completion():
    # Two legs: north 10 L, then east 10 L.  The ship sails exactly the route; it stops 4 L into the second leg.
    heading = [0.0] * 34 + [90.0] * 14  # 33 intervals north (9.9 L), then east
    pos, vel, psi = run(heading, 1.0)
    route = [(0, 0), (10, 0), (10, 10)]
    rec = single(pos, vel, psi, route, end="time_limit")
    (r,) = evaluate_record(rec)
    legs = rec.leg[:, 0]
    assert legs[0] == 0 and legs[-1] == 1  # switched inside the 0.5 L waypoint radius
    end = pos[-1] / L
    assert r.route_completion == pytest.approx((10 + 10 - math.hypot(*(np.array([10, 10]) - end))) / 20)
    # On leg 0 the distance is |y| (0 here), on leg 1 it is |x - 10 L|: the switch at 9.6 L leaves 0.4 L, then
    # the ship turns at 9.9 L and runs 0.1 L off the second leg.
    xy = pos / L
    expected = np.where(legs == 0, np.abs(xy[:, 1]), np.abs(xy[:, 0] - 10.0))
    assert legs.tolist().index(1) == 32
    assert r.cross_track_rms_L == pytest.approx(np.sqrt(np.mean(expected ** 2)), rel=1e-9)


def test_rudder_that_reverses_three_times():
    # Rudder at half the KCS max rate (2.5 deg/s, 14 deg per interval) up two intervals, down four, up four,
    # down two to 0, holding three intervals after each sweep (the holds, below the dead band, must not reset
    # the count): 12 moving intervals at half rate, 12 holding.
    step = 0.5 * KCS.rudder_rate_max_radps * DT
    seq = [0]
    for goal in (2, -2, 2, 0):
        while seq[-1] != goal:
            seq.append(seq[-1] + (1 if goal > seq[-1] else -1))
        seq += [seq[-1]] * 3
    seq = [q * step for q in seq]
    rudder = np.array(seq)
    n = len(rudder)
    pos, vel, psi = run(np.zeros(n), 1.0)
    (r,) = evaluate_record(single(pos, vel, psi, [(0, 0), (100, 0)], end="time_limit", rudder=rudder))
    assert r.rudder_reversals == 3
    assert n == 25
    assert r.rudder_effort == pytest.approx(0.5 * 12 / 24)
    assert r.score_terms["Q_rudder"] == pytest.approx(0.75)


def test_known_passing_distance_hull_clearance_dcpa_and_near_miss():
    # Reciprocal courses 3 L apart (centre to centre), abeam exactly at sample 20.
    n = 41
    own = run(np.zeros(n), 1.0, start_L=(0.0, 0.0))
    tgt = run(np.full(n, 180.0), 1.0, start_L=(12.0, 3.0))  # meets own abeam at x = 6 L after 20 samples
    rec = two_ships(own, tgt)
    (r,) = evaluate_record(rec)
    assert r.min_dcpa_L == pytest.approx(3.0)
    assert r.min_clearance_L == pytest.approx((3 * L - B) / L)  # side by side: beam/2 + beam/2 between centres
    assert r.min_clearance_by_body_L == {"target": pytest.approx((3 * L - B) / L)}
    assert r.near_misses == 0
    # 2.86 L: in the "acceptable" band, credit linear from 0.8 at 2 L to 1 at 4 L
    assert r.score_terms["P_clearance"] == pytest.approx(0.8 + 0.2 * (r.min_clearance_L - 2.0) / 2.0)

    # The same at 0.8 L: one near miss (one approach, however many samples it lasts below 1 L).
    tgt = run(np.full(n, 180.0), 1.0, start_L=(12.0, 0.8))
    (r,) = evaluate_record(two_ships(own, tgt))
    assert r.min_clearance_L == pytest.approx((0.8 * L - B) / L)
    assert r.near_misses == 1
    assert r.score_terms["P_near_miss"] == pytest.approx(0.6)
    assert r.score_terms["P_clearance"] == pytest.approx(0.25 + 0.25 * r.min_clearance_L)  # near-miss band


def two_ships(own, tgt, *, own_end=None, target_radius=None, circles=()):
    (p0, v0, h0), (p1, v1, h1) = own, tgt
    n = len(h0)
    return record_from_tracks(
        t_s=np.arange(n) * DT, position_m=np.stack([p0, p1], axis=1), velocity_mps=np.stack([v0, v1], axis=1),
        heading_rad=np.stack([h0, h1], axis=1), names=["own", "target"], agents=["own"],
        routes_m={"own": np.array([p0[0], p0[0] + 100 * L * np.array([1.0, 0.0])])},
        endings={"own": own_end or {"end": "time_limit", "step": n - 1, "collisions": []}},
        radius_m=[None, target_radius], circles=circles)


def test_count_approaches_encounters_not_steps():
    d = np.array([3.0, 0.9, 0.8, 1.2, 0.9, np.nan, 2.0, 0.5, 0.7])
    # below at 0.9 (count 1), 1.2 does not re-arm (< 1.5), 2.0 re-arms, 0.5 counts again
    assert metrics._count_approaches(d, 1.0, 1.5) == 2
    assert metrics._count_approaches(d, 1.0, 1.0) == 3  # re-armed by 1.2 as well


def test_static_circle_distance_and_dcpa():
    # A static circle of radius 1 L centred 4 L to starboard of the track, abeam at 10 L.
    n = 50
    pos, vel, psi = run(np.zeros(n), 1.0)
    rec = single(pos, vel, psi, [(0, 0), (100, 0)], end="time_limit", circles=[(10 * L, 4 * L, 1 * L)])
    (r,) = evaluate_record(rec)
    assert r.min_dcpa_L == pytest.approx(3.0)  # 4 L from the centre, less the radius
    # Hull side at B/2 to starboard; the closest point of the circle is 3 L from the track.
    assert r.min_clearance_by_body_L["circle[0]"] == pytest.approx((3 * L - B / 2) / L, abs=2e-3)


def test_collision_and_grounding_endings():
    pos, vel, psi = run(np.zeros(21), 1.0)
    hit = {"type": "collision", "with": "target", "kind": "ship", "moving": True}
    (r,) = evaluate_record(single(pos, vel, psi, [(0, 0), (20, 0)], end="collision", collisions=[hit]))
    assert r.collision and not r.grounding and r.collided_with == ["target"]
    assert r.score == 0.0 and r.score_terms["G"] == 0.0
    land = {"type": "collision", "with": "land", "kind": "land", "moving": False}
    (r,) = evaluate_record(single(pos, vel, psi, [(0, 0), (20, 0)], end="collision", collisions=[land]))
    assert r.grounding and not r.collision and r.score == 0.0


def test_agent_leaves_the_water_at_its_ending():
    # Ended at step 30 of 60: later samples (frozen pose) must not count for sailed length or time.
    pos, vel, psi = run(np.zeros(61), 1.0)
    pos[31:] = pos[30]
    rec = single(pos, vel, psi, [(0, 0), (9.5, 0)], end="goal", step=30)
    (r,) = evaluate_record(rec)
    assert r.time_to_goal_s == pytest.approx(30 * DT)
    assert r.sailed_length_L == pytest.approx(9.0)
    assert not rec.active[30, 0] and rec.active[29, 0]


def test_rows_are_json_and_survive_a_saved_record(tmp_path):
    n = 41
    own = run(np.zeros(n), 1.0)
    tgt = run(np.full(n, 180.0), 1.0, start_L=(12.0, 0.5))
    rec = two_ships(own, tgt)
    rows = [r.to_dict() for r in evaluate_record(rec)]
    text = json.dumps(rows, allow_nan=False)
    again = EpisodeRecord.load(rec.save(tmp_path / "e.npz"))
    assert json.dumps([r.to_dict() for r in evaluate_record(again)], allow_nan=False) == text
    row = rows[0]
    for key in ("agent", "scenario_id", "family", "seed", "end", "success", "collision", "grounding", "collided_with",
                "min_clearance_L", "min_clearance_by_body_L", "min_dcpa_L", "time_to_goal_s", "path_length_ratio",
                "cross_track_rms_L", "encounter_share", "violation_severities",
                "rudder_effort", "rudder_reversals", "near_misses", "colreg_encounters", "colreg_violations", "colreg",
                "score", "score_terms", "score_version", "metrics_version", "traffic_contacts", "scenario_fault"):
        assert key in row
    assert row["score_version"] == metrics.SCORE_VERSION == "2" and row["metrics_version"] == "3"
    assert row["traffic_contacts"] == 0 and row["scenario_fault"] is False
    assert "min_distance_L" not in row and "min_distance_by_body_L" not in row


def test_params_are_validated():
    with pytest.raises(TypeError):  # the near-miss threshold belongs to the passing bands, not to the metrics
        metrics.EvaluationParams(near_miss_L=0.0)
    assert metrics.EvaluationParams().near_miss_L == DEFAULT_BANDS.near_miss_L
    with pytest.raises(ValueError):
        metrics.EvaluationParams(near_miss_rearm=0.5)
    assert metrics.EvaluationParams().as_dict()["compliance"]["colregs"]["version"] == "2"


# ---- CPA through marinetraffic.gnc.risk ----------------------------------------------------------------------

finite = dict(allow_nan=False, allow_infinity=False)
xy = st.tuples(st.floats(-30.0, 30.0, **finite), st.floats(-30.0, 30.0, **finite))


@settings(max_examples=40, deadline=None)
@given(xy, xy, st.floats(-180.0, 180.0, **finite), st.floats(-180.0, 180.0, **finite),
       st.floats(0.3, 1.5, **finite), st.floats(0.3, 1.5, **finite))
def test_min_dcpa_is_the_same_seen_from_either_ship(start_a, start_b, course_a, course_b, speed_a, speed_b):
    # Two KCS on straight tracks, both agents: A's smallest DCPA against B is B's against A.
    a = run(np.full(30, course_a), speed_a, start_L=start_a)
    b = run(np.full(30, course_b), speed_b, start_L=start_b)
    rec = record_from_tracks(
        t_s=np.arange(30) * DT, position_m=np.stack([a[0], b[0]], axis=1), velocity_mps=np.stack([a[1], b[1]], axis=1),
        heading_rad=np.stack([a[2], b[2]], axis=1), names=["a", "b"], agents=["a", "b"],
        routes_m={"a": a[0][[0, -1]], "b": b[0][[0, -1]]},
        endings={n: {"end": "time_limit", "step": 29, "collisions": []} for n in "ab"})
    ra, rb = evaluate_record(rec)
    if ra.min_dcpa_L is None:
        assert rb.min_dcpa_L is None
    else:
        assert ra.min_dcpa_L == pytest.approx(rb.min_dcpa_L, rel=1e-12, abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(
    arrays(np.float64, (n, 2), elements=st.floats(-1e4, 1e4, **finite)),
    arrays(np.float64, (n, 2), elements=st.floats(-15.0, 15.0, **finite)))))
def test_cpa_relative_is_the_pairwise_cpa_elementwise_and_symmetric(rel):
    p, v = rel
    dcpa, tcpa = cpa_relative(p, v)
    d_pair, t_pair = cpa(np.zeros_like(p), np.zeros_like(v), p, v)  # (n, n): the diagonal is the element pairs
    assert np.array_equal(dcpa, np.diag(d_pair)) and np.array_equal(tcpa, np.diag(t_pair))
    d_ba, t_ba = cpa_relative(-p, -v)  # A seen from B
    assert np.array_equal(t_ba, tcpa)
    np.testing.assert_allclose(d_ba, dcpa, rtol=1e-12, atol=1e-9)
    assert cpa_relative(p[0], v[0])[0].shape == ()


def test_static_bodies_are_named_as_the_env_names_them():
    from marinetraffic.evaluation import clearance
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy
    from marinetraffic.scenario import load

    scenario = load("square-v1")
    record = run_episode(scenario, load_policy("los-pid"), 0)
    assert record.static_names == list(scenario.sample(0).static_names) == ["side-1", "side-2", "side-3", "side-4"]
    (r,) = evaluate_record(record)
    assert set(r.min_clearance_by_body_L) == set(record.static_names)
    # One measurement: the paper table's minimum clearance is the metrics' minimum distance, to the same body.
    nearest = clearance.min_clearance(record, r.agent)
    assert nearest.distance_m / L == pytest.approx(r.min_clearance_L, rel=1e-12)
    assert r.min_clearance_by_body_L[nearest.body] == pytest.approx(r.min_clearance_L, rel=1e-12)
    # A record that does not carry the names (an older file) falls back to the unnamed form of the same rule.
    meta = {k: v for k, v in record.meta.items() if k != "static_names"}
    older = EpisodeRecord(**{**{f: getattr(record, f) for f in EpisodeRecord.__dataclass_fields__
                                if f != "_cache"}, "meta": meta})
    assert older.static_names == ["circle[0]", "circle[1]", "circle[2]", "circle[3]"]


# ---- v2: encounter windows, severities, the bands' near-miss edge ---------------------------------------------

class FakeEncounter:
    """Stands in for a compliance EncounterResult: the metrics read only these attributes."""

    def __init__(self, start_step, end_step, verdict="compliant", severity=0.0, target="target"):
        self.start_step, self.end_step, self.verdict, self.severity, self.target = (start_step, end_step, verdict,
                                                                                     severity, target)

    def to_dict(self):
        return {"target": self.target, "situation": "head-on", "verdict": self.verdict,
                "start_step": self.start_step, "end_step": self.end_step}


def detour():
    """North along the track at 1 U; between samples 20 and 40 the ship sails 2 L off to starboard (a side step
    out at 45 deg, straight on, and back), then on along the track to a time limit at sample 70."""
    heading = [0.0] * 20 + [45.0] * 10 + [0.0] * 4 + [-45.0] * 10 + [0.0] * 27
    return run(heading, 1.0)


def test_tracking_and_efficiency_are_measured_outside_the_encounter_windows(monkeypatch):
    pos, vel, psi = detour()
    rec = single(pos, vel, psi, [(0, 0), (100, 0)], end="time_limit")
    (plain,) = evaluate_record(rec)
    assert plain.colreg_encounters == 0 and plain.encounter_share == 0.0
    off = np.abs(pos[:, 1]) / L
    assert plain.cross_track_rms_L == pytest.approx(np.sqrt(np.mean(off ** 2)), rel=1e-9)
    assert plain.path_efficiency < 0.95

    # The same track with an encounter window over the side step: tracking only sees the samples outside it,
    # where the ship is on the track, and the detour's extra length is not charged.
    window = FakeEncounter(19, 45)
    monkeypatch.setattr(metrics, "encounters", lambda record, agent, params: [window])
    (r,) = evaluate_record(rec)
    outside = np.ones(len(psi), dtype=bool)
    outside[19:46] = False
    assert r.encounter_share == pytest.approx(27 / 71)
    assert r.cross_track_rms_L == pytest.approx(np.sqrt(np.mean(off[outside] ** 2)), abs=1e-12)
    assert r.cross_track_rms_L < 1e-9 < plain.cross_track_rms_L
    assert r.path_efficiency == pytest.approx(1.0) and r.time_efficiency == pytest.approx(1.0)
    assert r.score_terms["Q_tracking"] > plain.score_terms["Q_tracking"]
    assert r.route_completion == plain.route_completion  # progress over the whole episode, windows or not
    assert r.colreg[0]["min_clearance_L"] is None  # no such body in this record

    # An unfinished encounter runs to the end: nothing is outside after its start.
    monkeypatch.setattr(metrics, "encounters", lambda record, agent, params: [FakeEncounter(19, None)])
    (u,) = evaluate_record(rec)
    assert u.encounter_share == pytest.approx(52 / 71)
    assert u.cross_track_rms_L == pytest.approx(0.0, abs=1e-12)


def test_windows_and_efficiency_helpers():
    inside = metrics._in_windows([FakeEncounter(2, 3), FakeEncounter(6, None)], 8)
    assert inside.tolist() == [False, False, True, True, False, False, True, True, True]
    assert metrics._efficiencies(np.zeros(0), np.zeros(0), np.zeros(0), 1.0) == (1.0, 1.0)  # nothing to measure
    assert metrics._efficiencies(np.zeros(3), np.zeros(3), np.ones(3), 1.0) == (0.0, 0.0)  # not moving
    assert metrics._efficiencies(np.array([1.0, 1.0]), np.array([1.0, 3.0]), np.array([1.0, 3.0]), 2.0) == \
        pytest.approx((0.5, 0.25))


def test_violation_severities_reach_the_score(monkeypatch):
    pos, vel, psi = run(np.zeros(66), 1.0)
    rec = single(pos, vel, psi, [(0, 0), (20, 0)])
    found = [FakeEncounter(5, 20, "violation", 0.2), FakeEncounter(25, 40, "compliant"),
             FakeEncounter(45, 60, "violation", 0.0)]  # a violation with no graded severity counts fully
    monkeypatch.setattr(metrics, "encounters", lambda record, agent, params: found)
    (r,) = evaluate_record(rec)
    assert r.colreg_encounters == 3 and r.colreg_violations == 2 and r.violation_severities == [0.2, 1.0]
    assert r.score_terms["P_colreg"] == pytest.approx(0.7 ** 1.2)
    assert r.score == pytest.approx(100 * 0.7 ** 1.2)  # a straight success otherwise perfect


def test_near_misses_come_from_the_passing_bands():
    n = 41
    own = run(np.zeros(n), 1.0)
    tgt = run(np.full(n, 180.0), 1.0, start_L=(12.0, 0.8))  # 0.66 L of hull clearance abeam
    rec = two_ships(own, tgt)
    assert evaluate_record(rec)[0].near_misses == 1
    tighter = metrics.EvaluationParams(score=ScoreParams(bands=PassingBands(near_miss_L=0.5)))
    assert tighter.near_miss_L == 0.5
    (r,) = evaluate_record(rec, tighter)
    assert r.near_misses == 0 and r.score_terms["P_near_miss"] == 1.0
    assert r.colreg and r.colreg[0]["min_clearance_L"] == pytest.approx(r.min_clearance_L)


def test_encounter_clearance_is_the_compliance_figure_when_it_reports_one(monkeypatch):
    n = 41
    own = run(np.zeros(n), 1.0)
    tgt = run(np.full(n, 180.0), 1.0, start_L=(12.0, 3.0))
    rec = two_ships(own, tgt)

    class Reporting(FakeEncounter):
        def to_dict(self):
            return dict(super().to_dict(), min_clearance_L=1.25)

    monkeypatch.setattr(metrics, "encounters", lambda record, agent, params: [Reporting(0, 40), FakeEncounter(0, 10)])
    (r,) = evaluate_record(rec)
    assert r.colreg[0]["min_clearance_L"] == 1.25  # one owner: compliance's own measurement is kept
    # measured here over samples 0..10 only: the ships are still 6 L apart along the track at sample 10
    d = np.hypot(*(own[0][:11] - tgt[0][:11]).T) / L
    assert r.colreg[1]["min_clearance_L"] > d.min() - 1.01 > r.min_clearance_L  # two hull half-diagonals
