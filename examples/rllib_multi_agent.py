"""RLlib PPO on the PettingZoo parallel env: one policy shared by every agent ship, on a local Ray instance or a cluster.

    pip install torch==2.13.0 && pip install 'marinetraffic[rllib]'      # its own virtual environment (see below)
    python examples/rllib_multi_agent.py --scenario multi-crossing-v1 --iterations 200 --num-env-runners 2
    python examples/rllib_multi_agent.py --iterations 2 --train-batch 400 --eval-episodes 1 --out runs/smoke
    python examples/rllib_multi_agent.py --address auto --num-env-runners 64 ...      # on a running Ray cluster

The env is ``marinetraffic.parallel_env(scenario)`` wrapped by RLlib's own PettingZoo wrapper
(``ray.rllib.env.wrappers.pettingzoo_env.ParallelPettingZooEnv``); every agent ship of the scenario becomes an
RLlib agent, all mapped to one module (``shared``, parameter sharing: every ship's experience trains the same
network, which then steers any number of ships).  RLlib's new API stack: ``PPOConfig`` with ``MultiAgentEnvRunner``
actors sampling (``--num-env-runners``, each a Ray actor with its own env) and a learner in the driver (or
``--num-learners`` learner actors on a cluster).

Two things the wrapper is given on top (:class:`MarineTrafficRLlibEnv`):

* ``"__all__"`` ends the episode when no ship is left: the plain wrapper sets ``terminateds["__all__"]`` only when
  every ship of the step terminated and ``truncateds["__all__"]`` only when every one was truncated, so a last step
  where one ship reaches its goal while another runs out of time would leave RLlib stepping an empty env;
* infos keep only how each ship's episode ended (``end``) and the step: the env's full infos carry a live
  ``NavState`` view and event lists that RLlib would copy into every episode it ships from an env runner.

Training metrics come from RLlib's result dicts (``env_runners/episode_return_mean`` is the return summed over the
ships of an episode, ``agent_episode_returns_mean`` per ship), plus the share of ship-episodes ending in each way
(``end/goal`` ...) counted by an ``on_episode_end`` callback.  Writes, in ``--out`` (default
``runs/rllib_<scenario>``): ``checkpoint/`` (``algo.save_to_path``: the whole algorithm, restorable with
``Algorithm.from_checkpoint``; the shared module alone under
``checkpoint/learner_group/learner/rl_module/shared``), ``iterations.csv``, ``training.png`` (the training curve,
as every marinetraffic trainer writes), TensorBoard scalars with ``--tensorboard [DIR]`` (needs the tensorboard
extra), and ``report.json``: the agents, the iterations' metrics, and a greedy evaluation of the *restored* module
on fresh seeds with the plain PettingZoo env (no RLlib in the loop).

Why its own virtual environment: RLlib 2.61 pins gymnasium 1.2.x, older than the one the rest of the project is
tested with, so ``.ci/run`` tests this script in ``.ci-rllib-venv`` (``pip install ".[rllib]"``).
Running on a cluster: docs/training.md ("RLlib on a Ray cluster").
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from collections import Counter
from pathlib import Path

import numpy as np
import ray
import torch
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core import COMPONENT_LEARNER, COMPONENT_LEARNER_GROUP, COMPONENT_RL_MODULE
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
from ray.rllib.core.rl_module.rl_module import RLModule, RLModuleSpec
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
from ray.rllib.utils.metrics import (ENV_RUNNER_RESULTS, EPISODE_AGENT_RETURN_MEAN, EPISODE_LEN_MEAN,
                                     EPISODE_RETURN_MEAN, LEARNER_RESULTS, NUM_ENV_STEPS_SAMPLED_LIFETIME,
                                     NUM_EPISODES)
from ray.tune.registry import register_env

import marinetraffic
from marinetraffic.trainlog import CURVE_NAME, TensorBoardLog, add_tensorboard_option, tensorboard_dir

MODULE_ID = "shared"
ENV_NAME = "marinetraffic-parallel"
EVAL_SEED_OFFSET = 1_000_000  # evaluation episodes use seeds far from the ones RLlib's env runners draw
ENDINGS = ("goal", "collision", "wandering", "time_limit")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="multi-crossing-v1", help="a library scenario id or YAML file")
    p.add_argument("--observation", default="neighbours", help="observation mode (neighbours suits many ships)")
    p.add_argument("--iterations", type=int, default=200, help="algo.train() calls")
    p.add_argument("--train-batch", type=int, default=4000, help="agent-steps per PPO update (per learner)")
    p.add_argument("--minibatch", type=int, default=None, help="minibatch size (default train-batch / 4)")
    p.add_argument("--epochs", type=int, default=6, help="passes over each batch")
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--hidden", type=int, default=128, help="units of each of the two hidden layers")
    p.add_argument("--num-env-runners", type=int, default=2, help="sampling actors (0: sample in the driver)")
    p.add_argument("--envs-per-runner", type=int, default=1, help="env copies stepped by each env runner")
    p.add_argument("--num-learners", type=int, default=0, help="learner actors (0: learn in the driver)")
    p.add_argument("--gpus-per-learner", type=float, default=0.0, help="GPUs of each learner actor (a cluster)")
    p.add_argument("--address", default=None,
                   help="Ray address: none starts a local instance; 'auto' joins the cluster of this node "
                        "(or set RAY_ADDRESS)")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--torch-threads", type=int, default=1,
                   help="torch threads of the driver's learner (Ray gives each env runner one per CPU it holds)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default runs/rllib_<scenario>)")
    p.add_argument("--eval-episodes", type=int, default=5, help="greedy episodes with the restored module")
    add_tensorboard_option(p)
    args = p.parse_args(argv)
    if args.address is not None and args.num_cpus is not None:
        p.error("--num-cpus sizes a local Ray instance; a cluster (--address) has the CPUs its nodes started with")
    if args.iterations < 1 or args.train_batch < 1 or args.eval_episodes < 0:
        p.error("--iterations and --train-batch must be at least 1, --eval-episodes at least 0")
    return args


# ---- the env as RLlib sees it --------------------------------------------------------------------------------------

class MarineTrafficRLlibEnv(ParallelPettingZooEnv):
    """RLlib's parallel PettingZoo wrapper; the episode ends when no ship is left, infos are kept small."""

    def reset(self, *, seed=None, options=None):
        obs, infos = self.par_env.reset(seed=seed, options=options)
        return obs, {a: _small_info(i) for a, i in infos.items()}

    def step(self, action_dict):
        obs, rewards, terminateds, truncateds, infos = self.par_env.step(action_dict)
        over = not self.par_env.agents
        # A truncated episode is one where every ship still sailing at the end ran out of time; RLlib keeps each
        # ship's own terminated/truncated flag for its value bootstrap either way.
        truncateds["__all__"] = over and all(truncateds.values())
        terminateds["__all__"] = over and not truncateds["__all__"]
        return obs, rewards, terminateds, truncateds, {a: _small_info(i) for a, i in infos.items()}


