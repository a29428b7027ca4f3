"""The encounter-rich generators (issue 13): deterministic per seed, their meetings actually meet, and the
free-water share is what the file asks for."""

import math

import numpy as np
import pytest

from marinetraffic import scenario
from marinetraffic.scenario import generate
from marinetraffic.sim.vessels import KCS

L, U = KCS.length_m, KCS.design_speed_mps
N = 2000
DYNAMIC = generate.EncounterDynamic(length_m=L, speed_mps=U, turn_time_s=3.5 * L / U, timing_spread=0.05)
COLREGS = generate.ColregsEncounter(length_m=L, speed_mps=U, target_avoid=("sbmpc", "none", "port-turn"),
                                    target_avoid_weights=(2.0, 1.0, 1.0), aim_offset_m=0.1 * L)


def _draws(fn, params, seed=7, n=N):
    rng = np.random.default_rng(seed)
    return [fn(rng, params) for _ in range(n)]


ENCOUNTERS = _draws(generate.encounter_dynamic, DYNAMIC)
HULLS = _draws(generate.colregs_encounter, COLREGS)


def _own_on_route(own, t_s: float, p: generate.EncounterDynamic) -> np.ndarray:
    """Where the idealised own ship is at ``t_s``: still turning (at the origin) for the turn time, then sailing
    the route at its speed."""
    goal = own.route_m[-1]
    turn = math.atan2(goal[1], goal[0])
    along = max(0.0, t_s - abs(turn) * p.turn_time_s) * own.speed_mps
    return goal / np.hypot(*goal) * along


def _position(v, t_s: float) -> np.ndarray:
    return np.array([v.x_m, v.y_m]) + v.speed_mps * t_s * np.array([math.cos(v.psi_rad), math.sin(v.psi_rad)])


def test_encounter_dynamic_obstacles_meet_the_own_ship_on_its_route_at_the_drawn_time():
    checked = 0
    for g in ENCOUNTERS:
        own, obstacles = g.vessels[0], g.vessels[1:]
        assert len(obstacles) == len(g.notes["meetings"])
        for ob, meeting in zip(obstacles, g.notes["meetings"]):
            t = meeting["time_s"]
            gap = np.hypot(*(_position(ob, t) - _own_on_route(own, t, DYNAMIC)))
            # The drawn time is the idealised arrival time scaled by at most the timing spread, so the own ship is
            # within that fraction of its run from the meeting point; the obstacle is there within the aim offset.
            run = np.hypot(*meeting["point_m"])
            assert np.hypot(*(_position(ob, t) - np.array(meeting["point_m"]))) <= DYNAMIC.aim_offset_m + 1e-6
            assert gap <= DYNAMIC.aim_offset_m + DYNAMIC.timing_spread * t * U + 1e-6
            assert run >= DYNAMIC.meeting_fraction[0] * DYNAMIC.distance_m[0] - 1e-6
            checked += 1
    assert checked > N


def test_encounter_dynamic_undisturbed_cpa_is_within_the_aim_offset_without_timing_spread():
    p = generate.EncounterDynamic(length_m=L, speed_mps=U, turn_time_s=3.5 * L / U, timing_spread=0.0,
                                  free_water_probability=0.0)
    for g in _draws(generate.encounter_dynamic, p, seed=11, n=300):
        own = g.vessels[0]
        for ob, meeting in zip(g.vessels[1:], g.notes["meetings"]):
            t = meeting["time_s"]
            assert np.hypot(*(_position(ob, t) - _own_on_route(own, t, p))) <= p.aim_offset_m + 1e-6
            assert abs(meeting["offset_m"]) <= p.aim_offset_m


def test_encounter_dynamic_obstacles_are_circles_clear_of_the_start_and_of_each_other():
    for g in ENCOUNTERS:
        placed = g.vessels[1:]
        assert 0 <= len(placed) <= DYNAMIC.count[1]
        for i, ob in enumerate(placed):
            assert ob.control == "constant" and ob.radius_m is not None
            assert DYNAMIC.obstacle_radius_m[0] <= ob.radius_m <= DYNAMIC.obstacle_radius_m[1]
            assert DYNAMIC.obstacle_speed_mps[0] <= ob.speed_mps <= DYNAMIC.obstacle_speed_mps[1]
            assert math.hypot(ob.x_m, ob.y_m) - ob.radius_m >= DYNAMIC.start_range_m - 1e-6
            for other in placed[i + 1:]:
                assert math.hypot(ob.x_m - other.x_m, ob.y_m - other.y_m) > ob.radius_m + other.radius_m


def test_encounter_dynamic_meetings_are_apart_along_the_route():
    for g in ENCOUNTERS:
        runs = sorted(np.hypot(*m["point_m"]) for m in g.notes["meetings"])
        assert all(b - a >= DYNAMIC.meeting_gap_m - 1e-6 for a, b in zip(runs, runs[1:]))


def test_encounter_dynamic_free_water_share():
    free = np.mean([len(g.vessels) == 1 for g in ENCOUNTERS])
    p = DYNAMIC.free_water_probability
    assert free == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / N))
    assert all(g.notes["count"] == 0 for g in ENCOUNTERS if len(g.vessels) == 1)


