"""Items 5 and 15 of issue 15: every quantity of a scenario file has hard physical and numerical bounds, so that
what validates runs (no NaN, no hang, no crash), and ``scenario validate`` refuses the rest without a traceback."""

from __future__ import annotations

import itertools
import math
import re

import numpy as np
import pytest

import marinetraffic
from marinetraffic.cli import main
from marinetraffic.scenario import ScenarioError, load, loads
from marinetraffic.scenario.compile import vessel_shape
from marinetraffic.scenario.compiled import VesselSpec

OWN = "{name: own, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U, route: [[20 L, 0 L]]}"


def _file(*, top: str = "", own: str = OWN, more: str = "") -> str:
    return (f"format_version: 1\nid: hostile-v1\ndescription: hostile input\n{top}"
            f"vessels:\n  - {own}\n{more}")


def _own(**changes) -> str:
    fields = {"name": "own", "control": "agent", "position": "[0 L, 0 L]", "heading": "0 deg", "speed": "1 U",
              "route": "[[20 L, 0 L]]", **changes}
    return "{" + ", ".join(f"{k}: {v}" for k, v in fields.items()) + "}"


TRAFFIC = "  - {name: t, control: constant, position: [10 L, 10 L], heading: 180 deg, speed: %s}\n"

# (case id, file text, field named by the first problem, a fragment of its message)
HOSTILE = [
    # time: the integrator's work per step and per episode
    ("step-1e9s", _file(top="time: {step: 1e9 s}\n"), "time.step", "out of bounds"),
    ("step-zero", _file(top="time: {step: 0 s}\n"), "time.step", "positive"),
    ("step-negative", _file(top="time: {step: -1 s}\n"), "time.step", "positive"),
    ("substep-1e-9s", _file(top="time: {max_substep: 1e-9 s}\n"), "time.max_substep", "sub-steps per step"),
    ("substep-tiny-long-step", _file(top="time: {step: 600 s, max_substep: 0.0001 L/U}\n"), "time.max_substep",
     "sub-steps per step"),
    ("substep-too-large", _file(top="time: {max_substep: 1 L/U}\n"), "time.max_substep", "out of bounds"),
    ("step-random-huge", _file(top="time: {step: {uniform: [1e5 s, 1e6 s]}}\n"), "time.step", "out of bounds"),
    ("time-limit-steps", _file(top="time: {step: 0.01 s}\ntermination: {time_limit: 1e5 s}\n"),
     "termination.time_limit", "steps"),
    # episode length: strict integers
    ("max-steps-true", _file(top="termination: {max_steps: true}\n"), "termination.max_steps", "integer"),
    ("max-steps-float", _file(top="termination: {max_steps: 2.5}\n"), "termination.max_steps", "integer"),
    ("max-steps-string", _file(top="termination: {max_steps: '10'}\n"), "termination.max_steps", "integer"),
    ("max-steps-zero", _file(top="termination: {max_steps: 0}\n"), "termination.max_steps", "greater than"),
    ("max-steps-huge", _file(top="termination: {max_steps: 10000000}\n"), "termination.max_steps", "less than"),
    # rewards: divisors and exponents
    ("cross-track-zero", _file(top="rewards: {cross_track_scale_L2: 0}\n"), "rewards.cross_track_scale_L2",
     "positive"),
    ("cross-track-negative", _file(top="rewards: {cross_track_scale_L2: -3}\n"), "rewards.cross_track_scale_L2",
     "positive"),
    ("cross-track-tiny", _file(top="rewards: {cross_track_scale_L2: 1.0e-9}\n"), "rewards.cross_track_scale_L2",
     "out of bounds"),
    ("divisor-zero", _file(top="rewards: {distance_divisor_L: 0}\n"), "rewards.distance_divisor_L", "positive"),
    ("course-gain-negative", _file(top="rewards: {course_gain: -50}\n"), "rewards.course_gain", ">= 0"),
    ("course-gain-huge", _file(top="rewards: {course_gain: 1.0e+8}\n"), "rewards.course_gain", "out of bounds"),
    ("goal-1e308", _file(top="rewards: {goal: 1.0e+308}\n"), "rewards.goal", "too large"),
    ("goal-1e7", _file(top="rewards: {goal: 1.0e+7}\n"), "rewards.goal", "out of bounds"),
    ("goal-yaml-1e3", _file(top="rewards: {goal: 1e3}\n"), "rewards.goal", "YAML reads as text"),
    ("collision-uniform-huge", _file(top="rewards: {collision_static: {uniform: [-1.0e+8, 0]}}\n"),
     "rewards.collision_static", "out of bounds"),
    # speeds
    ("speed-10000kn", _file(own=_own(speed="10000 kn")), "vessels[0].speed", "design speed"),
    ("speed-4U", _file(own=_own(speed="4 U")), "vessels[0].speed", "design speed"),
    ("speed-uniform-fast", _file(own=_own(speed="{uniform: [5 U, 6 U]}")), "vessels[0].speed", "design speed"),
    ("speed-constant-fast", _file(more=TRAFFIC % "100 mps"), "vessels[1].speed", "out of bounds"),
    ("speed-negative", _file(own=_own(speed="-1 kn")), "vessels[0].speed", ">= 0"),
    ("current-100kn", _file(top="environment: {current: {speed: 100 kn, towards: 0 deg}}\n"),
     "environment.current.speed", "out of bounds"),
    # coordinates and distances
    ("position-1e308", _file(own=_own(position="[1.0e+308 m, 0 m]")), "vessels[0].position", "too large"),
    ("position-2e6", _file(own=_own(position="[2000000 m, 0 m]")), "vessels[0].position", "out of bounds"),
    ("position-uniform-1.7e308", _file(own=_own(position="[{uniform: [-1.7e+308 m, 1.7e+308 m]}, 0 m]")),
     "vessels[0].position", "too large"),
    ("position-normal-huge-std", _file(own=_own(position="[{normal: [0 m, 1.0e+9 m]}, 0 m]")),
     "vessels[0].position", "out of bounds"),
    ("position-polar-far", _file(own=_own(position="{range: 1.0e+8 m, bearing: 0 deg}")), "vessels[0].position",
     "out of bounds"),
    ("route-1e7", _file(own=_own(route="[[10000000 m, 0 m]]")), "vessels[0].route[0]", "out of bounds"),
    ("heading-1e8deg", _file(own=_own(heading="100000000 deg")), "vessels[0].heading", "out of bounds"),
    ("weights-1.7e308", _file(own=_own(heading="{choice: [0 deg, 90 deg], weights: [1.7e+308, 1.7e+308]}")),
     "vessels[0].heading", "weights"),
    ("weights-huge", _file(own=_own(heading="{choice: [0 deg, 90 deg], weights: [1.0e+10, 1]}")),
     "vessels[0].heading", "weights"),
    ("success-radius-far", _file(top="termination: {success_radius: 1.0e+7 m}\n"), "termination.success_radius",
     "out of bounds"),
    ("safety-radius-far", _file(top="termination: {safety_radius: 2000000 m}\n"), "termination.safety_radius",
     "out of bounds"),
    ("obstacle-radius-far", _file(top="obstacles:\n  - circle: {centre: [10 L, 10 L], radius: 5000000 m}\n"),
     "obstacles[0].circle.radius", "out of bounds"),
    ("obstacle-centre-far", _file(top="obstacles:\n  - circle: {centre: [1.0e+7 m, 0 m], radius: 1 L}\n"),
     "obstacles[0].circle.centre", "out of bounds"),
    ("boundary-far", _file(top="environment: {boundary: [[-1.0e+7 m, -1 L], [1 L, -1 L], [1 L, 1 L]]}\n"),
     "environment.boundary[0]", "out of bounds"),
    ("detection-range-far", _file(top="sensing: {detection_range: 1.0e+8 m}\n"), "sensing.detection_range",
     "out of bounds"),
    ("position-noise-1e308", _file(top="sensing: {position_noise: 1.0e+308 m}\n"), "sensing.position_noise",
     "too large"),
    ("position-noise-1e5", _file(top="sensing: {position_noise: 100000 m}\n"), "sensing.position_noise",
     "out of bounds"),
    ("velocity-noise", _file(top="sensing: {velocity_noise: 1000 mps}\n"), "sensing.velocity_noise",
     "out of bounds"),
    # generators
    ("generator-distance", _file(top="generator:\n  paper-static: {distance: [8 L, 10000000 m]}\n", own=OWN.replace(
        "own", "other")), "generator.paper-static", "above the bound"),
    ("generator-speed", _file(top="generator:\n  paper-static: {speed: 10 U}\n", own=OWN.replace("own", "other")),
     "generator.paper-static", "above the bound"),
    ("generator-obstacle-speed", _file(top="generator:\n  paper-dynamic: {obstacle_speed: [0 kn, 1000 kn]}\n",
                                       own=OWN.replace("own", "other")), "generator.paper-dynamic", "above the bound"),
    ("generator-count-bool", _file(top="generator:\n  paper-dynamic: {count: [true, 4]}\n",
                                   own=OWN.replace("own", "other")), "generator.paper-dynamic.count[0]", "integer"),
    ("generator-fraction", _file(top="generator:\n  paper-static: {line_fraction: [0.2, 7]}\n",
                                 own=OWN.replace("own", "other")), "generator.paper-static", "above the bound"),
    ("generator-arrival", _file(top="generator:\n  multi-crossing: {arrival_time: [1.0e+8 s, 1.0e+9 s]}\n",
                                own=OWN.replace("own", "other")), "generator.multi-crossing", "above the bound"),
    ("generator-multi-count-bool", _file(top="generator:\n  multi-crossing: {count: true}\n",
                                         own=OWN.replace("own", "other")), "generator.multi-crossing.count",
     "integer"),
    ("generator-probability-bool", _file(top="generator:\n  paper-static: {on_line_probability: true}\n",
                                         own=OWN.replace("own", "other")),
     "generator.paper-static.on_line_probability", "number"),
    # seeds
    ("eval-seed-bool", _file(top="eval_seeds: [true]\n"), "eval_seeds[0]", "integer"),
]