def _small_info(info: dict) -> dict:
    return {"end": info.get("end"), "step": int(info.get("step", 0))}


def make_env(env_config: dict) -> MarineTrafficRLlibEnv:
    """RLlib's env creator: called in every env runner (a Ray actor, possibly on another machine)."""
    env = marinetraffic.parallel_env(env_config["scenario"], observation=env_config["observation"])
    return MarineTrafficRLlibEnv(env)


def count_endings(*, episode, metrics_logger, **kwargs) -> None:
    """``on_episode_end``: the share of ship-episodes ending in each way (goal, collision, wandering, time limit)."""
    ends = Counter()
    for agent_episode in episode.agent_episodes.values():
        info = agent_episode.get_infos(-1)
        ends[info.get("end")] += 1
    total = sum(ends.values())
    for end in ENDINGS:
        # Averaged over the last 100 episodes, as RLlib smooths its own episode metrics by default.
        metrics_logger.log_value(f"end/{end}", ends[end] / max(total, 1), reduce="mean", window=100)


# ---- training -------------------------------------------------------------------------------------------------------

def build_config(args, spaces):
    observation_space, action_space = spaces
    minibatch = args.minibatch or max(args.train_batch // 4, 32)
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config={"scenario": str(args.scenario), "observation": args.observation})
        .framework("torch")
        .env_runners(num_env_runners=args.num_env_runners, num_envs_per_env_runner=args.envs_per_runner,
                     num_cpus_per_env_runner=1, rollout_fragment_length="auto")
        .learners(num_learners=args.num_learners, num_gpus_per_learner=args.gpus_per_learner)
        .multi_agent(policies={MODULE_ID}, policy_mapping_fn=lambda agent_id, episode, **kwargs: MODULE_ID)
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={MODULE_ID: RLModuleSpec(
                       observation_space=observation_space, action_space=action_space)}),
                   model_config=DefaultModelConfig(fcnet_hiddens=[args.hidden, args.hidden],
                                                   fcnet_activation="tanh", vf_share_layers=False))
        .training(train_batch_size_per_learner=args.train_batch, minibatch_size=minibatch,
                  num_epochs=args.epochs, lr=args.lr, gamma=0.99, lambda_=0.95, entropy_coeff=0.01,
                  # A ship's return is in the hundreds to thousands, negative (the paper's r3 = -d_wp / 4 every
                  # step); under RLlib's default value-loss clip of 10 every error is clipped (our first runs logged
                  # a vf_loss of exactly 10.0), so the value function got no gradient.
                  vf_clip_param=1e4)
        .callbacks(on_episode_end=count_endings)
        .debugging(seed=args.seed)
    )


