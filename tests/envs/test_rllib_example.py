"""The RLlib example (examples/rllib_multi_agent.py): the PettingZoo env through RLlib's own wrapper, a short PPO run
on a local Ray instance, its checkpoint restored and acting in the env.

Marked ``rllib``: RLlib pins an older gymnasium than the project's test environment, so these run in a virtual
environment of their own (``.ci/run``'s second step: ``pip install ".[rllib]"``, ``pytest -m rllib``) and are
skipped wherever ``ray.rllib`` cannot be imported (the main run: ray without its rllib extra has no dm-tree)."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = [pytest.mark.rllib, pytest.mark.slow]
pytest.importorskip("ray.rllib")
pytest.importorskip("torch")

import marinetraffic  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "rllib_multi_agent.py"
SCENARIO = "multi-crossing-v1"
ENDINGS = {"goal", "collision", "wandering", "time_limit"}


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("rllib_multi_agent", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rllib") / "run"
    # Two PPO iterations of 400 env steps with one env runner actor: every agent ship finishes at least one episode
    # (the scenario's time limit is 234 steps), so RLlib reports each ship's return.
    result = subprocess.run([sys.executable, str(EXAMPLE), "--scenario", SCENARIO, "--iterations", "2",
                             "--train-batch", "400", "--epochs", "2", "--num-env-runners", "1", "--num-cpus", "2",
                             "--eval-episodes", "1", "--out", str(out)],
                            capture_output=True, text=True, timeout=600, cwd=out.parent)
    assert result.returncode == 0, result.stderr[-4000:]
    return out, json.loads((out / "report.json").read_text()), result.stdout


def test_wrapper_makes_every_ship_an_rllib_agent_and_ends_the_episode(example):
    from ray.rllib.env.multi_agent_env import MultiAgentEnv

    env = example.make_env({"scenario": SCENARIO, "observation": "neighbours"})
    ships = marinetraffic.parallel_env(SCENARIO).possible_agents
    assert isinstance(env, MultiAgentEnv)
    assert sorted(env.possible_agents) == sorted(ships) and set(env.observation_space.spaces) == set(ships)
    obs, infos = env.reset(seed=3)
    assert set(obs) == set(ships) and all(env.observation_space[a].contains(o) for a, o in obs.items())
    steps, finished = 0, set()
    while True:
        obs, rewards, terminateds, truncateds, infos = env.step({a: 2 for a in obs})  # rudder amidships
        steps += 1
        assert all(math.isfinite(r) for r in rewards.values())
        assert all(set(i) == {"end", "step"} and i["step"] == steps for i in infos.values())
        finished |= {a for a in rewards if terminateds[a] or truncateds[a]}
        if terminateds["__all__"] or truncateds["__all__"]:
            break
        assert obs, "ships left, yet RLlib was not told that the episode is over"
    assert finished == set(ships) and not env.par_env.agents
    assert {i["end"] for i in infos.values()} <= ENDINGS


def test_short_ppo_run_trains_every_ship_with_finite_rewards(run):
    out, report, stdout = run
    ships = marinetraffic.parallel_env(SCENARIO).possible_agents
    assert report["agents"] == ships and len(ships) == 4
    assert report["rllib_agents"] == sorted(ships)  # RLlib's own per-agent returns name the env's ships
    rows = report["iterations"]
    assert [r["iteration"] for r in rows] == [1, 2]
    assert [r["env_steps"] for r in rows] == [400, 800]
    for row in rows:
        assert row["episodes"] >= 1
        assert math.isfinite(row["episode_return_mean"]) and math.isfinite(row["total_loss"])
        assert all(math.isfinite(v) for v in row["agent_returns"].values())
        assert sum(row[f"end_{e}"] for e in ENDINGS) == pytest.approx(1.0)
    with open(out / "iterations.csv", newline="") as fh:
        assert [int(r["env_steps"]) for r in csv.DictReader(fh)] == [400, 800]
    assert (out / "training.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "greedy evaluation of the restored module over 1 episode(s) (4 ship-episodes)" in stdout
    assert sum(report["evaluation"]["ends"].values()) == 4 and set(report["evaluation"]["ends"]) <= ENDINGS


def test_checkpoint_restores_the_trained_module_and_it_steers_every_ship(run, example):
    import torch

    out, report, _ = run
    checkpoint = Path(report["checkpoint"])
    assert (checkpoint / "rllib_checkpoint.json").is_file()
    module = example.load_module(checkpoint)

    # The restored module gives the logits the example computed from its own restore after training.
    env = marinetraffic.parallel_env(SCENARIO, observation="neighbours")
    observations, _ = env.reset(seed=report["probe"]["seed"])
    assert list(observations) == report["probe"]["agents"]
    from ray.rllib.core.columns import Columns

    batch = torch.from_numpy(np.stack([observations[a] for a in observations]).astype(np.float32))
    with torch.no_grad():
        logits = module.forward_inference({Columns.OBS: batch})[Columns.ACTION_DIST_INPUTS].numpy()
    np.testing.assert_allclose(logits, np.array(report["probe"]["logits"]), rtol=1e-6, atol=1e-7)  # float32 rounding

    # A whole episode steered by the restored policy: valid actions for every live ship, every ship finishes.
    ends = {}
    while env.agents:
        actions = example.greedy_actions(module, {a: observations[a] for a in env.agents})
        assert set(actions) == set(env.agents)
        assert all(env.action_space(a).contains(act) for a, act in actions.items())
        observations, rewards, _, _, infos = env.step(actions)
        assert all(math.isfinite(r) for r in rewards.values())
        ends.update({a: i["end"] for a, i in infos.items() if i["end"] is not None})
    assert set(ends) == set(env.possible_agents) and set(ends.values()) <= ENDINGS
