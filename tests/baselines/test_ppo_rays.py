"""A PPO network that senses land through range rays (``--rays K``): the trainer builds its envs with them and feeds
the shaping terms the neighbours columns only, the checkpoint and the policy declare them as observation options,
and every runner (evaluate, check's replays and its policy replays, ``marinetraffic run``) builds the env with them;
a result that leaves them out, or a checkpoint that misdeclares them, is refused with the reason."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.checkpoint import CheckpointError, load_checkpoint, save_checkpoint  # noqa: E402
from marinetraffic.baselines.ppo.policy import PPOPolicy  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, POLICY_CHECKPOINT, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.cli import main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402
from marinetraffic.envs.vector import MarineTrafficVectorEnv, make_vector_env  # noqa: E402
from marinetraffic.evaluation import leaderboard  # noqa: E402
from marinetraffic.evaluation.results import ResultError, parse_result  # noqa: E402
from marinetraffic.policies import PolicyError, env_modes, observation_options  # noqa: E402
from marinetraffic.scenario import load  # noqa: E402

RAYS = 8
NEIGHBOURS_SIZE = len(OWN_NAMES) + 8 * len(NEIGHBOUR_NAMES)
# paper-static (circles) and the islands family (land polygons), both in the compiled kernel; every COLREG and
# clearance term on, so that each one reads the observation
TINY_RAYS = PPOConfig(name="ppo-rays-test", families=(fam.Family("paper-static", "paper-static-v1", 2),
                                                      fam.Family("islands", "islands-v1", 2)),
                      hidden=(8,), num_steps=16, total_steps=128, num_minibatches=2, update_epochs=1,
                      checkpoint_every=2, clearance_weight=200.0, port_turn_weight=20.0,
                      port_alteration_weight=20.0, rays=RAYS)


@pytest.fixture(scope="module")
def ray_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo-rays")
    trainer = Trainer(TINY_RAYS, seed=5, out=out)
    trainer.run()
    return trainer, out


def test_the_trainer_sees_the_rays_and_the_shaping_terms_the_neighbours_columns(ray_run):
    trainer, _ = ray_run
    assert trainer.obs_size == NEIGHBOURS_SIZE + RAYS
    assert trainer.observation_names[-RAYS:] == [f"ray{i}" for i in range(RAYS)]
    assert trainer.env_steps == TINY_RAYS.total_steps
    # the islands family's rays see land: some value below the range (10 L) in the normaliser's mean
    assert float(trainer.obs_rms.mean[-RAYS:].min()) < 10.0
    assert all(np.isfinite(r["value_loss"]) for r in trainer.history)


def test_the_checkpoint_and_the_policy_declare_the_rays(ray_run):
    _, out = ray_run
    ckpt = load_checkpoint(out / POLICY_CHECKPOINT)
    assert ckpt.observation_options == {"rays": RAYS}
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    assert observation_options(policy) == {"rays": RAYS}
    assert env_modes(policy) == {"observation": "neighbours", "action": "continuous-normalised", "rays": RAYS}
    with pytest.raises(ValueError, match=f"trained on {NEIGHBOURS_SIZE + RAYS} observation values"):
        policy.actions(np.zeros((1, NEIGHBOURS_SIZE), dtype=np.float32))  # an env built without them


def test_networks_without_rays_keep_their_checkpoints_and_versions():
    for network in ("ppo", Path(__file__).parent / "data" / "ppo-v4-fd52b25d50.pt"):  # shipped now and before
        ckpt = load_checkpoint(network)
        assert "observation_options" not in ckpt.data and ckpt.observation_options == {}
        assert observation_options(PPOPolicy(network)) == {}
    assert PPOConfig().observation_options == {} and "rays" in PPOConfig().to_dict()


def test_a_result_carries_the_rays_and_check_replays_and_plays_the_network_again(ray_run, tmp_path, capsys):
    _, out = ray_run
    results = tmp_path / "results"
    result = results / "ppo.static-line-1-v1.json"
    code = main(["evaluate", "--policy", "ppo", "--policy-option", f"checkpoint={out / POLICY_CHECKPOINT}",
                 "--scenario", "static-line-1-v1", "--out", str(result), "--backend", "serial", "--no-progress"])
    assert code == 0, capsys.readouterr().err
    data = json.loads(result.read_text())
    assert data["policy"]["observation_options"] == {"rays": RAYS}
    assert leaderboard.check(results, policy_replays=1) == (1, [])

    # the same file without its rays: the package's policy declares them, so check refuses it
    del data["policy"]["observation_options"]
    result.write_text(json.dumps(data))
    _, problems = leaderboard.check(results, policy_replays=0)
    assert problems == [f"{result.name}: policy.observation_options is None, but the package's policy ppo has "
                        f"{{'rays': {RAYS}}}"]


def test_marinetraffic_run_builds_the_env_with_the_rays(ray_run, capsys):
    _, out = ray_run
    code = main(["run", "static-line-1-v1", "--policy", "ppo", "--policy-option",
                 f"checkpoint={out / POLICY_CHECKPOINT}", "--max-steps", "3"])
    assert code == 0, capsys.readouterr().err


def test_observation_options_other_than_the_env_s_are_refused():
    policy = SimpleNamespace(name="mine", observation="neighbours", action="continuous", observation_options={
        "rays": 4, "max_rudder": 10})
    with pytest.raises(PolicyError, match=r"declares observation options \['max_rudder'\], which are not"):
        env_modes(policy)
    assert env_modes(SimpleNamespace(name="plain", observation="paper", action="paper")) == {
        "observation": "paper", "action": "paper"}


def test_a_result_with_unknown_or_empty_observation_options_is_refused():
    with open(leaderboard.leaderboard_folder() / "results" / "los-pid.public-v3.json", encoding="utf-8") as f:
        data = json.load(f)
    for options, reason in (({"max_rudder": 10}, "observation_options.max_rudder"),
                            ({}, "observation_options is empty")):
        data["policy"]["observation_options"] = options
        with pytest.raises(ResultError, match=reason):
            parse_result(json.dumps(data))


@pytest.mark.parametrize("change, reason", [
    (lambda d: d.update(observation_options={"max_rudder": 1}), "'max_rudder', which is not an observation option"),
    (lambda d: d.update(observation_options={"rays": 4}), "the observation names' rays are not ray0..ray3"),
    (lambda d: d.pop("observation_options"), "observation_options declares none"),
    (lambda d: d.update(observation_options=[("rays", 8)]), "must be a dict"),
])
def test_a_checkpoint_that_misdeclares_its_rays_is_refused(ray_run, tmp_path, change, reason):
    _, out = ray_run
    data = torch.load(out / POLICY_CHECKPOINT, weights_only=True)
    change(data)
    save_checkpoint(data, tmp_path / "broken.pt")
    with pytest.raises(CheckpointError, match=reason):
        load_checkpoint(tmp_path / "broken.pt")


def test_ppo_v6_is_ppo_v4_with_the_alteration_term_the_rays_and_two_channel_families():
    v6 = CONFIGS["ppo-v6"]
    assert (v6.rays, v6.port_alteration_weight) == (16, 20.0)
    assert dataclasses.replace(v6, name="ppo-v4", families=fam.MIXTURE_V4, port_alteration_weight=0.0, rays=0) == \
        CONFIGS["ppo-v4"]
    assert fam.MIXTURE_V6[:-2] == fam.MIXTURE_V4  # the earlier families keep their indices and so their seeds
    assert [f.scenario for f in fam.MIXTURE_V6[-2:]] == ["channel-starboard-v1", "channel-port-v1"]
    trained = {f.scenario for config in CONFIGS.values() for f in config.families}  # what some named config trains on
    evaluated = [f.scenario for f in fam.EVALUATED]
    assert set(evaluated) == trained and len(evaluated) == len(trained)  # every trained family, once
    assert PPOConfig.from_dict(v6.to_dict()) == v6


def test_the_channels_bend_both_ways_and_keep_the_own_ship_in_the_starboard_lane():
    for name, sign in (("channel-starboard-v1", 1.0), ("channel-port-v1", -1.0)):
        scenario = load(fam.Family(name, name, 1).resolved())
        for seed in (0, 11, 12345):
            inst = scenario.sample(seed)
            own = next(v for v in inst.vessels if v.name == "own")
            route = np.asarray(own.route_m) / inst.reference_length_m
            assert 0.7 < own.y_m / inst.reference_length_m < 1.7  # ~1.2 L to starboard of the centre line
            assert np.sign(route[-1][1]) == sign  # the leg after the bend runs to that side
            assert len(inst.land) == 2
        env = make_vector_env(2, fam.Family(name, name, 1).resolved(), observation="neighbours",
                              action="continuous-normalised", rays=16)
        assert isinstance(env, MarineTrafficVectorEnv)  # the compiled kernel, not one standard env per copy
        obs, _ = env.reset(seed=[fam.TRAINING_SEED_FLOOR + i for i in range(2)])
        beam = obs[:, NEIGHBOURS_SIZE + 4], obs[:, NEIGHBOURS_SIZE + 12]  # rays 4 and 12: to starboard, to port
        assert np.all(beam[0] < beam[1]) and np.all(beam[0] < 3.0)  # the starboard bank is the nearer, ~1.8 L off


def test_ppo_v12_is_the_speed_run_and_v13_adds_the_rays_and_four_channels_two_with_a_leader():
    assert CONFIGS["ppo-v12"] == dataclasses.replace(CONFIGS["ppo-v11"], name="ppo-v12", clearance_weight=400.0,
                                                     action="rudder+speed")
    assert CONFIGS["ppo-v13"] == dataclasses.replace(CONFIGS["ppo-v12"], name="ppo-v13", rays=16,
                                                     families=fam.MIXTURE_V8)
    assert fam.MIXTURE_V8[:-4] == fam.MIXTURE_V7  # the earlier families keep their indices and so their seeds
    assert [f.scenario for f in fam.MIXTURE_V8[-4:]] == ["channel-starboard-v1", "channel-port-v1",
                                                         "channel-leader-starboard-v1", "channel-leader-port-v1"]
    assert PPOConfig.from_dict(CONFIGS["ppo-v13"].to_dict()) == CONFIGS["ppo-v13"]


def test_the_leader_sails_slower_ahead_in_the_own_lane_of_a_channel_that_bends_its_way():
    for name, sign in (("channel-leader-starboard-v1", 1.0), ("channel-leader-port-v1", -1.0)):
        scenario = load(fam.Family(name, name, 1).resolved())
        for seed in (0, 11, 12345):
            inst = scenario.sample(seed)
            ships = {v.name: v for v in inst.vessels}
            own, leader, L = ships["own"], ships["leader"], inst.reference_length_m
            assert 5.0 <= (leader.x_m - own.x_m) / L <= 11.0 and abs(leader.y_m - own.y_m) / L < 0.5
            assert 0.6 * own.speed_mps < leader.speed_mps < own.speed_mps
            assert own.type == leader.type == "kcs-mmg-standard"  # the speed action reaches below the leader's
            assert np.sign(np.asarray(own.route_m)[-1][1]) == sign and len(inst.land) == 2
        env = make_vector_env(2, fam.Family(name, name, 1).resolved(), observation="neighbours", action="rudder+speed",
                              rays=16)
        assert isinstance(env, MarineTrafficVectorEnv)


def test_bad_ray_counts_are_usage_errors(capsys):
    assert cli_main(["--rays", "-1", "--out", "unused"]) == 2
    assert "--rays must be 0 to 64" in capsys.readouterr().err
    assert dataclasses.replace(TINY_RAYS, rays=0).observation_options == {}
