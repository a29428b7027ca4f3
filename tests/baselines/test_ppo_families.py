"""The PPO mixture's generated families for what the board tests (baselines/ppo/scenarios/imazu-like-*.yaml and
islands-v1.yaml): served by the compiled kernel, the Imazu-like geometry (collision courses to one meeting point,
one arrival time) and near-round islands."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.baselines.ppo import families as fam
from marinetraffic.envs.vector import MarineTrafficVectorEnv, make_vector_env
from marinetraffic.scenario import load

NEW = ("imazu-like-1", "imazu-like-2", "imazu-like-3", "islands")
SEEDS = [fam.TRAINING_SEED_FLOOR + 9 * 2 ** 40 + i for i in range(40)]  # training-range seeds


def _family(name):
    return next(f for f in fam.MIXTURE_V4 if f.name == name)


def test_the_v4_mixture_keeps_the_old_families_and_adds_three_local_files():
    assert fam.MIXTURE_V4[:len(fam.MIXTURE)] == fam.MIXTURE  # the old families keep their indices (seeds)
    assert tuple(f.name for f in fam.MIXTURE_V4[len(fam.MIXTURE):]) == NEW
    for name in NEW:
        assert _family(name).resolved().startswith(str(fam.SCENARIO_DIR))
    assert [f.num_envs for f in fam.pilot_families(fam.MIXTURE_V4)] == [max(1, f.num_envs // 4) for f in fam.MIXTURE_V4]
    assert fam.pilot_families(fam.MIXTURE) == fam.PILOT


@pytest.mark.parametrize("name", NEW)
def test_the_new_families_run_in_the_compiled_kernel(name):
    env = make_vector_env(2, _family(name).resolved(), observation="neighbours", action="continuous-normalised")
    assert isinstance(env, MarineTrafficVectorEnv)  # not the stepped fallback (one standard env per copy)
    obs, _ = env.reset(seed=SEEDS[:2])
    assert obs.shape == (2, 63) and np.isfinite(obs).all()


@pytest.mark.parametrize("name, fast, slow", [("imazu-like-1", 1, 0), ("imazu-like-2", 2, 0), ("imazu-like-3", 2, 1)])
def test_imazu_like_targets_are_on_collision_courses_to_one_meeting_point_at_the_own_ships_time(name, fast, slow):
    scenario = load(_family(name).resolved())
    for seed in SEEDS[:20]:
        inst = scenario.sample(seed)
        own, *targets = inst.vessels
        assert len(targets) == fast + slow and math.hypot(own.x_m, own.y_m) / inst.reference_length_m == 48.0
        own_time = math.hypot(own.x_m, own.y_m) / own.speed_mps
        speeds = sorted(round(t.speed_mps / own.speed_mps, 6) for t in targets)
        assert speeds == [0.7] * slow + [1.0] * fast
        for t in targets:
            heading_to_origin = math.atan2(-t.y_m, -t.x_m)
            assert abs(math.remainder(t.psi_rad - heading_to_origin, 2 * math.pi)) < 1e-6  # aimed at the meeting point
            arrival = math.hypot(t.x_m, t.y_m) / t.speed_mps
            assert 0.86 < arrival / own_time < 1.14
            bearing = math.degrees(math.atan2(t.y_m, t.x_m)) % 360.0
            if t.speed_mps == own.speed_mps:  # a 1 U target never starts astern of the meeting point, on own ship
                assert not 155.0 < bearing < 205.0


def test_islands_lie_about_the_route_and_their_bounding_circles_fit_them():
    scenario = load(_family("islands").resolved())
    through = beside = 0
    for seed in SEEDS:
        inst = scenario.sample(seed)
        own = inst.vessels[0]
        L = inst.reference_length_m
        assert len(inst.land) == 2
        for land in inst.land:
            poly = np.asarray(land.vertices_m) / L
            centre = poly.mean(axis=0)
            radius = np.hypot(*(poly - centre).T).max()
            edges = np.roll(poly, -1, axis=0) - poly
            t = np.clip(np.einsum("ij,ij->i", centre - poly, edges) / np.einsum("ij,ij->i", edges, edges), 0, 1)
            inner = np.hypot(*(poly + t[:, None] * edges - centre).T).min()
            assert radius - inner < 1.5  # the observation's circle overstates the island by < 1.5 L (file: 1.37)
            start, end = np.array([own.x_m, own.y_m]) / L, np.asarray(own.route_m[-1]) / L
            d = end - start
            s = np.clip(np.dot(centre - start, d) / np.dot(d, d), 0, 1)
            miss = np.hypot(*(start + s * d - centre))
            through += miss < inner
            beside += miss > radius
    assert through > 0 and beside > 0  # the draw has routes through an island and routes clear of it