@pytest.mark.parametrize("case, text, field, fragment", HOSTILE, ids=[c[0] for c in HOSTILE])
def test_out_of_bounds_files_are_refused_naming_the_field(case, text, field, fragment):
    with pytest.raises(ScenarioError) as info:
        loads(text, None)
    messages = [(p.field, p.message) for p in info.value.problems]
    assert any(f == field and fragment in m for f, m in messages), messages


@pytest.mark.parametrize("case, text, field, fragment", HOSTILE[::4], ids=[c[0] for c in HOSTILE[::4]])
def test_scenario_validate_reports_them_without_a_traceback(tmp_path, capsys, case, text, field, fragment):
    path = tmp_path / "hostile-v1.yaml"
    path.write_text(text)
    code = main(["scenario", "validate", str(path)])
    out = capsys.readouterr()
    assert code == 1 and "Traceback" not in out.out + out.err and field in out.out + out.err


REPLAY = ("  - name: r\n    control: replay\n    track:\n      file: t.csv\n      origin: {lat: %s, lon: %s}\n"
          "      start: %s\n")


@pytest.mark.parametrize("lat, lon, start, field", [
    ("95 deg", "4 deg", "0 s", "vessels[1].track.origin.lat"),
    ("89 deg", "4 deg", "0 s", "vessels[1].track.origin.lat"),
    ("-90 deg", "4 deg", "0 s", "vessels[1].track.origin.lat"),
    ("60 deg", "1000 deg", "0 s", "vessels[1].track.origin.lon"),
    ("60 deg", "4 deg", "1.0e+9 s", "vessels[1].track.start"),
    ("50 deg", "4 deg", "0 s", "vessels[1].track"),  # the track is 1100 km from this origin
])
def test_replay_origins_and_starts_are_bounded(tmp_path, lat, lon, start, field):
    (tmp_path / "t.csv").write_text("t_s,lat_deg,lon_deg\n0,60.02,4.0\n60,60.02,4.01\n")
    with pytest.raises(ScenarioError) as info:
        loads(_file(more=REPLAY % (lat, lon, start)), tmp_path / "hostile-v1.yaml")
    assert field in [p.field for p in info.value.problems], info.value.problems


