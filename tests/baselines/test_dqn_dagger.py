"""DAgger-style labels (baselines/dqn/dagger.py, the plan search from a state along an episode, and the label and
initial-policy parts of train.py): labels made in the states a network visits and rebuilt by replay (refused when
tampered with), seed overlaps refused, generation resumed, a short run with labels, and configs without them
untouched (bit for bit)."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import marinetraffic  # noqa: E402
from marinetraffic.baselines import plan_search as ps  # noqa: E402
from marinetraffic.baselines.dqn import config as cfgmod  # noqa: E402
from marinetraffic.baselines.dqn import dagger  # noqa: E402
from marinetraffic.baselines.dqn import demonstrations as demo  # noqa: E402
from marinetraffic.baselines.dqn.checkpoint import CheckpointError, load_checkpoint  # noqa: E402
from marinetraffic.baselines.dqn.policy import DQNPolicy  # noqa: E402
from marinetraffic.baselines.dqn.train import TRAINING_CHECKPOINT, Trainer, episode_seed  # noqa: E402

SCENARIO = "encounter-dynamic-plus-v3.yaml"
RESOLVED = cfgmod.DYNAMIC_PLUS_4.resolved_scenario()
NETWORK = "dqn-dynamic-plus"
# Small and fast: one search round, a label every 64 decisions of every rollout, two expert actions per label.
SETTINGS = dict(every=64, successes=True, label_steps=2, rounds=1, progress=False)


@pytest.fixture(scope="module")
def label_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("labels") / "labels.json"
    data = dagger.generate(NETWORK, SCENARIO, path, seeds=2, **SETTINGS)
    return path, data


def _rewrite(src, dst, change):
    data = json.loads(src.read_text())
    change(data)
    dst.write_text(json.dumps(data))
    return dst


def small(path, **changes):
    values = dict(name="test-dagger", episodes=2, batch_size=16, learning_starts=16, buffer_size=500, sync_every=2,
                  dagger_labels=(str(path),), dagger_share=1.0, demo_pretrain_steps=5, demo_share=0.25,
                  init_policy=NETWORK, init_version=cfgmod.SHIPPED_DYNAMIC_PLUS_VERSION)
    values.update(changes)
    return cfgmod.DYNAMIC_PLUS_4.replace(**values)


# ---- where to label ---------------------------------------------------------------------------------------------

def test_label_points_cover_failures_and_skip_successes_unless_asked():
    assert dagger.label_points(50, "collision", every=16, before_end=(4, 8, 60)) == [0, 16, 32, 42, 46, 48]
    assert dagger.label_points(50, "goal", every=16, before_end=(4,)) == []
    assert dagger.label_points(50, "goal", every=16, before_end=(4,), successes=True) == [0, 16, 32, 48]
    assert dagger.label_points(10, "wandering", every=0, before_end=(3, 10, 11)) == [0, 7]


# ---- the plan search from a state along an episode --------------------------------------------------------------

def test_the_search_without_a_prefix_is_unchanged_and_with_one_continues_the_prefix():
    search = ps.Search(RESOLVED, rounds=1, pick="safest", observation="neighbours")
    # Computed with the search as it was before prefixes existed (commit 7579b2a, rounds=2, won in the first):
    # the same plan, ends and return.
    r = search.run(2**62 + 2**61 + 7)
    assert (r.won, r.plan, r.candidates, r.ends) == (True, "offset -60 deg for 8 steps", 192,
                                                     {"goal": 129, "collision": 62, "wandering": 1, "time_limit": 0})
    assert r.best_return == pytest.approx(-146.90835391094677, abs=1e-9)
    prefix = [2] * 6 + [4] * 4
    res = search.run(2**62 + 2**61 + 7, prefix=prefix)
    assert res.won
    rep = ps.replay(RESOLVED, 2**62 + 2**61 + 7, *res.best, search.action_mode, observation="neighbours",
                    prefix=prefix)
    assert rep["end"] == "goal" and rep["actions"][:10] == prefix and rep["steps"] == len(rep["actions"])
    # Its return in the batched env (prefix included) is the standard env's.
    assert res.best_return == pytest.approx(rep["return"], rel=1e-5)
    with pytest.raises(ValueError, match="leaves nothing"):
        search.run(1, prefix=[2] * search.horizon)


def test_refined_plans_keep_their_length_when_a_prefix_leaves_only_a_few_steps():
    rng = np.random.default_rng(0)
    for horizon in (1, 3, 6):
        elites = ps.random_plans(rng, 4, horizon)
        refined = ps.refined_plans(rng, elites, 32, 0.5)
        assert refined.kind.shape == refined.value.shape == (32, horizon)


# ---- label files ------------------------------------------------------------------------------------------------

def test_labels_are_the_experts_actions_in_the_states_the_network_visited(label_file):
    path, data = label_file
    assert data["seeds_done"] == 2 and data["first_seed"] == dagger.LABEL_SEED_BASE
    labels = dagger.load(str(path))
    assert labels.labels and all(2**62 + 2**61 + 2**60 <= s < 2**63 for s in labels.seeds)
    policy = DQNPolicy(NETWORK)
    for seed in labels.seeds:  # the stored rollout is the network's greedy trajectory
        assert "".join(map(str, dagger.rollout(policy, RESOLVED, seed)["actions"])) == labels.rollouts[seed][0]
    tr = dagger.rebuild(labels, RESOLVED, observation="neighbours", action="paper", max_steps=160)
    assert len(tr) == sum(min(2, lab.steps - lab.start) for lab in labels.labels) and tr.obs.shape[1] == 63
    # The first labelled row of each label is the state the network reached after its first `start` actions, and
    # its action the expert's there.
    env = marinetraffic.parallel_env(RESOLVED, observation="neighbours")
    agent = env.possible_agents[0]
    k = 0
    for lab in labels.labels:
        obs, _ = env.reset(seed=lab.seed)
        for ch in lab.actions[:lab.start]:
            obs, *_ = env.step({agent: int(ch)})
        np.testing.assert_array_equal(tr.obs[k], np.asarray(obs[agent], dtype=np.float32))
        assert tr.action[k] == int(lab.actions[lab.start])
        k += min(2, lab.steps - lab.start)
    assert 0.0 <= dagger.agreement(labels) <= 1.0


def test_a_tampered_or_stale_label_file_is_refused_with_index_seed_and_reason(label_file, tmp_path):
    path, _ = label_file

    def rebuild(p):
        return dagger.rebuild(dagger.load(str(p)), RESOLVED, observation="neighbours", action="paper")

    def flip(data):  # the expert's part of the first label steers to the other side
        e = data["labels"][0]
        e["actions"] = e["actions"][:e["start"]] + "".join(str(4 - int(c)) for c in e["actions"][e["start"]:])

    with pytest.raises(dagger.LabelError, match=r"label 0 \(seed \d+\): the replay ends"):
        rebuild(_rewrite(path, tmp_path / "flip.json", flip))

    def ret(data):
        data["labels"][0]["return"] += 1.0

    with pytest.raises(dagger.LabelError, match=r"label 0 \(seed \d+\): the replay's return"):
        rebuild(_rewrite(path, tmp_path / "ret.json", ret))

    def other_state(data):  # a label whose prefix is not the network's
        e = next(e for e in data["labels"] if e["start"] > 0)
        e["network_action"] = (e["network_action"] + 1) % 5

    with pytest.raises(dagger.LabelError, match="not made in a state the network visited"):
        rebuild(_rewrite(path, tmp_path / "state.json", other_state))

    def rollout_end(data):
        data["rollouts"][0]["end"] = "time_limit"

    with pytest.raises(dagger.LabelError, match=r"rollout of seed \d+: the replay ends"):
        rebuild(_rewrite(path, tmp_path / "end.json", rollout_end))

    def scenario(data):
        data["scenario"] = "encounter-dynamic-v1"

    with pytest.raises(dagger.LabelError, match="made on 'encounter-dynamic-v1'"):
        rebuild(_rewrite(path, tmp_path / "scen.json", scenario))

    def orphan(data):
        data["labels"][0]["seed"] = 5

    with pytest.raises(dagger.LabelError, match=r"labels\[0\]'.seed: seed 5 has no rollout"):
        dagger.load(str(_rewrite(path, tmp_path / "orphan.json", orphan)))
    bad = tmp_path / "bad.json"
    bad.write_text('{\n "format": "marinetraffic-dqn-dagger-labels",\n oops\n}')
    with pytest.raises(dagger.LabelError, match="line 3: not JSON"):
        dagger.load(str(bad))


def test_generation_resumes_where_it_stopped_and_writes_whole_files(label_file, tmp_path):
    path, data = label_file
    assert not list(path.parent.glob(".*.tmp*"))  # written atomically: no temporary file left beside it
    seed1 = data["first_seed"] + 1

    def cut(d):  # the file as it was after the first seed
        d["seeds_done"] = 1
        for part in ("rollouts", "labels"):
            d[part] = [e for e in d[part] if e["seed"] != seed1]
        d["lost"] = [x for x in d["lost"] if x[0] != seed1]

    part = _rewrite(path, tmp_path / "part.json", cut)
    with pytest.raises(dagger.LabelError, match="exists; pass --resume"):
        dagger.generate(NETWORK, SCENARIO, part, seeds=2, **SETTINGS)
    with pytest.raises(dagger.LabelError, match="'label_steps' differs"):
        dagger.generate(NETWORK, SCENARIO, part, seeds=2, resume=True, **{**SETTINGS, "label_steps": 3})
    resumed = dagger.generate(NETWORK, SCENARIO, part, seeds=2, resume=True, **SETTINGS)
    assert resumed["labels"] == data["labels"] and resumed["rollouts"] == data["rollouts"]
    assert resumed["lost"] == data["lost"]


# ---- training with labels ---------------------------------------------------------------------------------------

def test_the_trainer_refuses_label_seeds_shared_with_episodes_demonstrations_or_another_file(label_file, tmp_path):
    path, _ = label_file
    seed0 = json.loads(path.read_text())["rollouts"][0]["seed"]

    def clash(data):
        for part in ("rollouts", "labels"):
            for e in data[part]:
                if e["seed"] == seed0:
                    e["seed"] = episode_seed(0, 1)

    with pytest.raises(dagger.LabelError, match="also episode seeds of run seed 0"):
        Trainer(small(_rewrite(path, tmp_path / "clash.json", clash)), seed=0)
    with pytest.raises(dagger.LabelError, match="also seeds of another label file"):
        Trainer(small(path, dagger_labels=(str(path), str(path))), seed=0)
    # A demonstration set that holds one of the label seeds (a winning label is a winning episode).
    lab = dagger.load(str(path)).labels[0]
    demo_path = tmp_path / "demos.json"
    demo_path.write_text(json.dumps({
        "format": demo.FORMAT, "format_version": demo.FORMAT_VERSION, "scenario": SCENARIO, "action": "paper",
        "lost": [], "episodes": [{"seed": lab.seed, "actions": lab.actions, "steps": lab.steps,
                                  "return": lab.ret}]}))
    with pytest.raises(dagger.LabelError, match="also demonstration seeds"):
        Trainer(small(path, demonstrations=str(demo_path), dagger_share=0.5), seed=0)


def test_a_run_with_labels_starts_from_the_pinned_network_and_pretrains_on_the_labels(label_file, tmp_path):
    path, _ = label_file
    config = small(path)
    trainer = Trainer(config, seed=2, out=tmp_path / "run")
    start = DQNPolicy(NETWORK).checkpoint.data["model"]
    assert all(torch.equal(trainer.q_network.state_dict()[k], start[k]) for k in start)
    assert all(torch.equal(trainer.target_network.state_dict()[k], start[k]) for k in start)
    labels = trainer.demos
    assert isinstance(labels, demo.Transitions) and len(labels) > 0  # labels alone: every demonstration row
    trainer.run()
    assert trainer.pretrain_steps == 5 and trainer.gradient_steps > 5
    saved = load_checkpoint(tmp_path / "run" / TRAINING_CHECKPOINT).config
    assert saved == config and saved.to_dict()["dagger_labels"] == [str(path)]
    with pytest.raises(CheckpointError, match="the config pins 2\\+0000000000"):
        Trainer(config.replace(init_version="2+0000000000"), seed=2)


def test_mixture_draws_the_label_share_of_the_demonstration_rows():
    def rows(n, value):
        return demo.Transitions(np.full((n, 2), value, np.float32), np.zeros(n, np.int64), np.zeros(n, np.float32),
                                np.zeros((n, 2), np.float32), np.zeros(n, np.float32), 1)

    mixed = dagger.Mixture(rows(10, 0.0), rows(5, 1.0), 0.5)
    obs = mixed.sample(np.random.default_rng(0), 8)[0]
    assert len(mixed) == 15 and list(obs[:, 0]) == [0.0] * 4 + [1.0] * 4


# ---- configs without DAgger ---------------------------------------------------------------------------------------

def test_configs_without_labels_serialise_and_train_as_before():
    new = {"dagger_labels", "dagger_share", "init_policy", "init_version"}
    for name, config in cfgmod.CONFIGS.items():
        d = config.to_dict()
        assert cfgmod.DQNConfig.from_dict(d) == config
        if not config.dagger_labels:
            assert not new & set(d), name
    with pytest.raises(ValueError, match="dagger_share needs dagger_labels"):
        cfgmod.PAPER_STATIC.replace(dagger_share=0.5)
    with pytest.raises(ValueError, match="init_policy and init_version go together"):
        cfgmod.PAPER_STATIC.replace(init_policy=NETWORK)
    with pytest.raises(ValueError, match="dagger_share 1"):
        cfgmod.PAPER_STATIC.replace(dagger_labels=("x.json",), dagger_share=0.5, demo_share=0.25)
    # Digests of short runs computed with the trainer before labels existed (commit 7579b2a): bit for bit the same.
    expected = {"static": "5beeadc2f0ef823e", "dynamic-plus-4": "57b5940096eeabf5"}
    for key, digest in expected.items():
        c = cfgmod.get_config(key).replace(episodes=3, batch_size=16, learning_starts=16, buffer_size=500,
                                           sync_every=3)
        t = Trainer(c, seed=3)
        history = t.run()
        assert t.demos is None
        h = hashlib.sha256()
        for _, v in sorted(t.q_network.state_dict().items()):
            h.update(v.numpy().tobytes())
        h.update(json.dumps([[r["loss"], r["return"], r["steps"]] for r in history]).encode())
        assert h.hexdigest()[:16] == digest, key
