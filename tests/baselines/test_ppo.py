"""The PPO baseline (baselines/ppo): normaliser, trainer smoke run and resume, checkpoint round trip and refusals,
the shipped checkpoint, training seeds disjoint from the suites, and the single-agent multi-crossing generator."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.checkpoint import (FORMAT, SHIPPED_DIR, CheckpointError,  # noqa: E402
                                                    load_checkpoint, save_checkpoint)
from marinetraffic.baselines.ppo.network import ActorCritic, NumpyActor, RunningMeanStd  # noqa: E402
from marinetraffic.baselines.ppo.policy import PPOPolicy  # noqa: E402
from marinetraffic.baselines.ppo.train import (LOG_NAME, POLICY_CHECKPOINT, TRAINING_CHECKPOINT,  # noqa: E402
                                               PPOConfig, Trainer)
from marinetraffic.evaluation import suites  # noqa: E402

# Two fast families (compiled kernel), two copies each, 16-step rollouts: 64 env steps an iteration.
TINY = PPOConfig(name="ppo-test", families=(fam.Family("paper-static", "paper-static-v1", 2),
                                            fam.Family("multi-scripted", "multi-crossing-scripted-v1", 2)),
                 hidden=(8,), num_steps=16, total_steps=256, num_minibatches=2, update_epochs=2,
                 checkpoint_every=2)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("ppo-run")
    trainer = Trainer(TINY, seed=3, out=out)
    before = {k: v.detach().clone() for k, v in trainer.net.state_dict().items()}
    trainer.run()
    return trainer, out, before


# ---- normaliser and network --------------------------------------------------------------------------------------

def test_running_mean_std_matches_the_whole_sample():
    rng = np.random.default_rng(0)
    data = rng.normal(3.0, 2.0, size=(1000, 4))
    rms = RunningMeanStd(4, count=0.0 + 1e-12)
    for chunk in np.array_split(data, 7):
        rms.update(chunk)
    assert np.allclose(rms.mean, data.mean(axis=0), atol=1e-9)
    assert np.allclose(rms.var, data.var(axis=0), rtol=1e-6)
    assert np.abs(rms.normalise(data)).max() <= 10.0


def test_numpy_actor_is_the_torch_mean():
    net = ActorCritic(63, 1, (16, 16))
    x = np.random.default_rng(1).normal(size=(5, 63)).astype(np.float32)
    with torch.no_grad():
        expected = net.actor(torch.from_numpy(x)).numpy()
    assert np.allclose(NumpyActor(net).mean(x), expected, atol=1e-5)


# ---- training ----------------------------------------------------------------------------------------------------

def test_smoke_run_trains_and_writes_its_files(trained):
    trainer, out, before = trained
    assert trainer.env_steps == TINY.total_steps and trainer.iteration == 4
    assert [r["iteration"] for r in trainer.history] == [1, 2, 3, 4]
    after = trainer.net.state_dict()
    assert any(not torch.equal(before[k], after[k]) for k in before), "no parameter changed"
    assert trainer.obs_rms.count > TINY.total_steps  # updated with every observation
    for name in (POLICY_CHECKPOINT, TRAINING_CHECKPOINT, LOG_NAME, "training.png"):
        assert (out / name).stat().st_size > 0
    lines = (out / LOG_NAME).read_text().splitlines()
    assert len(lines) == 1 + 4 and lines[0].startswith("iteration,env_steps")
    assert all(math.isfinite(r["value_loss"]) for r in trainer.history)


def test_policy_checkpoint_round_trip(trained):
    trainer, out, _ = trained
    policy = PPOPolicy(out / POLICY_CHECKPOINT)
    assert (policy.observation, policy.action, policy.privileged) == ("neighbours", "continuous-normalised", False)
    obs = np.random.default_rng(2).normal(size=(6, trainer.obs_size)).astype(np.float32) * 3
    with torch.no_grad():
        expected = trainer.net.actor(torch.from_numpy(trainer.obs_rms.normalise(obs))).numpy().clip(-1, 1)
    assert np.allclose(policy.actions(obs), expected, atol=1e-5)
    with pytest.raises(ValueError, match="trained on 63 observation values"):
        policy.actions(obs[:, :7])


def test_resume_continues_the_run(trained, tmp_path):
    trainer, out, _ = trained
    import shutil

    shutil.copytree(out, tmp_path / "run", dirs_exist_ok=True)
    longer = dataclasses.replace(TINY, total_steps=384)
    resumed = Trainer(longer, seed=3, out=tmp_path / "run", resume=True)
    assert (resumed.iteration, resumed.env_steps, resumed.restart) == (4, 256, 1)
    assert np.array_equal(resumed.obs_rms.mean, trainer.obs_rms.mean)
    resumed.run()
    assert resumed.iteration == 6 and [r["iteration"] for r in resumed.history] == list(range(1, 7))
    assert len((tmp_path / "run" / LOG_NAME).read_text().splitlines()) == 1 + 6


def test_resume_refuses_another_seed_or_settings(trained):
    _, out, _ = trained
    with pytest.raises(CheckpointError, match="seed 3, not 4"):
        Trainer(TINY, seed=4, out=out, resume=True)
    with pytest.raises(CheckpointError, match="other settings"):
        Trainer(dataclasses.replace(TINY, gamma=0.9), seed=3, out=out, resume=True)
    with pytest.raises(CheckpointError, match="policy checkpoint"):
        load_checkpoint(out / POLICY_CHECKPOINT, kind="training")


# ---- refusals ----------------------------------------------------------------------------------------------------

def test_bad_files_are_refused_with_a_reason(trained, tmp_path):
    _, out, _ = trained
    good = (out / POLICY_CHECKPOINT).read_bytes()
    cases = {"empty.pt": (b"", "empty"), "doc.pt": (json.dumps({"format": FORMAT}).encode(), "JSON"),
             "pickle.pt": (b"\x80\x04K\x01.", "not a torch.save zip"),
             "cut.pt": (good[: len(good) // 2], "truncated or corrupt")}
    for name, (content, reason) in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(CheckpointError, match=reason):
            load_checkpoint(tmp_path / name)
    data = torch.load(out / POLICY_CHECKPOINT, weights_only=True)
    for change, reason in ((lambda d: d.update(format="marinetraffic-dqn"), "format is 'marinetraffic-dqn'"),
                           (lambda d: d.update(format_version=99), "format version 99"),
                           (lambda d: d.pop("obs_rms"), "fields missing: obs_rms"),
                           (lambda d: d["model"].update({"log_std": torch.zeros(3)}), r"model.log_std must be"),
                           (lambda d: d["model"]["actor.0.weight"].fill_(math.nan), "non-finite"),
                           (lambda d: d["obs_rms"].update(count=-1.0), "obs_rms")):
        broken = torch.load(out / POLICY_CHECKPOINT, weights_only=True)
        change(broken)
        save_checkpoint(broken, tmp_path / "broken.pt")
        with pytest.raises(CheckpointError, match=reason):
            load_checkpoint(tmp_path / "broken.pt")
    assert data["format"] == FORMAT
    with pytest.raises(CheckpointError, match="neither a file nor a shipped"):
        load_checkpoint(tmp_path / "missing.pt")


def test_a_dqn_checkpoint_is_refused_by_name():
    with pytest.raises(CheckpointError, match="format is 'marinetraffic-dqn'"):
        load_checkpoint(SHIPPED_DIR.parent.parent / "dqn" / "checkpoints" / "dqn-static.pt")


# ---- the shipped policy ------------------------------------------------------------------------------------------

@pytest.mark.skipif(not (SHIPPED_DIR / "ppo.pt").exists(), reason="no shipped checkpoint in this tree")
def test_shipped_checkpoint_loads_and_acts_deterministically():
    import marinetraffic
    from marinetraffic.policies import load_policy

    policy = load_policy("ppo")
    assert (policy.name, policy.observation, policy.action, policy.privileged) == (
        "ppo", "neighbours", "rudder+speed", False)
    assert policy.version.startswith("1+") and policy.version == PPOPolicy("ppo").version
    env = marinetraffic.parallel_env("head-on-v2", observation=policy.observation, action=policy.action)
    obs, infos = env.reset(seed=0)
    first = policy.act(obs, infos)
    again = PPOPolicy("ppo").act(obs, infos)
    assert first.keys() == again.keys() and all(np.array_equal(first[a], again[a]) for a in first)
    action = next(iter(first.values()))
    assert action.shape == (2,) and np.all(np.abs(action) <= 1.0)  # rudder and speed fractions
    obs, *_ = env.step(first)  # the env takes it


# ---- seeds -------------------------------------------------------------------------------------------------------

def test_training_seeds_are_disjoint_from_every_suite_and_the_check_seeds():
    lo = min(fam.family_seed_base(s, f, r) for s in (0, 1023) for f in range(len(fam.MIXTURE)) for r in (0,))
    hi = max(fam.family_seed_base(s, f, r) for s in (0, 1023) for f in range(len(fam.MIXTURE)) for r in (1023,))
    hi += fam.SEEDS_PER_START
    assert lo >= suites.TRAINING_SEED_FLOOR and hi < 2 ** 63
    # starts of different families and restarts never overlap (each start uses fewer than SEEDS_PER_START seeds)
    bases = sorted(fam.family_seed_base(0, f, r) for f in range(len(fam.MIXTURE)) for r in range(4))
    assert all(b - a >= fam.SEEDS_PER_START for a, b in zip(bases, bases[1:]))
    for name in ("public-v3", "heldout-v3"):
        suite = suites.load_suite(name)
        for entry in suite.entries:
            if entry.seeds is not None:
                assert max(entry.seeds) < suites.TRAINING_SEED_FLOOR
            elif suite.split == "public":
                assert entry.first_seed + entry.count <= fam.EVAL_SEED_BASE
    # held-out seeds lie in [10**12, 2 * 10**12) (suites.heldout_seed); the card's check seeds above them
    assert suites.HELDOUT_SEED_BASE + suites.HELDOUT_SEED_SPAN <= fam.EVAL_SEED_BASE
    assert fam.EVAL_SEED_BASE + 10 ** 6 < suites.TRAINING_SEED_FLOOR


def test_every_family_scenario_resolves():
    from marinetraffic.scenario import load

    for f in fam.MIXTURE:
        assert load(f.resolved()).id == f.scenario


# ---- the single-agent multi-crossing generator -------------------------------------------------------------------

def test_multi_crossing_with_one_agent_keeps_the_geometry_of_the_all_agent_draw():
    from marinetraffic.scenario import load

    everyone = load("multi-crossing-v2")
    one = load(str(fam.SCENARIO_DIR / "multi-crossing-avoiding-v1.yaml"))
    for seed in range(5):
        a, b = everyone.sample(seed), one.sample(seed)
        assert [v.control for v in b.vessels] == ["agent", "autopilot", "autopilot", "autopilot"]
        assert all(v.avoid_model in ("sbmpc", "none") for v in b.vessels[1:])
        assert [(v.x_m, v.y_m, v.psi_rad, v.speed_mps) for v in a.vessels] == \
            [(v.x_m, v.y_m, v.psi_rad, v.speed_mps) for v in b.vessels]
    models = [v.avoid_model for s in range(40) for v in one.sample(s).vessels[1:]]
    assert 0.5 < models.count("sbmpc") / len(models) < 0.85  # weights 2:1


def test_multi_crossing_refuses_more_agents_than_ships(tmp_path):
    from marinetraffic.scenario import load

    text = (fam.SCENARIO_DIR / "multi-crossing-scripted-v1.yaml").read_text().replace("agents: 1", "agents: 5")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(Exception, match="agents"):
        load(str(path))