def test_what_validates_at_the_bounds_runs_without_nan(tmp_path):
    """Every bound at (or next to) its limit at once: the episode runs, observations and rewards are finite."""
    text = _file(top=("time: {step: 60 s, max_substep: 0.25 L/U}\n"
                      "termination: {max_steps: 20, success_radius: 1 L}\n"
                      "environment: {current: {speed: 9 mps, towards: 3000 deg}}\n"
                      "rewards: {cross_track_scale_L2: 0.001, distance_divisor_L: 0.001, course_gain: 1000, "
                      "goal: 1000000, course_amplitude: -1000000}\n"
                      "sensing: {position_noise: 10000 m, velocity_noise: 20 mps}\n"),
                 own=_own(position="[900000 m, -900000 m]", speed="3 U", heading="-3000 deg",
                          route="[[-900000 m, 900000 m]]"),
                 more=TRAFFIC % "40 mps")
    path = tmp_path / "hostile-v1.yaml"
    path.write_text(text)
    env = marinetraffic.parallel_env(str(path))
    observations, _ = env.reset(seed=0)
    steps = 0
    while env.agents:
        observations, rewards, *_ = env.step({a: steps % 5 for a in env.agents})
        steps += 1
        assert all(np.all(np.isfinite(o)) for o in observations.values())
        assert all(math.isfinite(r) for r in rewards.values())
    assert steps >= 1 and np.all(np.isfinite(env.state()))