def _metrics(result: dict, iteration: int) -> dict:
    """One row of iterations.csv from RLlib's result dict (NaN where RLlib reports nothing yet, e.g. no episode
    finished in the iteration)."""
    runners = result.get(ENV_RUNNER_RESULTS, {})
    learner = result.get(LEARNER_RESULTS, {}).get(MODULE_ID, {})
    row = {"iteration": iteration,
           "env_steps": int(runners.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0)),
           "episodes": int(runners.get(NUM_EPISODES, 0)),
           "episode_return_mean": float(runners.get(EPISODE_RETURN_MEAN, math.nan)),
           "episode_len_mean": float(runners.get(EPISODE_LEN_MEAN, math.nan)),
           "total_loss": float(learner.get("total_loss", math.nan)),
           "policy_loss": float(learner.get("policy_loss", math.nan)),
           "vf_loss": float(learner.get("vf_loss", math.nan)),
           "entropy": float(learner.get("entropy", math.nan))}
    for end in ENDINGS:
        row[f"end_{end}"] = float(runners.get(f"end/{end}", math.nan))
    row["agent_returns"] = {str(a): float(v) for a, v in runners.get(EPISODE_AGENT_RETURN_MEAN, {}).items()}
    return row


CSV_FIELDS = ("iteration", "env_steps", "episodes", "episode_return_mean", "episode_len_mean", "total_loss",
              "policy_loss", "vf_loss", "entropy", *(f"end_{e}" for e in ENDINGS), "wall_s")


def plot(rows: list[dict], path: Path, title: str) -> Path:
    from marinetraffic.viz.training_curves import Curve, Panel, training_curves

    col = lambda name: [r[name] for r in rows]  # noqa: E731
    return training_curves(col("iteration"), [
        Panel(Curve("episode return (all ships)", col("episode_return_mean"), "tab:blue"),
              twin=Curve("goal share", col("end_goal"), "tab:green"), twin_limits=(0.0, 1.0)),
        Panel(Curve("PPO total loss", col("total_loss"), "tab:red")),
        Panel(Curve("policy entropy", col("entropy"), "tab:purple")),
    ], path, title=title, xlabel="iteration")


# ---- evaluation with the restored module ----------------------------------------------------------------------------

def load_module(checkpoint: Path):
    """The shared module alone, from the algorithm checkpoint (no Ray needed)."""
    return RLModule.from_checkpoint(Path(checkpoint) / COMPONENT_LEARNER_GROUP / COMPONENT_LEARNER
                                    / COMPONENT_RL_MODULE / MODULE_ID)


def greedy_actions(module, observations: dict) -> dict:
    """The most probable action of every ship, in one batched forward pass."""
    agents = list(observations)
    batch = torch.from_numpy(np.stack([observations[a] for a in agents]).astype(np.float32))
    with torch.no_grad():
        logits = module.forward_inference({Columns.OBS: batch})[Columns.ACTION_DIST_INPUTS]
    return {a: int(i) for a, i in zip(agents, logits.argmax(dim=-1).tolist())}


def evaluate(module, args, episodes: int) -> dict:
    """Greedy episodes of the plain PettingZoo env (no wrapper, no Ray) on seeds the training never drew."""
    env = marinetraffic.parallel_env(args.scenario, observation=args.observation)
    ends, returns = Counter(), []
    for episode in range(episodes):
        observations, _ = env.reset(seed=args.seed + EVAL_SEED_OFFSET + episode)
        total = 0.0
        while env.agents:
            # The step's observations include the ships that just finished; only the live ones act.
            live = {a: observations[a] for a in env.agents}
            observations, rewards, _, _, infos = env.step(greedy_actions(module, live))
            total += sum(float(r) for r in rewards.values())
            for agent, info in infos.items():
                if info["end"] is not None:
                    ends[info["end"]] += 1
        returns.append(total)
    return {"episodes": episodes, "ship_episodes": sum(ends.values()), "ends": dict(ends),
            "goal_share": ends["goal"] / max(sum(ends.values()), 1),
            "mean_return": float(np.mean(returns)) if returns else math.nan}


