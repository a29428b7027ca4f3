"""The DQN-plus configurations (issue 13): what they change from the improved Table 1 runs is what their deviations
say, and their training variants differ from the evaluation distributions only where documented."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("torch")

import marinetraffic  # noqa: E402
from marinetraffic.baselines.dqn import config as cfgmod  # noqa: E402


@pytest.mark.parametrize("base, plus", [(cfgmod.IMPROVED_STATIC, cfgmod.STATIC_PLUS),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS),
                                        (cfgmod.IMPROVED_STATIC, cfgmod.STATIC_PLUS_2),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS_2),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS_3),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS_4),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS_5),
                                        (cfgmod.IMPROVED_DYNAMIC, cfgmod.DYNAMIC_PLUS_4_9500)])
def test_plus_configs_change_only_documented_fields(base, plus):
    a, b = base.to_dict(), plus.to_dict()
    changed = {k for k in a if a[k] != b[k]}
    allowed = {"name", "scenario", "eval_scenario", "episodes", "epsilon_episodes", "deviations", "observation"}
    assert changed <= allowed
    assert plus.deviations[:3] == base.deviations and len(plus.deviations) > 3
    assert plus.double_dqn and plus.evaluation_scenario != plus.scenario
    assert plus.epsilon(plus.epsilon_episodes - 1) == pytest.approx(plus.epsilon_end)
    # Table 1 itself is untouched.
    assert cfgmod.CONFIGS["static"] is cfgmod.PAPER_STATIC and cfgmod.CONFIGS["dynamic"] is cfgmod.PAPER_DYNAMIC


# config, training safety radius (m: KCS L = 230 m), the reward fields the training variant changes
STATIC_VARIANTS = [(cfgmod.STATIC_PLUS, 230.0, {"collision_static": -400.0}),
                   (cfgmod.STATIC_PLUS_2, 115.0, {"collision_static": -400.0, "cross_track_scale_L2": 2.0})]


@pytest.mark.parametrize("c, safety_m, rewards", STATIC_VARIANTS, ids=["plus", "plus-2"])
def test_static_plus_training_variant_is_the_paper_draw_outside_free_water(c, safety_m, rewards):
    train = marinetraffic.parallel_env(c.resolved_scenario())
    test = marinetraffic.parallel_env(c.evaluation_scenario)
    free = 0
    for seed in range(300):
        train.reset(seed=seed)
        test.reset(seed=seed)
        if not train.instance.circles:
            free += 1
            continue
        # The free-water draw comes first, so an obstacle episode is the paper's draw from the rest of the stream:
        # same kind of obstacle, same ranges.
        ob = train.instance.circles[0]
        assert 0.25 * 230 - 1e-9 <= ob.radius_m <= 230 + 1e-9
    assert 20 <= free <= 75  # 15 % of 300, +-4 sigma
    t = train.instance.termination
    assert t.safety_radius_m == pytest.approx(safety_m) and test.instance.termination.safety_radius_m == 0.0
    assert {n: getattr(train.instance.rewards, n) for n in rewards} == rewards
    rest = [f.name for f in dataclasses.fields(train.instance.rewards) if f.name not in rewards]
    assert all(getattr(train.instance.rewards, n) == getattr(test.instance.rewards, n) for n in rest)


def test_dynamic_plus_trains_on_the_encounter_distribution_with_the_papers_observation():
    c = cfgmod.DYNAMIC_PLUS
    train = marinetraffic.parallel_env(c.resolved_scenario(), observation=c.observation)
    test = marinetraffic.parallel_env(c.evaluation_scenario, observation=c.observation)
    sizes = set()
    for seed in (0, 1, 2, 1_000_003, 2**62 + 9):
        obs_train, _ = train.reset(seed=seed)
        obs_test, _ = test.reset(seed=seed)
        sizes.add(obs_train["own"].shape[0])
        # Same generator, same parameters: the same ships for every seed.
        assert [(v.x_m, v.y_m, v.psi_rad, v.radius_m) for v in train.instance.vessels] == \
            [(v.x_m, v.y_m, v.psi_rad, v.radius_m) for v in test.instance.vessels]
        np.testing.assert_array_equal(obs_train["own"], obs_test["own"])
    assert sizes == {9}
    assert train.instance.termination.safety_radius_m == pytest.approx(230.0)
    assert train.instance.rewards.collision_moving == -400.0 and test.instance.rewards.collision_moving == -200.0


def _assert_same_draws(train, test, size):
    """The training and evaluation scenarios draw the same ships and the same first observation (of ``size``
    values) for the same seed, training seeds included."""
    for seed in (0, 1, 2, 1_000_003, 2**62 + 9):
        obs_train, _ = train.reset(seed=seed)
        obs_test, _ = test.reset(seed=seed)
        assert [(v.x_m, v.y_m, v.psi_rad, v.radius_m) for v in train.instance.vessels] == \
            [(v.x_m, v.y_m, v.psi_rad, v.radius_m) for v in test.instance.vessels]
        assert obs_train["own"].shape == (size,)
        np.testing.assert_array_equal(obs_train["own"], obs_test["own"])


def test_second_dynamic_plus_trains_on_the_encounter_draws_with_the_neighbours_observation():
    c = cfgmod.DYNAMIC_PLUS_2
    assert c.observation == "neighbours"
    train = marinetraffic.parallel_env(c.resolved_scenario(), observation=c.observation)
    test = marinetraffic.parallel_env(c.evaluation_scenario, observation=c.observation)
    # 7 own values and 8 neighbours of 7, whatever the draw holds (free water included).
    _assert_same_draws(train, test, 63)
    assert train.instance.termination.safety_radius_m == pytest.approx(115.0)
    assert test.instance.termination.safety_radius_m == 0.0
    changed = {"collision_static": -400.0, "collision_moving": -400.0, "cross_track_scale_L2": 2.0}
    assert {n: getattr(train.instance.rewards, n) for n in changed} == changed
    rest = [f.name for f in dataclasses.fields(train.instance.rewards) if f.name not in changed]
    assert all(getattr(train.instance.rewards, n) == getattr(test.instance.rewards, n) for n in rest)


# ---- session 8: the static-plus variants, each STATIC_PLUS with the fields its deviations name --------------------

@pytest.mark.parametrize("variant, fields", [(cfgmod.STATIC_PLUS_3, {"scale_observations"}),
                                             (cfgmod.STATIC_PLUS_10K, {"episodes"}),
                                             (cfgmod.STATIC_PLUS_4, {"scenario"}),
                                             (cfgmod.STATIC_PLUS_4_10K, {"scenario", "episodes"}),
                                             (cfgmod.STATIC_PLUS_8K, {"episodes"})],
                         ids=["plus-3", "plus-10k", "plus-4", "plus-4-10k", "plus-8k"])
def test_session8_static_variants_change_only_their_documented_fields(variant, fields):
    a, b = cfgmod.STATIC_PLUS.to_dict(), variant.to_dict()
    assert {k for k in a if a[k] != b[k]} == fields | {"deviations"}
    assert variant.name == "dqn-static-plus" and variant.evaluation_scenario == cfgmod.PAPER_STATIC_SCENARIO
    assert len(variant.deviations) >= len(cfgmod.STATIC_PLUS.deviations)
    # epsilon_episodes is fixed, so the first episodes of any of these runs do not depend on the total
    assert variant.epsilon_episodes == 3_500 and variant.epsilon(3_499) == pytest.approx(variant.epsilon_end)


def test_plus_v3_draws_obstacles_up_to_fig6_case_two_and_keeps_the_rest_of_plus_v1():
    v1 = marinetraffic.parallel_env(cfgmod.STATIC_PLUS.resolved_scenario())
    v3 = marinetraffic.parallel_env(cfgmod.STATIC_PLUS_4.resolved_scenario())
    radii, free = [], 0
    for seed in range(300):
        v3.reset(seed=seed)
        if not v3.instance.circles:
            free += 1
            continue
        radii.append(v3.instance.circles[0].radius_m / 230.0)  # KCS L = 230 m
    assert 20 <= free <= 75  # 15 % of 300, +-4 sigma
    assert min(radii) >= 0.25 - 1e-9 and max(radii) <= 2.5 + 1e-9
    assert sum(r > 1.0 for r in radii) > len(radii) / 2  # 1-2.5 L is 2/3 of the range; v1 never draws one
    v1.reset(seed=0)
    assert v3.instance.termination == v1.instance.termination and v3.instance.rewards == v1.instance.rewards


def test_shipped_static_plus_is_the_checkpoint_its_config_names():
    from marinetraffic.baselines.dqn.checkpoint import load_checkpoint

    ckpt = load_checkpoint("dqn-static-plus", kind="policy")
    assert cfgmod.SHIPPED_POLICIES["static-plus-8k"] == "dqn-static-plus"
    assert "static-plus" not in cfgmod.SHIPPED_POLICIES  # the session-4 network it replaced
    assert ckpt.config == cfgmod.STATIC_PLUS_8K and ckpt.episode == cfgmod.STATIC_PLUS_8K.episodes
    assert ckpt.seed == 1
    # the first 8 000 episodes of a static-plus-10k run: the two differ in the episode count and the words only
    assert cfgmod.STATIC_PLUS_10K.replace(episodes=8_000, deviations=()) == cfgmod.STATIC_PLUS_8K.replace(deviations=())


# session 8: config, observation size, the reward fields its training variant changes (no safety radius in any)
SESSION8_DYNAMIC = [
    (cfgmod.DYNAMIC_PLUS_3, 9, {"collision_static": -400.0, "collision_moving": -400.0, "cross_track_scale_L2": 2.0}),
    (cfgmod.DYNAMIC_PLUS_4, 63, {"collision_static": -400.0, "collision_moving": -400.0, "cross_track_scale_L2": 2.0}),
    (cfgmod.DYNAMIC_PLUS_5, 63, {"collision_static": -400.0, "collision_moving": -400.0, "cross_track_scale_L2": 2.0,
                                 "wandering": -400.0}),
]


@pytest.mark.parametrize("c, size, changed", SESSION8_DYNAMIC, ids=["plus-3", "plus-4", "plus-5"])
def test_session8_dynamic_variants_train_on_the_encounter_draws_without_a_safety_radius(c, size, changed):
    train = marinetraffic.parallel_env(c.resolved_scenario(), observation=c.observation)
    test = marinetraffic.parallel_env(c.evaluation_scenario, observation=c.observation)
    _assert_same_draws(train, test, size)
    assert train.instance.termination.safety_radius_m == 0.0 == test.instance.termination.safety_radius_m
    assert train.instance.termination == test.instance.termination
    assert {n: getattr(train.instance.rewards, n) for n in changed} == changed
    rest = [f.name for f in dataclasses.fields(train.instance.rewards) if f.name not in changed]
    assert all(getattr(train.instance.rewards, n) == getattr(test.instance.rewards, n) for n in rest)


def test_shipped_dynamic_plus_is_the_9500_episode_prefix_of_dynamic_plus_4():
    from marinetraffic.baselines.dqn.checkpoint import load_checkpoint

    c, run = cfgmod.DYNAMIC_PLUS_4_9500, cfgmod.DYNAMIC_PLUS_4
    # Only the episode count and its sentence differ; epsilon is scheduled over a fixed 6 000 episodes, so a
    # 9 500-episode run is the 12 000-episode run's first 9 500 episodes.
    assert c.replace(episodes=run.episodes, deviations=run.deviations) == run
    assert c.deviations[:-1] == run.deviations[:-1] and "9 500" in c.deviations[-1]
    assert c.epsilon_episodes == run.epsilon_episodes == 6_000 and c.episodes % c.sync_every == 0
    ckpt = load_checkpoint("dqn-dynamic-plus", kind="policy")
    assert ckpt.config == c and ckpt.episode == c.episodes and ckpt.seed == 0
    assert cfgmod.SHIPPED_POLICIES["dynamic-plus-4-9500"] == "dqn-dynamic-plus"
    assert "dynamic-plus" not in cfgmod.SHIPPED_POLICIES and cfgmod.CONFIGS["dynamic-plus"] is cfgmod.DYNAMIC_PLUS


def test_session10_dqfd_candidate_is_the_5500_episode_prefix_of_dynamic_plus_dqfd_and_not_shipped():
    c, run = cfgmod.DYNAMIC_PLUS_DQFD_5500, cfgmod.DYNAMIC_PLUS_DQFD
    # Only the episode count and its sentence differ; epsilon is scheduled over a fixed 2 000 episodes.
    assert c.replace(episodes=run.episodes, deviations=run.deviations) == run
    assert c.deviations[:-1] == run.deviations[:-1] and "5 500" in c.deviations[-1]
    assert c.epsilon_episodes == run.epsilon_episodes == 2_000 and c.episodes % c.sync_every == 0
    assert c.demonstrations == "encounter-dynamic-plus-v3.json" and c.demo_share == 0.25
    # measured and kept off the board (the card of dqn-dynamic-plus says why)
    assert "dynamic-plus-dqfd-5500" not in cfgmod.SHIPPED_POLICIES
