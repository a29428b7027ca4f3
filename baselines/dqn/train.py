"""Training the seed paper's DQN on a marinetraffic scenario: the whole loop in this file, top to bottom.

DQN (Mnih et al. 2013) with the seed paper's Table 1 (:mod:`.config`), in the order TF-Agents' driver runs it.  Per
environment step (transition) t:

1. choose the action for the current observation: with probability epsilon(episode) a uniform random action, else
   argmax Q(s, .) of the *current* online network (through its numpy view, :class:`.network.NumpyMirror`: a
   measured 5x cheaper than a torch forward pass at batch 1);
2. step the environment, store (s, a, r, s', terminated) in the replay buffer (time-outs are not terminal, so the
   target bootstraps through them);
3. if t is a multiple of ``train_every`` (and the buffer holds ``learning_starts`` transitions): one gradient step
   (:meth:`Trainer.train_step`) on a uniform batch::

       y = r + gamma * (1 - done) * max_a' Q_target(s', a')        (double DQN: Q_target(s', argmax_a' Q(s', a')))
       loss = mean Huber_delta(Q(s, a) - y)                          (TF-Agents ``element_wise_huber_loss``)

   with ``torch.optim.Adam`` at ``lr0 * rate ** (k / decay_steps)`` for gradient step k, then (every
   ``target_update_every`` gradient steps, Table 1: 1) the soft target update
   theta_target <- (1 - tau) theta_target + tau theta (tau = 0.01).

Episode e is sampled with its own seed (:func:`episode_seed`: SeedSequence(run seed) branch 0, index e, always
>= 2**62, so that no training episode shares a seed with the evaluation seeds 1 000 000 + i); exploration draws and
batch indices come from two further branches of the same SeedSequence, network initialisation from
``torch.manual_seed(seed)``.  torch runs on one thread (set explicitly): the network is far too small to gain from
more, and the same thread count makes the floating-point results repeatable.

What is batched (``num_envs`` = K > 1, an option; the default K = 1 is strictly the serial order above): K copies of
the environment advance in lock step; in each tick the exploration draws are made slot by slot, the greedy actions
of all non-exploring slots come from one forward pass, then the K transitions are stored slot by slot, each
counting as one environment step for the ``train_every`` schedule, so a gradient step can fall between two slots'
transitions of a tick.  The only change from serial DQN is that the K actions of a tick are chosen with the same
network; the number of gradient steps per transition, their order relative to the stored transitions, and the
epsilon of each episode are unchanged.

Every ``sync_every`` episodes (a fixed schedule, so that it does not depend on when a run was interrupted) all
running episodes finish and, with an output folder, a *training* checkpoint is written atomically; ``resume``
restores both networks, the Adam state, the replay buffer, both generators, the step counters and the log, so a
resumed run continues exactly as the uninterrupted one (episodes after the last checkpoint are re-run, and the CSV
log is rewritten to the checkpoint's rows first).

``snapshot_every`` = S (an option, a multiple of ``sync_every``; off by default): at every S-th episode's sync
point the policy is also kept as ``OUT/snapshots/ep-EEEEE.pt`` (a policy checkpoint, as ``policy.pt`` would be
after that many episodes), so that a run's checkpoints can be compared afterwards (``last.pt`` is overwritten at
each sync point).  Snapshots change nothing in the run itself.

**DQN from demonstrations** (DQfD, Hester et al. 2018; a documented deviation of the paper's DQN, on only when the
config names a ``demonstrations`` file, so that every other config runs exactly as above).  The demonstration
episodes (:mod:`.demonstrations`: winning plans of the plan search, stored as action sequences) are replayed in the
training scenario when the trainer is built and kept, apart from the replay buffer and never overwritten, as
transitions.  Before the first episode, ``demo_pretrain_steps`` gradient steps on batches drawn from the
demonstrations alone; then ordinary DQN as above, each batch drawing ``round(demo_share * batch_size)`` of its
transitions from the demonstrations (with a fourth generator of the run's SeedSequence, branch 3) and the rest from
the replay buffer.  On the demonstration rows of a batch the loss adds the supervised large-margin loss::

    J_E = mean over demonstration rows of  max_a [Q(s, a) + l(a_E, a)] - Q(s, a_E),   l = demo_margin if a != a_E else 0

    loss = mean Huber_delta(Q(s, a) - y)  (all rows)  +  demo_lambda * J_E

so that the demonstrated action's value stays ``demo_margin`` above the others where the demonstrator acted.  Left
out from the paper: its n-step return term, its L2 penalty and its prioritised replay (the share of demonstrations
per batch is fixed instead: one knob in place of a priority schedule).  Pre-training steps are gradient steps (the
learning-rate schedule and the soft target updates count them); the training checkpoint keeps their number and the
demonstration generator, and a resumed run rebuilds the transitions from the file (which must replay as stored).
With ``snapshot_every``, the network after pre-training is kept as ``OUT/snapshots/ep-00000.pt``.

**DAgger-style labels** (Ross et al. 2011; on only when the config names ``dagger_labels`` files).  Label files
(:mod:`.dagger`: the plan search's actions from states a network visited) are verified and replayed when the
trainer is built, like demonstrations, and refused when a label seed is one of the run's episode seeds, a
demonstration seed or another label file's seed.  Their transitions join the demonstration rows: of the
``round(demo_share * batch_size)`` demonstration rows of a batch (and of every pre-training batch),
``round(dagger_share * rows)`` are drawn from the labels and the rest from the demonstrations, with the same
generator (all from the labels when the config has no demonstrations); the large-margin loss applies to all of
them.  **Initial policy** (on only with ``init_policy``): the online and target networks start from that policy
checkpoint's weights instead of a fresh initialisation, refused unless its policy version is ``init_version`` (so
that a replaced shipped checkpoint cannot silently change a run) and its observation, actions and layers are the
run's; the optimiser, schedules and replay buffer start fresh.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from marinetraffic.extras import MissingExtra, require
from marinetraffic.trainlog import (CURVE_NAME, TENSORBOARD_DIR, TensorBoardLog, add_tensorboard_option,
                                   require_tensorboard, tensorboard_argv, tensorboard_dir)

torch = require("torch", "the DQN trainer")
F = torch.nn.functional
nn = torch.nn

from .checkpoint import KIND_POLICY, KIND_TRAINING, CheckpointError, header, load_checkpoint, save_checkpoint
from .config import CONFIGS, SHIPPED_POLICIES, DQNConfig, get_config
from . import dagger
from .demonstrations import DemonstrationError, overlapping_seeds, rebuild
from .demonstrations import load as load_demonstrations
from .network import NumpyMirror, QNetwork, input_scale_for
from .replay import ReplayBuffer

TRAIN_BRANCH, EXPLORE_BRANCH, REPLAY_BRANCH, DEMO_BRANCH = 0, 1, 2, 3
EVAL_SEED_BASE = 1_000_000
"""Held-out evaluation seeds are ``EVAL_SEED_BASE + i``; training seeds are all >= 2**62."""
TRAINING_CHECKPOINT = "last.pt"
POLICY_CHECKPOINT = "policy.pt"
SNAPSHOT_DIR = "snapshots"
LOG_NAME = "episodes.csv"
PLOT_NAME = CURVE_NAME
LOG_FIELDS = ("episode", "seed", "steps", "return", "end", "success", "epsilon", "lr", "loss", "gradient_steps",
              "env_steps", "wall_s")
WINDOW = 100  # the paper's Figs. 3-4 average over 100 episodes


def episode_seed(run_seed: int, episode: int) -> int:
    """The environment seed of training episode ``episode`` of run ``run_seed`` (in [2**62, 2**63))."""
    ss = np.random.SeedSequence(int(run_seed), spawn_key=(TRAIN_BRANCH, int(episode)))
    return int(ss.generate_state(1, np.uint64)[0] >> np.uint64(2)) | (1 << 62)


def snapshot_path(out: str | os.PathLike, episode: int) -> Path:
    """Where ``snapshot_every`` keeps the policy after ``episode`` episodes: ``OUT/snapshots/ep-00500.pt``."""
    return Path(out) / SNAPSHOT_DIR / f"ep-{int(episode):05d}.pt"


def snapshot_schedule_error(snapshot_every, config: DQNConfig) -> str | None:
    """Why ``snapshot_every`` cannot be kept to (None: it can): snapshots are taken only at sync points, where all
    running episodes have finished, so it must be a positive multiple of the config's ``sync_every``."""
    if type(snapshot_every) is not int or snapshot_every <= 0 or snapshot_every % config.sync_every:
        return (f"snapshot_every must be a positive multiple of config {config.name!r}'s sync_every "
                f"({config.sync_every}), got {snapshot_every!r}")
    return None


