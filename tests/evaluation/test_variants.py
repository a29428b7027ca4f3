"""Scenario variants (held-out suites): a rotation of the whole scene leaves the physics alone (a rotated episode is
the original rotated, in calm water and in current and wind), it turns everything that has a position or a
direction, a variant keeps every pair's COLREG situation at t = 0, keeps its perturbations within their bounds and
never mirrors, and follows from (salt, suite, scenario, index) alone."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from marinetraffic import scenario
from marinetraffic.evaluation.golden import MIXED_SCENARIO
from marinetraffic.evaluation.record import run_episode
from marinetraffic.evaluation.suites import load_suite
from marinetraffic.policies import load_policy
from marinetraffic.scenario import compiled as c
from marinetraffic.scenario import variants

HELDOUT = load_suite("heldout-v2")
FIXED = [e.scenario_id for e in HELDOUT.entries if e.variants is not None]
SALT = "a-made-up-test-salt"


class _Fixed:
    """One compiled instance as a scenario the env takes."""

    def __init__(self, instance):
        self.instance, self.id, self.eval_seeds = instance, instance.id, ()

    def sample(self, seed=None):
        return self.instance


def _turn(xy, angle, pivot):
    xy = np.asarray(xy, dtype=float)
    d = xy - np.asarray(pivot)
    cos, sin = math.cos(angle), math.sin(angle)
    return np.stack([pivot[0] + d[..., 0] * cos - d[..., 1] * sin, pivot[1] + d[..., 0] * sin + d[..., 1] * cos], -1)


def _wrapped(a):
    return np.abs(np.angle(np.exp(1j * np.asarray(a))))


@pytest.mark.parametrize("scenario_id, policy, weather", [
    ("head-on-v1", "hold-rudder", False),      # an open-loop turn: the dynamics alone
    ("head-on-v1", "los-pid", False),          # closed loop: guidance reads only relative quantities
    ("head-on-v1", "los-pid", True),           # a current and a wind, which must turn with the scene
    ("narrow-channel-v1", "los-pid", False),   # land, a current, four agents and a collision
])
def test_a_rotated_episode_is_the_original_rotated(scenario_id, policy, weather):
    instance = scenario.load(scenario_id).sample(0)
    if weather:
        instance = replace(instance, current_mps=(0.3, -0.4), wind=c.WindSpec(12.0, 1.0, gusts=False, seed=0))
    angle, pivot = 1.234, (100.0, -50.0)
    options = {"rudder_deg": 5.0} if policy == "hold-rudder" else {}
    original = run_episode(_Fixed(instance), load_policy(policy, **options), 0)
    turned = run_episode(_Fixed(variants.rotate(instance, angle, pivot)), load_policy(policy, **options), 0)
    assert turned.position_m.shape == original.position_m.shape
    assert np.nanmax(np.abs(turned.position_m - _turn(original.position_m, angle, pivot))) < 1e-6  # m
    assert np.nanmax(_wrapped(turned.heading_rad - original.heading_rad - angle)) < 1e-9
    assert turned.meta["endings"] == original.meta["endings"]
    assert turned.meta["returns"] == pytest.approx(original.meta["returns"], abs=1e-6)


def test_a_rotation_turns_everything_with_a_position_or_a_direction():
    base = replace(scenario.loads(MIXED_SCENARIO).sample(0), current_mps=(0.5, 0.2),
                   wind=c.WindSpec(10.0, 0.3, False, 0), waves=c.WavesSpec(2.0, 8.0, -1.0, 0),
                   land=(c.PolygonObstacle(c._frozen_array([[50.0, 50.0], [60.0, 50.0], [55.0, 60.0]], (2,)),
                                           "isle"),))
    replayed = scenario.load("replay-crossing-v1").sample(0)
    angle, pivot = 2.0, (10.0, 20.0)
    for inst in (base, replayed):
        out = variants.rotate(inst, angle, pivot)
        for v, w in zip(inst.vessels, out.vessels, strict=True):
            assert np.allclose([w.x_m, w.y_m], _turn([v.x_m, v.y_m], angle, pivot))
            assert _wrapped(w.psi_rad - v.psi_rad - angle) < 1e-12 and w.speed_mps == v.speed_mps
            assert np.allclose(w.route_m, _turn(v.route_m, angle, pivot).reshape(-1, 2))
            if v.replay is not None:
                assert np.allclose(np.stack([w.replay.x_m, w.replay.y_m], 1),
                                   _turn(np.stack([v.replay.x_m, v.replay.y_m], 1), angle, pivot))
                assert np.array_equal(w.replay.t_s, v.replay.t_s)
    out = variants.rotate(base, angle, pivot)
    assert np.allclose([[o.x_m, o.y_m] for o in out.circles], _turn([[o.x_m, o.y_m] for o in base.circles],
                                                                    angle, pivot))
    for before, after in [(base.polygons, out.polygons), (base.land, out.land), ((base.boundary,), (out.boundary,))]:
        for p, q in zip(before, after, strict=True):
            assert np.allclose(q.vertices_m, _turn(p.vertices_m, angle, pivot)) and q.name == p.name
    assert np.allclose(out.current_mps, _turn(base.current_mps, angle, (0.0, 0.0)))
    assert _wrapped(out.wind.from_rad - base.wind.from_rad - angle) < 1e-12
    assert _wrapped(out.waves.from_rad - base.waves.from_rad - angle) < 1e-12
    assert (out.wind.speed_mps, out.waves.hs_m, out.waves.seed) == (base.wind.speed_mps, base.waves.hs_m,
                                                                    base.waves.seed)


def _orientation(instance):
    """Signed areas of every ship triple and of each polygon: a reflection flips their signs."""
    xy = np.array([(v.x_m, v.y_m) for v in instance.vessels])
    signs = [np.sign((xy[j] - xy[i])[0] * (xy[k] - xy[i])[1] - (xy[j] - xy[i])[1] * (xy[k] - xy[i])[0])
             for i in range(len(xy)) for j in range(i + 1, len(xy)) for k in range(j + 1, len(xy))]
    for p in instance.polygons + instance.land:
        v = p.vertices_m
        signs.append(np.sign(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])))
    return signs


@pytest.mark.parametrize("scenario_id", FIXED)
def test_variants_keep_the_situations_and_their_bounds(scenario_id):
    base = scenario.load(scenario_id)
    instance = base.sample(0)
    L = instance.reference_length_m
    reference = variants.situations(instance)
    angles = []
    for episode in [e for e in HELDOUT.episodes(SALT) if e.scenario_id == scenario_id] + \
            [type("E", (), {"seed": k})() for k in range(4)]:
        out, drawn = variants.draw(instance, episode.seed)
        assert variants.situations(out) == reference  # every ordered pair, with its risk gate
        assert variants.starts_valid(out)
        # exactly the drawn perturbation, then a turn (which never mirrors: orientations are kept)
        expected = variants.rotate(variants.perturb(instance, drawn.offsets_m, drawn.speed_factors),
                                   drawn.angle_rad, drawn.pivot_m)
        for w, e in zip(out.vessels, expected.vessels, strict=True):
            assert (w.x_m, w.y_m, w.psi_rad, w.speed_mps) == (e.x_m, e.y_m, e.psi_rad, e.speed_mps)
        assert _orientation(variants.rotate(instance, drawn.angle_rad, drawn.pivot_m)) == _orientation(instance)
        assert drawn.perturbed  # every library scenario admits a perturbation
        t_star = drawn.encounter_time_s
        assert (t_star > 0.0) == bool(drawn.risky) and t_star <= 64 * L / instance.reference_speed_mps
        for v, w, (dx, dy), k in zip(instance.vessels, out.vessels, drawn.offsets_m, drawn.speed_factors,
                                     strict=True):
            assert abs(k - 1.0) <= variants.SPEED_FACTOR_SPAN
            if v.replay is not None:
                assert k == 1.0 and w.speed_mps == v.speed_mps
            else:
                assert w.speed_mps == pytest.approx(v.speed_mps * k)
            if v.name in drawn.risky:
                # along the heading, so that sailing straight the ship is at T* where it was: the encounter is kept
                at_t_star = np.array([v.x_m + dx, v.y_m + dy]) + k * v.speed_mps * t_star * np.array(
                    [math.cos(v.psi_rad), math.sin(v.psi_rad)])
                before = np.array([v.x_m, v.y_m]) + v.speed_mps * t_star * np.array(
                    [math.cos(v.psi_rad), math.sin(v.psi_rad)])
                assert np.allclose(at_t_star, before, atol=1e-6)
                assert math.hypot(dx, dy) <= variants.SPEED_FACTOR_SPAN * v.speed_mps * t_star + 1e-9
            else:
                assert math.hypot(dx, dy) <= variants.START_OFFSET_L * L
            assert np.array_equal(w.route_m, variants.rotate(
                replace(instance, vessels=(v,)), drawn.angle_rad, drawn.pivot_m).vessels[0].route_m)  # routes: turned
        angles.append(drawn.angle_rad)
    assert len(set(angles)) == len(angles)  # different keys, different scenes


def test_a_variant_follows_from_salt_suite_scenario_and_index_only():
    a = HELDOUT.episodes(SALT)
    assert a == load_suite("heldout-v2").episodes(SALT)
    b = HELDOUT.episodes(SALT + "!")
    variants_a = [e for e in a if e.variant]
    assert len(variants_a) == len(FIXED) and {e.scenario_id for e in variants_a} == set(FIXED)
    assert not {e.seed for e in variants_a} & {e.seed for e in b if e.variant}
    base = scenario.load("imazu-13-v1")
    key = next(e.seed for e in variants_a if e.scenario_id == "imazu-13-v1")
    first = variants.VariantScenario(base, key).sample(7)
    again = variants.VariantScenario(scenario.load("imazu-13-v1"), key).sample(0)
    for x, y in zip(first.vessels, again.vessels, strict=True):  # a fixed scenario: the env seed plays no part
        assert (x.x_m, x.y_m, x.psi_rad, x.speed_mps) == (y.x_m, y.y_m, y.psi_rad, y.speed_mps)
        assert np.array_equal(x.route_m, y.route_m)
    # another process draws the same variant
    code = ("import json; from marinetraffic import scenario; from marinetraffic.scenario import variants; "
            f"_, v = variants.draw(scenario.load('imazu-13-v1').sample(0), {key}); "
            "print(json.dumps([v.angle_rad, v.offsets_m, v.speed_factors]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    _, drawn = variants.draw(base.sample(0), key)
    assert json.loads(done.stdout) == json.loads(json.dumps([drawn.angle_rad, drawn.offsets_m, drawn.speed_factors]))


def test_bad_keys_are_refused():
    instance = scenario.load("head-on-v1").sample(0)
    for key in (-1, 1.5, True, "3"):
        with pytest.raises(ValueError, match="non-negative integer"):
            variants.draw(instance, key)