def probe(module, args) -> dict:
    """The module's action logits for the first observations of one seed: the same checkpoint gives the same values
    wherever it is restored (the test restores it again and compares)."""
    env = marinetraffic.parallel_env(args.scenario, observation=args.observation)
    observations, _ = env.reset(seed=args.seed + EVAL_SEED_OFFSET)
    agents = list(observations)
    batch = torch.from_numpy(np.stack([observations[a] for a in agents]).astype(np.float32))
    with torch.no_grad():
        logits = module.forward_inference({Columns.OBS: batch})[Columns.ACTION_DIST_INPUTS]
    return {"seed": args.seed + EVAL_SEED_OFFSET, "agents": agents, "logits": logits.tolist()}


# ---- main -----------------------------------------------------------------------------------------------------------

def main(argv=None) -> int:
    args = parse_args(argv)
    out = args.out or Path("runs") / f"rllib_{Path(str(args.scenario)).stem}"
    out.mkdir(parents=True, exist_ok=True)
    tb_dir = tensorboard_dir(args.tensorboard, out)
    tb = TensorBoardLog(tb_dir) if tb_dir is not None else None  # a missing extra fails here, before Ray starts

    # Small MLPs gain nothing from intra-op threads, and on a busy 2-core machine OpenMP's spinning threads made each
    # iteration about 5x slower in our measurements (as in the other examples).
    torch.set_num_threads(args.torch_threads)

    probe_env = marinetraffic.parallel_env(args.scenario, observation=args.observation)
    agents = list(probe_env.possible_agents)
    first = agents[0]
    spaces = (probe_env.observation_space(first), probe_env.action_space(first))
    if any(probe_env.observation_space(a) != spaces[0] or probe_env.action_space(a) != spaces[1] for a in agents):
        raise SystemExit(f"error: the ships of {args.scenario} have different spaces; one shared module needs one")

    ray.init(address=args.address, num_cpus=args.num_cpus, include_dashboard=False, log_to_driver=False)
    register_env(ENV_NAME, make_env)
    algo = build_config(args, spaces).build_algo()
    rows, t0 = [], time.perf_counter()
    with open(out / "iterations.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS, extrasaction="ignore")
        writer.writeheader()
        for iteration in range(1, args.iterations + 1):
            row = _metrics(algo.train(), iteration)
            row["wall_s"] = time.perf_counter() - t0
            rows.append(row)
            writer.writerow(row)
            fh.flush()
            if tb is not None:
                tb.scalars(row["env_steps"], {f"rllib/{k}": v for k, v in row.items()
                                              if k not in ("iteration", "env_steps", "agent_returns")})
            print(f"iteration {iteration:4d}  env steps {row['env_steps']:8d}  episodes {row['episodes']:3d}  "
                  f"return {row['episode_return_mean']:9.1f}  goal {row['end_goal']:.2f}  "
                  f"loss {row['total_loss']:8.3f}  {row['wall_s']:6.1f} s", flush=True)
    checkpoint = Path(algo.save_to_path(str((out / "checkpoint").resolve())))
    algo.stop()
    ray.shutdown()
    if tb is not None:
        tb.close()
    plot(rows, out / CURVE_NAME, title=f"RLlib PPO, {args.scenario}, shared module")

    module = load_module(checkpoint)  # the saved module, not the one in memory: what a user restores
    report = {"scenario": str(args.scenario), "observation": args.observation, "agents": agents,
              "rllib_agents": sorted({a for r in rows for a in r["agent_returns"]}),
              "module": MODULE_ID, "iterations": rows, "checkpoint": str(checkpoint),
              "probe": probe(module, args), "evaluation": evaluate(module, args, args.eval_episodes)}
    (out / "report.json").write_text(json.dumps(report, indent=1, allow_nan=True))
    e = report["evaluation"]
    print(f"greedy evaluation of the restored module over {e['episodes']} episode(s) ({e['ship_episodes']} "
          f"ship-episodes): ends {e['ends']}, mean return {e['mean_return']:.1f}")
    print(f"checkpoint {checkpoint}; log {out / 'iterations.csv'}; plot {out / CURVE_NAME}; report "
          f"{out / 'report.json'}" + (f"; TensorBoard {tb_dir}" if tb_dir is not None else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