def large_margin_loss(q: "torch.Tensor", expert_action: "torch.Tensor", margin: float) -> "torch.Tensor":
    """DQfD's supervised loss J_E (Hester et al. 2018, eq. 2) averaged over rows: max_a [Q(s, a) + l(a_E, a)] -
    Q(s, a_E), with l(a_E, a) = ``margin`` for a != a_E and 0 for a_E.  Zero exactly when the demonstrated action's
    value exceeds every other by at least the margin."""
    a = expert_action.unsqueeze(1)
    margins = torch.full_like(q, float(margin)).scatter_(1, a, 0.0)
    return ((q + margins).max(dim=1).values - q.gather(1, a).squeeze(1)).mean()


def _generator(run_seed: int, branch: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(int(run_seed), spawn_key=(branch,))))


@dataclass
class _Slot:
    """One environment copy and the episode running in it."""

    env: object
    agent: str = ""
    episode: int = -1
    seed: int = 0
    epsilon: float = 0.0
    obs: np.ndarray | None = None
    ret: float = 0.0
    steps: int = 0
    losses: list = field(default_factory=list)


@dataclass
class Timing:
    """Wall seconds by phase (for the benchmark's profile)."""

    env: float = 0.0
    act: float = 0.0
    learn: float = 0.0
    other: float = 0.0

    def as_dict(self) -> dict:
        return {"env": self.env, "act": self.act, "learn": self.learn, "other": self.other}


