"""Every library scenario loads, samples and renders; the families hold what issue 3 asks for."""

import math

import numpy as np
import pytest

from marinetraffic import scenario
from marinetraffic.viz import scenario_chart
from marinetraffic.scenario import compiled
from marinetraffic.sim.vessels import KCS

LIBRARY = scenario.library()
IDS = [s.id for s in LIBRARY]
L, U = KCS.length_m, KCS.design_speed_mps


def _seeds(s):
    return (s.eval_seeds or (0, 1, 2)) + (7, 12345) if s.is_random else (None,)


def test_library_is_sorted_and_ids_are_unique():
    assert IDS == sorted(IDS)
    assert len(set(IDS)) == len(IDS)


def test_families_are_complete():
    families = {}
    for s in LIBRARY:
        families.setdefault(s.family, []).append(s.id)
    assert set(families) == {"paper", "training", "colregs", "imazu", "multi", "weather", "land"}
    assert {"channel-bend-v1", "harbour-entrance-v1", "island-crossing-v1"} <= set(families["land"])
    assert sorted(families["weather"]) == ["crossing-beam-wind-v1", "head-on-head-seas-v1", "head-on-head-seas-v2",
                                           "square-wind-current-v1", "square-wind-current-v2"]
    assert len(families["imazu"]) == 22
    for needed in ("head-on-v1", "crossing-give-way-v1", "crossing-stand-on-v1", "overtaking-v1",
                   "being-overtaken-v1", "replay-crossing-v1"):
        assert needed in families["colregs"]
    for needed in ("static-line-1-v1", "static-line-2-v1", "static-line-3-v1", "static-path-1-v1",
                   "static-path-2-v1", "square-v1", "dynamic-1-v1", "dynamic-4-v1"):
        assert needed in families["paper"]
    assert {"paper-static-v1", "paper-dynamic-v1", "multi-crossing-v1"} <= set(families["training"])


@pytest.mark.parametrize("s", LIBRARY, ids=IDS)
def test_library_scenario_samples(s, tmp_path):
    assert s.path.stem == s.id and s.path.parent.name == s.family
    if s.is_random:
        assert s.eval_seeds, "randomised library scenarios list default evaluation seeds"
    for seed in _seeds(s):
        inst = s.sample(seed)
        assert isinstance(inst, compiled.ScenarioInstance)
        assert inst.id == s.id and inst.content_hash == s.content_hash
        assert inst.agents and inst.agents == s.agents
        assert inst.dt_s == pytest.approx(0.3 * L / U)  # the paper's decision interval for KCS, 5.59 s
        # The time limit is long enough for every agent's route at its speed (straight-line bound + 20 %).
        # (Traffic routes may run on past the episode on purpose.)
        for v in inst.vessels:
            if v.control == compiled.CONTROL_AGENT:
                path = np.vstack([[v.x_m, v.y_m], v.route_m])
                length = np.sum(np.hypot(*np.diff(path, axis=0).T))
                assert inst.max_steps * inst.dt_s >= 1.2 * length / v.speed_mps, v.name
    out = scenario_chart.render(s.sample(_seeds(s)[0]), tmp_path / f"{s.id}.png", dpi=30, size_in=(4, 3.5))
    assert out.stat().st_size > 1000


def test_random_library_scenarios_differ_between_seeds():
    for s in LIBRARY:
        if s.is_random:
            a, b = s.sample(1), s.sample(2)
            assert a != b or any(x.x_m != y.x_m for x, y in zip(a.vessels, b.vessels)), s.id


def test_imazu_targets_meet_the_origin_at_48_L_over_U():
    for s in LIBRARY:
        if s.family != "imazu":
            continue
        inst = s.sample()
        own = inst.vessels[0]
        assert (own.x_m, own.y_m, own.psi_rad, own.speed_mps) == pytest.approx((-48 * L, 0.0, 0.0, U))
        assert own.route_m[-1] == pytest.approx([48 * L, 0.0])
        assert inst.max_steps * inst.dt_s >= 100 * L / U
        for v in inst.vessels[1:]:
            assert v.control == compiled.CONTROL_CONSTANT
            assert v.speed_mps / U == pytest.approx(1.0) or v.speed_mps / U == pytest.approx(0.7)
            t = 48 * L / U
            x = v.x_m + v.speed_mps * math.cos(v.psi_rad) * t
            y = v.y_m + v.speed_mps * math.sin(v.psi_rad) * t
            assert math.hypot(x, y) < 0.02 * L, (s.id, v.name)


def test_square_test_is_the_papers():
    inst = scenario.load("square-v1").sample()
    own = inst.vessels[0]
    assert (own.x_m, own.y_m, own.psi_rad, own.speed_mps) == pytest.approx((0, 0, 0, U))
    corners = np.vstack([[0, 0], own.route_m]) / L
    assert np.allclose(np.hypot(*np.diff(corners, axis=0).T), 15.0)
    # one obstacle half way along each side
    mids = 0.5 * (corners[1:] + corners[:-1])
    centres = np.array([[c.x_m, c.y_m] for c in inst.circles]) / L
    assert np.allclose(np.sort(mids, axis=0), np.sort(centres, axis=0))


def test_multi_scenarios_are_all_agents_and_the_channel_has_land():
    for name in ("four-way-crossing-v1", "narrow-channel-v1"):
        inst = scenario.load(name).sample()
        assert len(inst.agents) == len(inst.vessels) >= 4
    channel = scenario.load("narrow-channel-v1").sample()
    assert len(channel.land) == 2 and channel.boundary is not None
    assert channel.current_mps == pytest.approx((1852 / 3600, 0.0))


def test_replay_scenario_follows_the_example_track():
    inst = scenario.load("replay-crossing-v1").sample()
    ferry = inst.vessels[1]
    assert ferry.control == compiled.CONTROL_REPLAY and len(ferry.replay.t_s) == 121
    assert ferry.replay.t_s[0] == 0.0 and ferry.replay.t_s[-1] == 1200.0
    # The synthetic track passes about (4600 m, 0) at t = 372 s at 8.5 m/s (see the CSV header).
    x = np.interp(372.0, ferry.replay.t_s, ferry.replay.x_m)
    y = np.interp(372.0, ferry.replay.t_s, ferry.replay.y_m)
    assert math.hypot(x - 4600.0, y) < 15.0
    assert ferry.speed_mps == pytest.approx(8.5, abs=0.3)