def test_encounter_dynamic_is_deterministic_per_seed():
    a = _draws(generate.encounter_dynamic, DYNAMIC, seed=3, n=50)
    b = _draws(generate.encounter_dynamic, DYNAMIC, seed=3, n=50)
    c = _draws(generate.encounter_dynamic, DYNAMIC, seed=4, n=50)
    key = lambda draws: [(v.x_m, v.y_m, v.psi_rad, v.speed_mps, v.radius_m) for g in draws for v in g.vessels]
    assert key(a) == key(b) and key(a) != key(c)


def test_colregs_encounter_targets_meet_the_own_ship_at_the_drawn_time():
    for g in HULLS:
        own, target = g.vessels
        t = g.notes["time_s"]
        own_at = np.array([own.speed_mps * t, 0.0])
        assert np.hypot(*(_position(target, t) - own_at)) <= COLREGS.aim_offset_m + 1e-6
        assert target.control == "autopilot" and target.radius_m is None
        assert math.hypot(target.x_m, target.y_m) >= COLREGS.start_separation_m


@pytest.mark.parametrize("situation", generate.SITUATIONS)
def test_colregs_encounter_situations_have_their_geometry(situation):
    p = generate.ColregsEncounter(length_m=L, speed_mps=U, situations=(situation,))
    for g in _draws(generate.colregs_encounter, p, seed=5, n=200):
        own, target = g.vessels
        relative = math.degrees(target.psi_rad) % 360.0
        bearing = math.degrees(math.atan2(target.y_m, target.x_m))  # from the own ship (heading 0)
        ratio = target.speed_mps / U
        (c_lo, c_hi), (s_lo, s_hi) = generate.SITUATION_GEOMETRY[situation]
        assert s_lo - 1e-9 <= ratio <= s_hi + 1e-9
        assert (relative - c_lo % 360.0) % 360.0 <= (c_hi - c_lo) + 1e-6
        if situation == "head-on":
            assert abs(bearing) < 10
        elif situation == "crossing-give-way":
            assert bearing > 0  # starts to starboard
        elif situation == "crossing-stand-on":
            assert bearing < 0  # starts to port
        elif situation == "overtaking":
            # Rule 13: the own ship comes up from more than 22.5 deg abaft the target's beam
            from_target = math.degrees(math.atan2(-target.y_m, -target.x_m) - target.psi_rad)
            assert abs((from_target + 180.0) % 360.0 - 180.0) > 112.5 and target.x_m > 0
        else:
            assert abs(bearing) > 112.5 and target.x_m < 0  # astern, abaft the own ship's beam


def test_colregs_encounter_target_behaviour_follows_the_weights():
    share = {m: np.mean([g.notes["target_avoid"] == m for g in HULLS]) for m in COLREGS.target_avoid}
    for model, weight in zip(COLREGS.target_avoid, COLREGS.target_avoid_weights):
        expected = weight / sum(COLREGS.target_avoid_weights)
        assert share[model] == pytest.approx(expected, abs=4 * math.sqrt(expected * (1 - expected) / N))
    assert all(g.vessels[1].avoid_model == g.notes["target_avoid"] for g in HULLS)


def test_paper_static_free_water_keeps_the_paper_draw_when_off():
    base = generate.PaperStatic(length_m=L, speed_mps=U)
    free = generate.PaperStatic(length_m=L, speed_mps=U, free_water_probability=0.3,
                                free_water_distance_m=(8 * L, 30 * L))
    a = _draws(generate.paper_static, base, seed=9, n=200)
    b = _draws(generate.paper_static, generate.PaperStatic(length_m=L, speed_mps=U, free_water_probability=0.0),
               seed=9, n=200)
    assert [g.circles for g in a] == [g.circles for g in b]
    c = _draws(generate.paper_static, free, seed=9, n=N)
    share = np.mean([not g.circles for g in c])
    assert share == pytest.approx(0.3, abs=4 * math.sqrt(0.21 / N))
    far = [np.hypot(*g.vessels[0].route_m[-1]) / L for g in c if not g.circles]
    assert max(far) > 18 and min(far) >= 8 and max(far) <= 30


LIBRARY_FILES = ("encounter-dynamic-v1", "encounters-random-v1", "head-on-random-v1", "crossing-give-way-random-v1",
                 "crossing-stand-on-random-v1", "overtaking-random-v1", "being-overtaken-random-v1")


@pytest.mark.parametrize("scenario_id", LIBRARY_FILES)
def test_library_files_compile_deterministically(scenario_id):
    s = scenario.load(scenario_id)
    first = s.sample(123)
    again = s.sample(123)
    other = s.sample(124)
    pose = lambda inst: [(v.name, v.x_m, v.y_m, v.psi_rad, v.speed_mps, v.avoid_model) for v in inst.vessels]
    assert pose(first) == pose(again) and pose(first) != pose(other)
    assert s.spec.format_version == 2


def test_encounter_dynamic_file_keeps_the_papers_setting():
    inst = scenario.load("encounter-dynamic-v1").sample(5)
    assert inst.termination.waypoint_acceptance == "paper" and inst.termination.max_steps == 160
    assert all(v.radius_m is not None for v in inst.vessels[1:])


def test_colregs_generator_errors_name_the_generator(tmp_path):
    path = tmp_path / "bad-weights-v1.yaml"
    path.write_text("format_version: 2\nid: bad-weights-v1\ndescription: x\ngenerator:\n  colregs-encounter:\n"
                    "    target_avoid: [none, sbmpc]\n    target_avoid_weights: [1]\n")
    with pytest.raises(scenario.ScenarioError) as info:
        scenario.load(path).sample(0)
    assert "target_avoid_weights" in str(info.value) and "generator" in str(info.value)