class Trainer:
    """A DQN training run.  ``out=None`` trains in memory (no files); ``episodes`` overrides the config's count
    (the epsilon schedule then runs over that many episodes, unless the config fixes ``epsilon_episodes``).
    ``tensorboard``: a folder for TensorBoard event files, or True for ``OUT/tensorboard`` (needs ``out``).
    ``snapshot_every``: keep the policy every that many episodes in ``OUT/snapshots`` (:func:`snapshot_path`); a
    multiple of the config's ``sync_every``, since only there have all running episodes finished."""

    def __init__(self, config: DQNConfig, *, seed: int = 0, out: str | os.PathLike | None = None,
                 episodes: int | None = None, resume: bool = False,
                 tensorboard: bool | str | os.PathLike | None = None, torch_threads: int = 1,
                 snapshot_every: int | None = None):
        if episodes is not None:
            config = config.replace(episodes=int(episodes))
        if snapshot_every is not None:
            why = snapshot_schedule_error(snapshot_every, config)
            if why:
                raise ValueError(why)
            if out is None:
                raise ValueError("snapshot_every writes to OUT/snapshots and needs an output folder")
        self.snapshot_every = snapshot_every
        self.config = config
        self.seed = int(seed)
        self.out = Path(out) if out is not None else None
        torch.set_num_threads(int(torch_threads))
        torch.manual_seed(self.seed)

        # Environments: one ship, the paper's observation and its five rudder angles.
        self._envs = [self._make_env() for _ in range(config.num_envs)]
        probe = self._envs[0]
        if len(probe.possible_agents) != 1:
            raise ValueError(f"scenario {config.scenario!r} has agents {probe.possible_agents}; DQN training here "
                             "steers exactly one ship (the paper's set-up)")
        space = probe.observation_space(probe.possible_agents[0])
        self.observation_names = tuple(probe.observation_names)
        self.obs_size = int(space.shape[0])
        self.n_actions = int(probe.action_space(probe.possible_agents[0]).n)

        # Networks and optimiser.  The target starts as a copy of the online network and is never trained.
        scale = None
        if config.scale_observations:
            scale = input_scale_for(self.observation_names)
        self.q_network = QNetwork(self.obs_size, self.n_actions, config.hidden, config.activation, config.init, scale)
        self.target_network = QNetwork(self.obs_size, self.n_actions, config.hidden, config.activation, config.init,
                                       scale)
        if config.init_policy is not None:
            self._initial_policy()
        self.target_network.load_state_dict(self.q_network.state_dict())
        self.target_network.requires_grad_(False)
        # foreach=False: the one-tensor-at-a-time update, torch's CPU default and, bit for bit, the arithmetic the
        # shipped networks were trained with; stated so that a change of torch's default cannot change a run.  The
        # rate is set before every step from the schedule.
        self.optimizer = torch.optim.Adam(self.q_network.parameters(), lr=config.lr0, foreach=False)
        self.q_numpy = NumpyMirror(self.q_network)  # views of q_network's parameters, updated in place by Adam
        self._online_params = list(self.q_network.parameters())
        self._target_params = list(self.target_network.parameters())

        self.replay = ReplayBuffer(config.buffer_size, self.obs_size)
        self.explore_rng = _generator(self.seed, EXPLORE_BRANCH)
        self.replay_rng = _generator(self.seed, REPLAY_BRANCH)
        # DQfD (module docstring): None without a demonstrations file, and then nothing below touches them.
        self.demos = None
        self.demo_rng = None
        self.demo_batch = 0
        self.pretrain_steps = 0
        if config.demonstrations is not None or config.dagger_labels:
            self.demos = self._demonstrations()
            self.demo_rng = _generator(self.seed, DEMO_BRANCH)
            self.demo_batch = int(round(config.demo_share * config.batch_size))
            if self.demo_batch >= config.batch_size:
                raise ValueError(f"demo_share {config.demo_share} leaves no replay transitions in a batch of "
                                 f"{config.batch_size}")
        self.episode = 0  # finished episodes
        self.stop_requested = False  # request_stop(): Ctrl-C
        self.env_steps = 0
        self.gradient_steps = 0
        self.history: list[dict] = []
        self.wall_s = 0.0
        self.timing = Timing()
        self._tb = None
        if tensorboard is True:
            if self.out is None:
                raise ValueError("tensorboard=True writes to OUT/tensorboard and needs an output folder")
            tensorboard = self.out / TENSORBOARD_DIR
        self.tensorboard_dir = Path(tensorboard) if tensorboard else None
        if self.tensorboard_dir is not None:
            require_tensorboard()  # a missing extra fails here, in one line, not after the first block of episodes
        if resume:
            self._resume()

    def _demonstrations(self):
        """The config's demonstrations rebuilt as transitions in the training scenario (refused, with the reason,
        when the file does not replay as stored or shares a seed with this run's episodes)."""
        cfg = self.config
        transitions = None
        demo_seeds = set()
        if cfg.demonstrations is not None:
            demos = load_demonstrations(cfg.demonstrations)
            shared = overlapping_seeds(demos, (episode_seed(self.seed, e) for e in range(cfg.episodes)))
            if shared:
                raise DemonstrationError(demos.path, f"{len(shared)} demonstration seed(s) are also episode seeds "
                                                     f"of run seed {self.seed} (first {shared[0]})")
            transitions = rebuild(demos, cfg.resolved_scenario(), observation=cfg.observation, action=cfg.action,
                                  max_steps=cfg.max_episode_steps)
            if transitions.obs.shape[1] != self.obs_size:
                raise DemonstrationError(demos.path, "its rebuilt observations do not fit the network")
            demo_seeds = {d.seed for d in demos.episodes}
        if not cfg.dagger_labels:
            return transitions
        labels = self._labels(demo_seeds)
        return labels if transitions is None else dagger.Mixture(transitions, labels, cfg.dagger_share)

    def _labels(self, demo_seeds: set) -> "dagger.Transitions":
        """The config's DAgger label files verified and rebuilt (:mod:`.dagger`), refused when a label seed is one
        of this run's episode seeds, a demonstration seed or another label file's seed."""
        cfg = self.config
        episode_seeds = {episode_seed(self.seed, e) for e in range(cfg.episodes)}
        seen: set = set()
        sets = []
        for name in cfg.dagger_labels:
            labels = dagger.load(name)
            for what, seeds in (("episode seeds of run seed " + str(self.seed), episode_seeds),
                                ("demonstration seeds", demo_seeds), ("seeds of another label file", seen)):
                shared = dagger.overlapping_seeds(labels, seeds)
                if shared:
                    raise dagger.LabelError(labels.path, f"{len(shared)} label seed(s) are also {what} "
                                                         f"(first {shared[0]})")
            seen.update(labels.rollouts)
            transitions = dagger.rebuild(labels, cfg.resolved_scenario(), observation=cfg.observation,
                                         action=cfg.action, max_steps=cfg.max_episode_steps)
            if transitions.obs.shape[1] != self.obs_size:
                raise dagger.LabelError(labels.path, "its rebuilt observations do not fit the network")
            sets.append(transitions)
        return dagger.concatenate(sets)

    def _initial_policy(self) -> None:
        """Start from the config's ``init_policy`` (its weights into the online network; the target copies them),
        refused unless it is a policy of this network's shape and observation with the pinned version."""
        from .checkpoint import resolve as resolve_checkpoint
        from .policy import DQNPolicy

        cfg = self.config
        policy = DQNPolicy(cfg.init_policy)
        path = resolve_checkpoint(cfg.init_policy)
        if policy.version != cfg.init_version:
            raise CheckpointError(path, f"its policy version is {policy.version}, the config pins "
                                        f"{cfg.init_version}; the starting network changed")
        ckpt = policy.checkpoint
        if tuple(ckpt.data["observation_names"]) != self.observation_names or ckpt.action_size != self.n_actions:
            raise CheckpointError(path, "its observation or actions differ from this run's")
        if (tuple(ckpt.config.hidden), ckpt.config.activation, ckpt.config.scale_observations) != (
                cfg.hidden, cfg.activation, cfg.scale_observations):
            raise CheckpointError(path, "its layers differ from this config's")
        self.q_network.load_state_dict(ckpt.data["model"])

    def _make_env(self):
        import marinetraffic

        return marinetraffic.parallel_env(self.config.resolved_scenario(), observation=self.config.observation,
                                          action=self.config.action)

    # ---- the loop -------------------------------------------------------------------------------------------------

    def run(self, on_episode: Callable[[dict], None] | None = None,
            on_pretrain: Callable[[int, float], None] | None = None) -> list[dict]:
        """Train until ``config.episodes`` episodes are done; ``on_episode(row)`` after each (the log row plus
        ``success_rate``, the success fraction over the last 100 episodes, and ``steps_per_s``);
        ``on_pretrain(step, loss)`` after each demonstration pre-training step (DQfD only)."""
        cfg = self.config
        self._open_log()
        try:
            if self.demos is not None and self.pretrain_steps < cfg.demo_pretrain_steps:
                self._pretrain(on_pretrain)
                if self.stop_requested:
                    if self.out is not None:
                        self.save_training_checkpoint()
                    return self.history
                if self.out is not None and self.snapshot_every:
                    self.save_policy_checkpoint(snapshot_path(self.out, 0))
            while self.episode < cfg.episodes and not self.stop_requested:
                block_end = min(cfg.episodes, (self.episode // cfg.sync_every + 1) * cfg.sync_every)
                self._run_block(self.episode, block_end, on_episode)
                if self.out is not None:
                    self.save_training_checkpoint()
                    if self.snapshot_every and self.episode == block_end and block_end % self.snapshot_every == 0:
                        self.save_policy_checkpoint(snapshot_path(self.out, self.episode))
            if self.stop_requested and self.episode < cfg.episodes:
                return self.history  # stopped early: the training checkpoint above is where --resume starts
            if self.out is not None:
                self.save_policy_checkpoint(self.out / POLICY_CHECKPOINT)
                self.plot(self.out / PLOT_NAME)
        finally:
            self._close_log()
        return self.history

    def _pretrain(self, on_pretrain) -> None:
        """DQfD's pre-training: gradient steps on demonstration batches alone, up to ``demo_pretrain_steps``."""
        cfg = self.config
        t0 = time.perf_counter()
        while self.pretrain_steps < cfg.demo_pretrain_steps and not self.stop_requested:
            loss = self.train_step(None, self.demos.sample(self.demo_rng, cfg.batch_size))
            self.pretrain_steps += 1
            if on_pretrain is not None:
                on_pretrain(self.pretrain_steps, loss)
        elapsed = time.perf_counter() - t0
        self.wall_s += elapsed
        self.timing.learn += elapsed

    def request_stop(self) -> None:
        """Finish the running episodes, write a training checkpoint and return from :meth:`run` (a Ctrl-C).

        With one env copy (the paper's serial order) the resumed run is the uninterrupted one exactly, as at a
        ``sync_every`` point; with several, the episodes after the stop are spread over the copies from that
        episode on, so the run stays deterministic but differs from an uninterrupted one after that point."""
        self.stop_requested = True

    def _run_block(self, first: int, end: int, on_episode) -> None:
        """Episodes ``first`` .. ``end - 1``, up to ``num_envs`` at a time; returns when all have finished (early,
        after the running episodes, when :meth:`request_stop` was called)."""
        cfg = self.config
        replay, rng, timing = self.replay, self.explore_rng, self.timing
        next_episode = first
        slots: list[_Slot] = []
        for env in self._envs:
            if next_episode >= end:
                break
            slot = _Slot(env)
            self._start(slot, next_episode)
            next_episode += 1
            slots.append(slot)
        finished: dict[int, dict] = {}
        t_block = time.perf_counter()
        steps_at_block = self.env_steps
        while slots:
            # 1. epsilon-greedy actions: the exploration draws slot by slot, then one forward pass for the rest.
            t0 = time.perf_counter()
            actions = [0] * len(slots)
            greedy = []
            for i, slot in enumerate(slots):
                if rng.random() < slot.epsilon:
                    actions[i] = int(rng.integers(self.n_actions))
                else:
                    greedy.append(i)
            if greedy:
                obs = np.stack([slots[i].obs for i in greedy]) if len(greedy) > 1 else slots[greedy[0]].obs[None]
                best = self.q_numpy.greedy(obs)
                for j, i in enumerate(greedy):
                    actions[i] = int(best[j])
            # 2. step the environments.
            t1 = time.perf_counter()
            results = [slot.env.step({slot.agent: a}) for slot, a in zip(slots, actions)]
            t2 = time.perf_counter()
            learn = 0.0
            still = []
            for slot, a, (observations, rewards, terminations, truncations, infos) in zip(slots, actions, results):
                ag = slot.agent
                next_obs = self._check(observations[ag], slot)
                reward = float(rewards[ag])
                terminated = bool(terminations[ag])
                # 3. store the transition (a time-out is not terminal) ...
                replay.add(slot.obs, a, reward, next_obs, terminated)
                self.env_steps += 1
                slot.ret += reward
                slot.steps += 1
                slot.obs = next_obs
                # 4. ... and learn on schedule.
                if self.env_steps % cfg.train_every == 0 and len(replay) >= cfg.learning_starts:
                    tl = time.perf_counter()
                    if self.demo_batch:
                        slot.losses.append(self.train_step(
                            replay.sample(self.replay_rng, cfg.batch_size - self.demo_batch),
                            self.demos.sample(self.demo_rng, self.demo_batch)))
                    else:
                        slot.losses.append(self.train_step(replay.sample(self.replay_rng, cfg.batch_size)))
                    learn += time.perf_counter() - tl
                if terminated or truncations[ag]:
                    finished[slot.episode] = self._row(slot, infos[ag].get("end"))
                    if next_episode < end and not self.stop_requested:
                        self._start(slot, next_episode)
                        next_episode += 1
                        still.append(slot)
                else:
                    still.append(slot)
            slots = still
            t3 = time.perf_counter()
            timing.act += t1 - t0
            timing.env += t2 - t1
            timing.learn += learn
            timing.other += t3 - t2 - learn
            # Log episodes in episode order (with K > 1 they may finish out of order).
            while self.episode in finished:
                row = finished.pop(self.episode)
                elapsed = time.perf_counter() - t_block
                row["wall_s"] = round(self.wall_s + elapsed, 3)
                self.history.append(row)
                self.episode += 1
                self._log(row)
                if on_episode is not None:
                    recent = self.history[-WINDOW:]
                    extra = {"success_rate": sum(r["success"] for r in recent) / len(recent),
                             "steps_per_s": (self.env_steps - steps_at_block) / max(elapsed, 1e-9)}
                    on_episode({**row, **extra})
        self.wall_s += time.perf_counter() - t_block

    def train_step(self, batch, demo_batch=None) -> float:
        """One gradient step on ``(obs, action, reward, next_obs, done)`` numpy arrays; returns the TD loss.  With
        ``demo_batch`` (DQfD: demonstration transitions, the same five arrays; ``batch`` may then be None) the
        step is on both, and the loss adds ``demo_lambda`` times the large-margin loss on the demonstration rows."""
        cfg = self.config
        if demo_batch is not None:
            parts = [demo_batch] if batch is None else [batch, demo_batch]
            batch = [np.concatenate(arrays) for arrays in zip(*parts)]  # demonstration rows last
        obs, action, reward, next_obs, done = (torch.from_numpy(np.ascontiguousarray(b)) for b in batch)
        with torch.no_grad():
            next_q = self.target_network(next_obs)
            if cfg.double_dqn:
                best = self.q_network(next_obs).argmax(dim=1, keepdim=True)
                next_value = next_q.gather(1, best).squeeze(1)
            else:
                next_value = next_q.max(dim=1).values
            td_target = reward + cfg.gamma * (1.0 - done) * next_value
        if demo_batch is None:
            q = self.q_network(obs).gather(1, action.unsqueeze(1)).squeeze(1)
            loss = F.huber_loss(q, td_target, delta=cfg.huber_delta)
        else:
            n_demo = len(demo_batch[1])
            q_all = self.q_network(obs)
            q = q_all.gather(1, action.unsqueeze(1)).squeeze(1)
            loss = F.huber_loss(q, td_target, delta=cfg.huber_delta) + cfg.demo_lambda * large_margin_loss(
                q_all[-n_demo:], action[-n_demo:], cfg.demo_margin)

        self.optimizer.param_groups[0]["lr"] = cfg.learning_rate(self.gradient_steps)
        self.optimizer.zero_grad()
        loss.backward()
        if cfg.grad_clip is not None:
            nn.utils.clip_grad_norm_(self._online_params, cfg.grad_clip)
        self.optimizer.step()
        self.gradient_steps += 1

        if self.gradient_steps % cfg.target_update_every == 0:
            with torch.no_grad():
                for target, online in zip(self._target_params, self._online_params):
                    target.mul_(1.0 - cfg.tau).add_(online, alpha=cfg.tau)
        return float(loss.detach())

    @property
    def learning_rate(self) -> float:
        """The rate the next gradient step will use."""
        return self.config.learning_rate(self.gradient_steps)

    def _start(self, slot: _Slot, episode: int) -> None:
        slot.episode = episode
        slot.seed = episode_seed(self.seed, episode)
        slot.epsilon = self.config.epsilon(episode)
        observations, _ = slot.env.reset(seed=slot.seed)
        if slot.env.instance.termination.max_steps != self.config.max_episode_steps:
            raise ValueError(f"scenario {self.config.scenario!r} limits episodes to "
                             f"{slot.env.instance.termination.max_steps} steps; config {self.config.name!r} "
                             f"expects {self.config.max_episode_steps}")
        slot.agent = slot.env.possible_agents[0]
        slot.obs = self._check(observations[slot.agent], slot)
        slot.ret, slot.steps, slot.losses = 0.0, 0, []

    @staticmethod
    def _check(obs: np.ndarray, slot: _Slot) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if not np.all(np.isfinite(obs)):
            raise FloatingPointError(f"non-finite observation {obs} in episode {slot.episode} (seed {slot.seed})")
        return obs

    def _row(self, slot: _Slot, end) -> dict:
        loss = float(np.mean(slot.losses)) if slot.losses else math.nan
        return {"episode": slot.episode, "seed": slot.seed, "steps": slot.steps, "return": slot.ret,
                "end": str(end), "success": int(end == "goal"), "epsilon": slot.epsilon,
                "lr": self.learning_rate, "loss": loss, "gradient_steps": self.gradient_steps,
                "env_steps": self.env_steps, "wall_s": 0.0}

    # ---- checkpoints and resume -----------------------------------------------------------------------------------

    def _header(self, kind: str) -> dict:
        return header(config=self.config, kind=kind, observation_size=self.obs_size,
                      observation_names=self.observation_names, action_size=self.n_actions, seed=self.seed,
                      episode=self.episode, model_state=self.q_network.state_dict())

    def save_training_checkpoint(self, path=None) -> Path:
        data = self._header(KIND_TRAINING)
        data.update({"target_model": {k: v.detach().clone() for k, v in self.target_network.state_dict().items()},
                     "optimizer": self.optimizer.state_dict(), "replay": self.replay.state_dict(),
                     "rng": {"explore": self.explore_rng.bit_generator.state,
                             "replay": self.replay_rng.bit_generator.state},
                     "counters": {"env_steps": self.env_steps, "gradient_steps": self.gradient_steps,
                                  "wall_s": self.wall_s},
                     "history": [dict(r) for r in self.history]})
        if self.demos is not None:
            data["rng"]["demo"] = self.demo_rng.bit_generator.state
            data["counters"]["pretrain_steps"] = self.pretrain_steps
        return save_checkpoint(data, path or self.out / TRAINING_CHECKPOINT)

    def save_policy_checkpoint(self, path, extra: dict | None = None) -> Path:
        data = self._header(KIND_POLICY)
        data["training"] = {"env_steps": self.env_steps, "gradient_steps": self.gradient_steps,
                            "wall_s": self.wall_s}
        if self.demos is not None:
            data["training"]["pretrain_steps"] = self.pretrain_steps
            data["training"]["demonstration_transitions"] = len(self.demos)
        data.update(extra or {})
        return save_checkpoint(data, path)

    def _resume(self) -> None:
        if self.out is None:
            raise ValueError("resume needs the output folder of the interrupted run")
        path = self.out / TRAINING_CHECKPOINT
        if not path.exists():
            raise FileNotFoundError(f"nothing to resume: no {TRAINING_CHECKPOINT} in {self.out}")
        ckpt = load_checkpoint(path, kind=KIND_TRAINING)
        saved = ckpt.config
        if saved.replace(episodes=self.config.episodes) != self.config:
            raise CheckpointError(path, f"it was trained with config {saved.name!r} and other settings than "
                                        f"{self.config.name!r}; resume with the same --config")
        if ckpt.seed != self.seed:
            raise CheckpointError(path, f"it was trained with seed {ckpt.seed}, not {self.seed}")
        if ckpt.observation_size != self.obs_size or ckpt.action_size != self.n_actions:
            raise CheckpointError(path, "its observation/action sizes differ from the environment's")
        data = ckpt.data
        try:
            # load_state_dict copies into the existing parameter storage, so q_numpy's views stay valid.
            self.q_network.load_state_dict(data["model"])
            self.target_network.load_state_dict(data["target_model"])
            self.optimizer.load_state_dict(data["optimizer"])
            self.replay.load_state_dict(data["replay"])
            self.explore_rng.bit_generator.state = data["rng"]["explore"]
            self.replay_rng.bit_generator.state = data["rng"]["replay"]
            counters = data["counters"]
            env_steps, gradient_steps = counters["env_steps"], counters["gradient_steps"]
            wall_s = float(counters["wall_s"])
            pretrain_steps = 0
            if self.demos is not None:
                pretrain_steps = counters["pretrain_steps"]
                if not (type(pretrain_steps) is int and 0 <= pretrain_steps <= self.config.demo_pretrain_steps):
                    raise ValueError("invalid pretrain_steps")
                self.demo_rng.bit_generator.state = data["rng"]["demo"]
            if not (type(env_steps) is int and type(gradient_steps) is int
                    and 0 <= gradient_steps <= env_steps + pretrain_steps and wall_s >= 0.0 and math.isfinite(wall_s)):
                raise ValueError("invalid counters")
            history = data["history"]
            if not isinstance(history, list):
                raise ValueError("the history is not a list of rows")
            history = [dict(row) for row in history]
        except (KeyError, ValueError, RuntimeError, TypeError, IndexError, AttributeError) as exc:
            raise CheckpointError(path, f"its training state does not fit this trainer "
                                        f"({type(exc).__name__}: {str(exc)[:200]})") from None
        self.episode = ckpt.episode
        self.env_steps, self.gradient_steps, self.wall_s = env_steps, gradient_steps, wall_s
        self.pretrain_steps = pretrain_steps
        self.history = history
        self._rewrite_log()

    # ---- logs -----------------------------------------------------------------------------------------------------

    def _open_log(self) -> None:
        self._csv = None
        if self.tensorboard_dir is not None:
            self._tb = TensorBoardLog(self.tensorboard_dir, purge_step=self.episode)
        if self.out is None:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        path = self.out / LOG_NAME
        new = not path.exists() or self.episode == 0
        self._csv_file = open(path, "w" if new else "a", newline="")
        self._csv = csv.DictWriter(self._csv_file, fieldnames=LOG_FIELDS)
        if new:
            self._csv.writeheader()

    def _rewrite_log(self) -> None:
        self.out.mkdir(parents=True, exist_ok=True)
        with open(self.out / LOG_NAME, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=LOG_FIELDS)
            writer.writeheader()
            writer.writerows(self.history)

    def _log(self, row: dict) -> None:
        if self._csv is not None:
            self._csv.writerow(row)
            self._csv_file.flush()
        if self._tb is not None:
            recent = self.history[-WINDOW:]
            self._tb.scalars(row["episode"], {
                "episode/return": row["return"], "episode/steps": row["steps"],
                "episode/success_rate_100": sum(r["success"] for r in recent) / len(recent),
                "train/loss": row["loss"], "train/epsilon": row["epsilon"], "train/lr": row["lr"]})

    def _close_log(self) -> None:
        if self._csv is not None:
            self._csv_file.close()
            self._csv = None
        if self._tb is not None:
            self._tb.close()
            self._tb = None

    def plot(self, path) -> Path:
        return plot_history(self.history, path, title=self.config.name)


def moving_average(values, window: int = WINDOW) -> np.ndarray:
    """Trailing mean over up to ``window`` finite values (fewer at the start), NaN where none is finite."""
    from marinetraffic.viz.training_curves import moving_average as trailing_mean

    return trailing_mean(values, window)


def plot_history(history: list[dict], path, *, title: str = "DQN") -> Path:
    """The paper's Figs. 3-4: training loss and episode return (with the success rate), each averaged over 100
    episodes."""
    from marinetraffic.viz.training_curves import Curve, Panel, training_curves

    episodes = np.array([r["episode"] for r in history]) + 1
    return training_curves(episodes, [
        Panel(Curve("training loss", [r["loss"] for r in history], "tab:red", log=True)),
        Panel(Curve("episode return", [r["return"] for r in history], "tab:blue"),
              twin=Curve("success rate", [r["success"] for r in history], "tab:green"), twin_limits=(0.0, 1.0)),
    ], path, title=title, xlabel="episode", window=WINDOW)


# ---- command line (found by ``marinetraffic train`` through the ``marinetraffic.trainers`` entry point) ----------

def _config_name(text: str) -> str:
    from marinetraffic.names import unknown_name

    if text not in CONFIGS:
        raise argparse.ArgumentTypeError(unknown_name("DQN config", text, CONFIGS))
    return text


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive whole number of episodes, got {text!r}")
    return value


def configs_help() -> str:
    """The epilog of ``train dqn --help``: each --config, the run it names, what it trains and the shipped policy it
    produced."""
    width = max(len(k) for k in CONFIGS)
    lines = ["configurations (--config NAME: run name, scenario; the shipped policy it produced):"]
    for key, cfg in CONFIGS.items():
        what = "Table 1 as written" if not cfg.deviations else f"Table 1 + {len(cfg.deviations)} deviation(s)"
        shipped = SHIPPED_POLICIES.get(key)
        clash = cfg.name in SHIPPED_POLICIES.values() and shipped is None
        lines.append(f"  {key:<{width}}  {cfg.name}, {cfg.scenario}, {what}"
                     + (f"; shipped as --policy {shipped}" if shipped else "")
                     + (f"; not the shipped {cfg.name}" if clash else ""))
    lines += ["", "examples:", "  marinetraffic train dqn --config static-improved --seed 0 --out runs/dqn-static",
              "  marinetraffic train dqn --config static-improved --seed 0 --out runs/dqn-static --resume",
              "  marinetraffic train dqn --config dynamic --episodes 200 --num-envs 4"]
    return "\n".join(lines)


def build_parser(prog: str = "marinetraffic train dqn") -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description="Train the seed paper's DQN (Table 1) on its random "
                                     "training distribution; writes a CSV log, checkpoints and the training plot.  "
                                     "Ctrl-C finishes the running episode(s), writes a checkpoint and prints the "
                                     "command that resumes the run.",
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=configs_help())
    parser.add_argument("--config", default="static", type=_config_name, metavar="NAME",
                        help="a configuration below (default static: the paper's Table 1, static obstacles)")
    parser.add_argument("--episodes", type=int, default=None, help="override the number of training episodes")
    parser.add_argument("--seed", type=int, default=0, help="run seed (network init, episodes, exploration)")
    parser.add_argument("--out", default=None, help="output folder (default runs/<config name>-seed<S>)")
    parser.add_argument("--resume", action="store_true", help="continue the interrupted run in --out")
    parser.add_argument("--scenario", default=None, help="train on another scenario id or YAML file")
    parser.add_argument("--num-envs", type=int, default=None, help="environment copies stepped in lock step")
    parser.add_argument("--snapshot-every", type=_positive_int, default=None, metavar="K",
                        help="also keep the policy every K episodes as OUT/snapshots/ep-00500.pt ... (K a multiple "
                             "of the config's sync_every; last.pt is overwritten at every sync point)")
    add_tensorboard_option(parser)
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def cli_main(argv: list[str] | None = None) -> int:
    """``marinetraffic train dqn [options]``: parse ``argv``, train with a progress bar, print where results are."""
    import sys

    args = build_parser().parse_args(argv)
    config = get_config(args.config)
    changes = {}
    if args.scenario:
        changes["scenario"] = args.scenario
    if args.num_envs:
        changes["num_envs"] = args.num_envs
    if changes:
        config = config.replace(**changes)
    out = Path(args.out) if args.out else Path("runs") / f"{config.name}-seed{args.seed}"
    why = args.snapshot_every and snapshot_schedule_error(args.snapshot_every, config)
    if why:
        print(f"error: --snapshot-every: {why}", file=sys.stderr)
        return 2
    if not args.resume and (out / TRAINING_CHECKPOINT).exists():
        print(f"error: {out} already holds a run; pass --resume to continue it or choose another --out",
              file=sys.stderr)
        return 2
    try:
        trainer = Trainer(config, seed=args.seed, out=out, episodes=args.episodes, resume=args.resume,
                          tensorboard=tensorboard_dir(args.tensorboard, out), snapshot_every=args.snapshot_every)
    except (CheckpointError, DemonstrationError, FileNotFoundError, MissingExtra) as exc:  # a bad or missing last.pt: the reason, not a traceback
        print(f"error: {exc}", file=sys.stderr)
        return 2
    total = trainer.config.episodes
    bar = None
    if not args.no_progress:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=trainer.episode, unit="ep", desc=trainer.config.name, dynamic_ncols=True)

    def on_episode(row):
        if bar is not None:
            bar.update(1)
            bar.set_postfix(ret=f"{row['return']:.1f}", succ=f"{row['success_rate']:.2f}",
                            eps=f"{row['epsilon']:.3f}", sps=f"{row['steps_per_s']:.0f}", refresh=False)

    resume = _resume_command(args, out)
    previous = signal.getsignal(signal.SIGINT)
    pre_bar = None
    if not args.no_progress and trainer.demos is not None and trainer.pretrain_steps < trainer.config.demo_pretrain_steps:
        from tqdm import tqdm

        pre_bar = tqdm(total=trainer.config.demo_pretrain_steps, initial=trainer.pretrain_steps, unit="step",
                       desc=f"pre-training on {len(trainer.demos)} demonstration transitions", dynamic_ncols=True)

    def on_pretrain(step, loss):
        if pre_bar is not None:
            pre_bar.update(1)
            if step % 100 == 0:
                pre_bar.set_postfix(loss=f"{loss:.3f}", refresh=False)
            if step == trainer.config.demo_pretrain_steps:
                pre_bar.close()

    def stop(signum, frame):
        trainer.request_stop()
        signal.signal(signal.SIGINT, signal.default_int_handler)  # a second Ctrl-C quits at once
        print("\nstopping after the running episode(s); Ctrl-C again to quit without a new checkpoint",
              file=sys.stderr)

    in_main_thread = threading.current_thread() is threading.main_thread()
    if in_main_thread:
        signal.signal(signal.SIGINT, stop)
    try:
        trainer.run(on_episode, on_pretrain)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
        saved = out / TRAINING_CHECKPOINT
        where = (f"episodes after the last checkpoint ({saved}, written every {trainer.config.sync_every} "
                 "episodes and on the first Ctrl-C) are run again" if saved.exists()
                 else "no checkpoint was written yet")
        print(f"interrupted at episode {trainer.episode}: {where}; resume with:\n  {resume}", file=sys.stderr)
        return 130
    finally:
        if in_main_thread:
            signal.signal(signal.SIGINT, previous)
        if bar is not None:
            bar.close()
    if trainer.stop_requested and trainer.episode < trainer.config.episodes:
        print(f"interrupted: {trainer.episode} of {trainer.config.episodes} episodes done, checkpoint "
              f"{out / TRAINING_CHECKPOINT}; resume with:\n  {resume}", file=sys.stderr)
        return 130
    recent = trainer.history[-WINDOW:]
    rate = sum(r["success"] for r in recent) / max(len(recent), 1)
    print(f"{trainer.config.name}: {trainer.episode} episodes, {trainer.env_steps} env steps, "
          f"{trainer.gradient_steps} gradient steps in {trainer.wall_s:.0f} s; "
          f"success over the last {len(recent)} episodes {rate:.0%}")
    print(f"policy checkpoint {out / POLICY_CHECKPOINT}; log {out / LOG_NAME}; plot {out / PLOT_NAME}"
          + (f"; TensorBoard {trainer.tensorboard_dir}" if trainer.tensorboard_dir is not None else ""))
    return 0


def _resume_command(args, out: Path) -> str:
    """The command line that continues this run (the options that shape it, and --resume)."""
    import shlex

    parts = ["marinetraffic", "train", "dqn", "--config", args.config, "--seed", str(args.seed), "--out", str(out)]
    if args.episodes is not None:
        parts += ["--episodes", str(args.episodes)]
    if args.scenario:
        parts += ["--scenario", args.scenario]
    if args.num_envs:
        parts += ["--num-envs", str(args.num_envs)]
    if args.snapshot_every:
        parts += ["--snapshot-every", str(args.snapshot_every)]
    parts += tensorboard_argv(args.tensorboard)
    return " ".join(shlex.quote(p) for p in parts) + " --resume"