def _fleet(n: int, spacing_m: float, jitter: np.ndarray) -> str:
    side = int(math.ceil(math.sqrt(n)))
    rows = []
    for k in range(n):
        i, j = divmod(k, side)
        x, y = -(i + 1) * spacing_m + jitter[k, 0], (j - side / 2) * spacing_m + jitter[k, 1]
        rows.append(f"  - {{name: s{k}, control: constant, position: [{x:.3f} m, {y:.3f} m], "
                    f"heading: {jitter[k, 2]:.1f} deg, speed: 0 kn}}\n")
    return "".join(rows)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_broad_phase_finds_exactly_the_overlaps_a_full_pairwise_test_finds(seed):
    rng = np.random.default_rng(seed)
    n = 80
    jitter = np.column_stack([rng.uniform(-120, 120, n), rng.uniform(-120, 120, n), rng.uniform(0, 360, n)])
    text = _file(own=_own(position="[50000 m, 0 m]", route="[[60000 m, 0 m]]"), more=_fleet(n, 200.0, jitter))
    with pytest.raises(ScenarioError) as info:
        loads(text, None)
    pattern = re.compile(r"the start of '(s\d+)' overlaps the start of '(s\d+)'")
    reported = {pattern.search(p.message).groups() for p in info.value.problems if pattern.search(p.message)}
    side = int(math.ceil(math.sqrt(n)))
    specs = []
    for k in range(n):  # the same ships as _fleet writes them (positions rounded as written)
        i, j = divmod(k, side)
        x = float(f"{-(i + 1) * 200.0 + jitter[k, 0]:.3f}")
        y = float(f"{(j - side / 2) * 200.0 + jitter[k, 1]:.3f}")
        specs.append(VesselSpec(name=f"s{k}", type="kcs", control="constant", x_m=x, y_m=y,
                                psi_rad=math.radians(float(f"{jitter[k, 2]:.1f}")), speed_mps=0.0,
                                route_m=np.zeros((0, 2))))
    shapes = [vessel_shape(v) for v in specs]
    expected = {(f"s{b}", f"s{a}") for a, b in itertools.combinations(range(n), 2) if shapes[a].intersects(shapes[b])}
    assert expected, "the fleet should have some overlaps to find"
    assert reported == expected


def test_a_large_fleet_validates_and_a_fixed_file_is_compiled_once(tmp_path):
    n = 2000
    text = _file(own=_own(position="[50000 m, 0 m]", route="[[60000 m, 0 m]]"),
                 more=_fleet(n, 600.0, np.zeros((n, 3))))
    path = tmp_path / "hostile-v1.yaml"
    path.write_text(text)
    scenario = load(path)
    assert len(scenario.sample().vessels) == n + 1
    assert scenario.sample(5) is scenario.sample(7)  # a fixed file: one immutable instance, no recompile per reset


def test_suite_seeds_stay_below_the_training_floor():
    from marinetraffic.evaluation.suites import TRAINING_SEED_FLOOR, EntrySpec

    for first, count in ((2**62, 1), (2**62 - 5, 10), (2**63, 3)):
        with pytest.raises(ValueError, match="2\\*\\*62"):
            EntrySpec(scenario="paper-static-v1", count=count, first_seed=first)
    EntrySpec(scenario="paper-static-v1", count=10, first_seed=TRAINING_SEED_FLOOR - 10)
