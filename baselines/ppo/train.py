"""PPO (Schulman et al. 2017) on the batched env, CleanRL-style (``ppo_continuous_action.py``): the whole loop in
this file, top to bottom.

Per iteration:

1. **Rollout**: ``num_steps`` steps of every family's batched env (:mod:`.families`: one
   :func:`~marinetraffic.envs.vector.make_vector_env` per distribution, stepped in turn); one forward pass over the
   stacked, normalised observations of all copies gives the Gaussian actions, log-probabilities and values.  The
   observation normaliser (:class:`.network.RunningMeanStd`) is updated with each step's raw observations; rewards
   are scaled by the running standard deviation of each copy's discounted return (Gymnasium's ``NormalizeReward``).
   The batched envs auto-reset on the same step (``infos["final_obs"]``): a time-limit truncation bootstraps its
   reward with gamma * V(final observation), a termination does not.  With ``prior_limit`` > 0 (``ppo-v7``) the
   env's rudder is the sampled action plus a course-keeping PD law on the observation (:mod:`.steering_prior`);
   the log-probabilities stay those of the sampled action.
   **Training reward** (a deviation from the env's, stated in the model card): the env's reward minus
   ``collision_penalty`` (1 000) on a collision and ``wandering_penalty`` (100) on wandering.  The paper's step
   reward holds r3 = -d_wp / 4, so far from the destination (15 L: -3.75 a step, about -375 over the 100-step
   horizon of gamma 0.99) ending the episode on an obstacle (-100 or -200) is worth more than sailing on; with the
   extra penalties every ending but the goal costs more than any continuation.  Optionally
   (``clearance_weight`` > 0, off in the default config ``ppo``, on in ``ppo-clearance``) an episode is also
   charged ``clearance_weight * (1 - C(d_min))``, C the score's clearance credit of the smallest hull clearance
   the observation showed over the episode, on the steps that lower that minimum (:mod:`.shaping`).  Optionally
   (``port_turn_weight`` > 0, on in ``ppo-colregs`` and ``ppo-v4``) each step is charged
   ``port_turn_weight * max(0, -r')`` while a head-on or crossing give-way risk persists (:mod:`.colreg_shaping`,
   the judge's classifier on the observation).  Optionally (``port_alteration_weight`` > 0, on in ``ppo-v5``)
   each step is charged ``port_alteration_weight * max(0, a - 5 deg)``, a the course alteration to port since the
   onset of a head-on, crossing give-way or crossing stand-on encounter, held while a neighbour closes
   (:class:`.colreg_shaping.PortAlterationCharge`: what the judge measures for Rules 14, 15 and 17(c)).
   Optionally (``apparent_alteration_weight`` > 0, on in ``ppo-v11``) a head-on, crossing give-way or overtaking
   encounter costs ``apparent_alteration_weight * max(0, 1 - a / A)``, a its largest alteration (to starboard in
   the first two), A ``apparent_alteration_deg`` (30 deg, the judge's threshold, unless set), owed at its onset and
   refunded on the steps that turn
   (:class:`.colreg_shaping.ApparentAlterationCharge`: the judge's Rule 8(b) readily apparent action).
   Optionally (``progress_weight`` > 0, off in every named config:
   tried in pilots, model card) the potential-based term gamma Phi(s') - Phi(s), Phi = -weight d_wp
   (:mod:`.progress_shaping`).  Logged returns are the env's.  With ``reward_norm_per_family`` (``ppo-v4``) each
   family's copies have their own running return std, so that the long routes of the Imazu-like families
   (r3 = -d_wp / 4 over 96 L) do not set every family's scale.
2. **GAE** (lambda ``gae_lambda``) over the rollout, then ``update_epochs`` passes of ``num_minibatches`` shuffled
   minibatches: the clipped surrogate objective (``clip_coef``) on normalised advantages, the clipped value loss,
   minus ``ent_coef`` x entropy, plus ``mean_bound_coef`` x the squared excess of the Gaussian's mean beyond the
   action range [-1, 1] (:func:`.network.mean_bound_loss`; ``ppo-v4``), gradients clipped to ``max_grad_norm``;
   Adam with the learning rate annealed linearly to 0 over ``total_steps``.  ``max_log_std`` (``ppo-v4``) caps the
   exploration noise.  Why both (model card): the colregs run's noise grew to a std of 1.31 on a [-1, 1] rudder,
   and in full-rudder turns its mean stayed above +1 (up to +9.6) whatever the course error, so the clipped
   command no longer depended on it: its deterministic policy circles near the start of about a fifth of the
   dynamic episodes.

The run ends at ``total_steps`` env steps or after ``time_limit_s`` wall seconds (the last iteration finishes), and
writes ``policy.pt`` (shipped as ``checkpoints/ppo.pt``), the CSV log and the training curve.  A training checkpoint
``last.pt`` is written atomically every ``checkpoint_every`` iterations; ``--resume`` restores the networks, Adam,
both normalisers, the counters and the log and carries on with fresh episodes (the envs restart on the seeds of
the next restart index, :func:`.families.family_seed_base`), so a resumed run is deterministic but not the same
run as an uninterrupted one.  torch runs on one thread.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from marinetraffic.envs.observations import OWN_NAMES
from marinetraffic.envs.rewards import ENDINGS, END_COLLISION, END_GOAL, END_TIME, END_WANDERING
from marinetraffic.evaluation.clearance import DEFAULT_BANDS
from marinetraffic.extras import MissingExtra, require
from marinetraffic.trainlog import (CURVE_NAME, TensorBoardLog, add_tensorboard_option, require_tensorboard,
                                   tensorboard_dir)

torch = require("torch", "the PPO trainer")

from .checkpoint import (ACTION_SIZES, KIND_POLICY, KIND_TRAINING, CheckpointError, load_checkpoint,
                         save_checkpoint, stamp)
from .families import (MIXTURE, MIXTURE_V4, MIXTURE_V5, MIXTURE_V6, MIXTURE_V7, MIXTURE_V8, MIXTURE_V9, Family,
                       family_seed_base, pilot_families)
from .network import ActorCritic, RunningMeanStd, mean_bound_loss
from .colreg_shaping import (APPARENT_ALTERATION_DEG, ApparentAlterationCharge, PortAlterationCharge,
                             check_full_refund_deg, give_way_duty, observed_situations, port_turn_charge)
from .progress_shaping import progress_term
from .steering_prior import CONFIG_FIELDS as PRIOR_CONFIG_FIELDS, SteeringPrior
from .shaping import clearance_charge, observed_clearance_L

OBSERVATION = "neighbours"
ACTION = "continuous-normalised"
ACTIONS = tuple(ACTION_SIZES)
"""The env action modes the trainer serves: the rudder fraction alone (the default), or ``rudder+speed``: [rudder
fraction, speed fraction] (the propeller through the hull's telegraph: -1 its lowest validated speed, 0 the design
speed)."""
TRAINING_CHECKPOINT = "last.pt"
POLICY_CHECKPOINT = "policy.pt"
LOG_NAME = "iterations.csv"
MAX_RAYS = 64  # --rays: the checkpoint format holds observations of at most 512 values (checkpoint.py)
WINDOW = 200  # episodes in the success-rate window (over all families)
CLEARANCE_WEIGHT = 200.0  # ppo-clearance: a pass at the near-miss edge costs 100, as wandering does (model card)
PORT_TURN_WEIGHT = 20.0  # ppo-colregs: a hard port turn (r' about -0.4) while a give-way risk persists costs ~8 a step
MAX_LOG_STD_V4 = -1.0    # ppo-v4: exploration noise at most 0.37 of the rudder range (the colregs run's grew to 1.31)
RAYS_V6 = 16  # ppo-v6: a ray every 22.5 deg, to 10 L (the env's default range)
PRIOR_LIMIT_V7 = 0.5  # ppo-v7: the course-keeping prior up to half rudder (17.5 deg), the network's [-1.5, 1.5] over it
PRIOR_GATE_V8 = (1.0, 4.0)  # ppo-v8: the prior off while a body would pass within 1 L, whole from 4 L (the score's
                            # near-miss edge and preferred passing distance; steering_prior.py)
PORT_ALTERATION_WEIGHT = 20.0  # ppo-v5: a 15 deg port alteration held under a duty costs 3.5 a step (model card)
APPARENT_ALTERATION_WEIGHT = 50.0  # ppo-v11: a give-way encounter without a 30 deg alteration costs up to 50, about
                                   # what 20 steps 30 deg off the waypoint's bearing cost in r2 (colreg_shaping)


@dataclass(frozen=True)
class PPOConfig:
    """Hyper-parameters (CleanRL's continuous-action defaults unless noted)."""

    name: str = "ppo"
    families: tuple[Family, ...] = MIXTURE
    hidden: tuple[int, ...] = (64, 64)
    num_steps: int = 64                 # rollout length per copy (CleanRL 2048 with 1 env; here ~200 copies)
    total_steps: int = 20_000_000
    time_limit_s: float | None = None
    learning_rate: float = 5e-4        # CleanRL 3e-4: the pilot's approx KL stayed at 0.001-0.003
    anneal_lr: bool = True
    gamma: float = 0.99
    gae_lambda: float = 0.95
    num_minibatches: int = 8
    update_epochs: int = 6
    clip_coef: float = 0.2
    clip_vloss: bool = True
    ent_coef: float = 0.001
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    initial_log_std: float = -0.5
    reward_clip: float = 10.0
    collision_penalty: float = 1000.0   # ours: added to the env's -100/-200 (see module docstring)
    wandering_penalty: float = 100.0    # ours: the paper's wandering ending costs nothing
    clearance_weight: float = 0.0       # ours: weight of the episode clearance term (.shaping); 0 = off
    port_turn_weight: float = 0.0       # ours: weight of the give-way port-turn charge (.colreg_shaping); 0 = off
    port_alteration_weight: float = 0.0  # ours: weight of the charge on a port alteration held from an encounter's
                                         # onset (.colreg_shaping.PortAlterationCharge); 0 = off
    progress_weight: float = 0.0        # ours: weight of the potential-based progress term (.progress_shaping); 0 = off
    apparent_alteration_weight: float = 0.0  # ours: the charge on a give-way encounter whose alteration stays short
                                             # of 30 deg (.colreg_shaping.ApparentAlterationCharge); 0 = off
    apparent_alteration_deg: float = APPARENT_ALTERATION_DEG  # ours: the alteration that earns that term's whole
                                                              # refund (the judge's 30 deg by default)
    max_log_std: float | None = None    # ours: ceiling on the Gaussian's log std (None = none; see the model card)
    mean_bound_coef: float = 0.0        # ours: weight of the loss on the mean outside [-1, 1] (network.mean_bound_loss)
    reward_norm_per_family: bool = False  # ours: one running return std per family instead of one for all copies
    rays: int = 0                       # ours: range rays to land appended to the observation (env option rays=K,
                                        # marinetraffic.envs.rays; the policy declares it); 0 = off
    prior_limit: float = 0.0            # ours: the course-keeping prior's largest rudder (.steering_prior); 0 = off
    prior_kp: float = SteeringPrior.kp  # ours: its gain on the course error to the waypoint (LOS-PID's)
    prior_kd: float = SteeringPrior.kd_nd  # ours: its gain on the yaw rate r' (LOS-PID's)
    prior_gate_near: float = SteeringPrior.gate_near  # ours: the prior is off while a body would pass within this
                                                      # clearance (L; .steering_prior) ...
    prior_gate_far: float = SteeringPrior.gate_far    # ... and whole from this one; 0 and 0 = no gate
    log_give_way: bool | None = None    # classify the neighbours for the log's give-way columns; None = when the
                                        # port-turn term is on (it needs the classification anyway)
    action: str = ACTION                # ours: the env action mode (ACTIONS); the prior steers the rudder alone
    checkpoint_every: int = 20

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["families"] = [dataclasses.asdict(f) for f in self.families]
        d["hidden"] = list(self.hidden)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "PPOConfig":
        d = dict(d)
        d["families"] = tuple(Family(**f) for f in d["families"])
        d["hidden"] = tuple(d["hidden"])
        return cls(**d)

    @property
    def logs_give_way(self) -> bool:
        """Whether the rollout classifies every copy's neighbours (``log_give_way``, by default with the port-turn
        term): measured 3.3-3.4 ms of CPU a rollout step at 148 copies (17.6-18.3 ms with it, 14.3-14.9 without;
        random rudders, load 1.9), spent only on the log's give-way columns otherwise."""
        return self.port_turn_weight > 0.0 if self.log_give_way is None else bool(self.log_give_way)

    @property
    def observation_options(self) -> dict:
        """The env's observation options this config trains with (and its policy declares): the rays, if any."""
        return {"rays": self.rays} if self.rays else {}

    @property
    def steering_prior(self) -> SteeringPrior | None:
        """The course-keeping prior added to the network's rudder (None: off)."""
        if self.prior_limit == 0.0:
            return None
        return SteeringPrior(**{key: getattr(self, field) for key, field in PRIOR_CONFIG_FIELDS.items()})

    @property
    def batch_size(self) -> int:
        return self.num_steps * sum(f.num_envs for f in self.families)


CONFIGS: dict[str, PPOConfig] = {
    "ppo": PPOConfig(),
    "ppo-clearance": PPOConfig(name="ppo-clearance", clearance_weight=CLEARANCE_WEIGHT),
    "ppo-colregs": PPOConfig(name="ppo-colregs", clearance_weight=CLEARANCE_WEIGHT, port_turn_weight=PORT_TURN_WEIGHT),
    "ppo-v4": PPOConfig(name="ppo-v4", families=MIXTURE_V4, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5,
                        reward_norm_per_family=True),
    "ppo-v5": PPOConfig(name="ppo-v5", families=MIXTURE_V5, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, port_alteration_weight=PORT_ALTERATION_WEIGHT,
                        max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5, reward_norm_per_family=True),
    "ppo-v6": PPOConfig(name="ppo-v6", families=MIXTURE_V6, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, port_alteration_weight=PORT_ALTERATION_WEIGHT,
                        max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5, reward_norm_per_family=True, rays=RAYS_V6),
    "ppo-v7": PPOConfig(name="ppo-v7", families=MIXTURE_V4, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, port_alteration_weight=PORT_ALTERATION_WEIGHT,
                        max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5, reward_norm_per_family=True,
                        prior_limit=PRIOR_LIMIT_V7),
    "ppo-v8": PPOConfig(name="ppo-v8", families=MIXTURE_V4, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, port_alteration_weight=PORT_ALTERATION_WEIGHT,
                        max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5, reward_norm_per_family=True,
                        prior_limit=PRIOR_LIMIT_V7, prior_gate_near=PRIOR_GATE_V8[0], prior_gate_far=PRIOR_GATE_V8[1]),
    "ppo-v9": PPOConfig(name="ppo-v9", families=MIXTURE_V6, clearance_weight=CLEARANCE_WEIGHT,
                        port_turn_weight=PORT_TURN_WEIGHT, max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5,
                        reward_norm_per_family=True, rays=RAYS_V6, prior_limit=PRIOR_LIMIT_V7,
                        prior_gate_near=PRIOR_GATE_V8[0], prior_gate_far=PRIOR_GATE_V8[1]),
    "ppo-v10": PPOConfig(name="ppo-v10", families=MIXTURE_V7, clearance_weight=CLEARANCE_WEIGHT,
                         port_turn_weight=PORT_TURN_WEIGHT, max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5,
                         reward_norm_per_family=True, prior_limit=PRIOR_LIMIT_V7,
                         prior_gate_near=PRIOR_GATE_V8[0], prior_gate_far=PRIOR_GATE_V8[1]),
    "ppo-v11": PPOConfig(name="ppo-v11", families=MIXTURE_V7, clearance_weight=CLEARANCE_WEIGHT,
                         port_turn_weight=PORT_TURN_WEIGHT, apparent_alteration_weight=APPARENT_ALTERATION_WEIGHT,
                         max_log_std=MAX_LOG_STD_V4, mean_bound_coef=0.5, reward_norm_per_family=True,
                         prior_limit=PRIOR_LIMIT_V7, prior_gate_near=PRIOR_GATE_V8[0],
                         prior_gate_far=PRIOR_GATE_V8[1]),
}
"""Named configs of ``marinetraffic train ppo --config``: ``ppo`` (the default) trained the card's first run; the
model card names the config of the shipped checkpoint."""
# ppo-v12: ppo-v11 with the clearance charge doubled and the speed action (session 15's best measured run, shipped in
# session 16); ppo-v13: ppo-v12 with the range rays and four channel families, two with a slower ship ahead
CONFIGS["ppo-v12"] = dataclasses.replace(CONFIGS["ppo-v11"], name="ppo-v12", clearance_weight=2 * CLEARANCE_WEIGHT,
                                         action="rudder+speed")
CONFIGS["ppo-v13"] = dataclasses.replace(CONFIGS["ppo-v12"], name="ppo-v13", families=MIXTURE_V8, rays=RAYS_V6)
# ppo-v14: ppo-v12 with static-legs-v1's routes in random wind and current (no earlier family has weather)
CONFIGS["ppo-v14"] = dataclasses.replace(CONFIGS["ppo-v12"], name="ppo-v14", families=MIXTURE_V9)


@dataclass
class _Stats:
    """Episodes finished since the start, per family, for the log."""

    recent: list = field(default_factory=list)  # (family, ending, return, min observed clearance) of recent episodes
    episodes: int = 0
    duty_steps: int = 0       # copy-steps under a give-way duty (.colreg_shaping), this iteration
    port_duty_steps: int = 0  # ... of which turning to port (r' < 0)
    mean_outside: int = 0     # copy-steps whose Gaussian mean lay outside the action range [-1, 1], this iteration
    alteration_steps: int = 0  # copy-steps charged for a port alteration (.colreg_shaping.PortAlterationCharge)
    apparent_credits: list = field(default_factory=list)  # final credits of the give-way encounters closed this
                                                           # iteration (.colreg_shaping.ApparentAlterationCharge)


class Trainer:
    def __init__(self, config: PPOConfig, *, seed: int = 0, out: str | os.PathLike | None = None,
                 resume: bool = False, tensorboard: str | os.PathLike | None = None, torch_threads: int = 1):
        from marinetraffic.envs.vector import make_vector_env

        self.config = config
        self.seed = int(seed)
        self.out = Path(out) if out is not None else None
        torch.set_num_threads(int(torch_threads))
        torch.manual_seed(self.seed)
        self.rng = np.random.default_rng(self.seed)
        if config.action not in ACTIONS:
            raise ValueError(f"the PPO trainer serves the action modes {', '.join(ACTIONS)}, not {config.action!r}")
        self.envs = [make_vector_env(f.num_envs, f.resolved(), observation=OBSERVATION, action=config.action,
                                     **config.observation_options) for f in config.families]
        sizes = {e.single_observation_space.shape for e in self.envs}
        if len(sizes) != 1:
            raise ValueError(f"the families' observations differ in shape: {sorted(sizes)}")
        self.obs_size = int(self.envs[0].single_observation_space.shape[0])
        self.action_size = int(self.envs[0].single_action_space.shape[0])
        self.observation_names = list(self.envs[0]._sampler.observation_names)
        # the shaping terms read the neighbours observation's own columns, which come before the rays
        self._neighbours_columns = self.obs_size - config.rays
        self._prior = config.steering_prior  # the course-keeping prior added to the network's rudder, or None
        self._mean_bound = 1.0 if self._prior is None else self._prior.mean_bound
        if config.port_turn_weight > 0.0 and config.log_give_way is False:
            raise ValueError("the port-turn term classifies the neighbours anyway: log_give_way cannot be off with it")
        self.net = ActorCritic(self.obs_size, self.action_size, config.hidden, config.initial_log_std,
                               config.max_log_std)
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=config.learning_rate, eps=1e-5, foreach=False)
        self.obs_rms = RunningMeanStd(self.obs_size)
        self.n_copies = sum(f.num_envs for f in config.families)
        # one return normaliser for all copies, or one per family (``reward_norm_per_family``): a family of long
        # routes (r3 = -d_wp / 4 over a 96 L route) otherwise sets the scale every family's rewards are divided by
        self.ret_rms = [RunningMeanStd(1) for _ in (config.families if config.reward_norm_per_family else (None,))]
        self._disc_return = np.zeros(self.n_copies)
        self._penalty = {END_COLLISION: config.collision_penalty, END_WANDERING: config.wandering_penalty}
        # one port-alteration state per family (each family's copies are stepped and reset by their own env)
        self._alteration = ([PortAlterationCharge(f.num_envs, config.port_alteration_weight) for f in config.families]
                            if config.port_alteration_weight > 0.0 else None)
        self._apparent = ([ApparentAlterationCharge(f.num_envs, config.apparent_alteration_weight,
                                                    config.apparent_alteration_deg)
                           for f in config.families] if config.apparent_alteration_weight > 0.0 else None)
        self._slices = np.cumsum([0] + [f.num_envs for f in config.families])
        self.iteration = 0
        self.env_steps = 0
        self.wall_s = 0.0
        self.cpu_s = 0.0
        self.restart = 0
        self.history: list[dict] = []
        self.stats = _Stats()
        self.stop_requested = False
        self.tensorboard_dir = Path(tensorboard) if tensorboard else None
        if self.tensorboard_dir is not None:
            require_tensorboard()
        if resume:
            self._resume()
        self._obs = self._reset_envs()

    # ---- environments ---------------------------------------------------------------------------------------------

    def _reset_envs(self) -> np.ndarray:
        parts = []
        for i, env in enumerate(self.envs):
            obs, _ = env.reset(seed=family_seed_base(self.seed, i, self.restart))
            parts.append(obs)
        self._ep_return = np.zeros(self.n_copies)
        self._ep_min_clearance = np.full(self.n_copies, np.inf)
        return np.concatenate(parts).astype(np.float32)

    def _step_envs(self, actions: np.ndarray):
        """Step every family with its slice of ``actions``: stacked (obs, rewards, terminated, truncated) and the
        (copy index, final observation) of the truncated copies and (family, ending, return, min observed
        clearance) of ended episodes."""
        obs, rew, term, trunc, truncated_final, ended = [], [], [], [], [], []  # r is a copy: the env keeps none
        for f, env in enumerate(self.envs):
            lo, hi = self._slices[f], self._slices[f + 1]
            o, r, te, tr, info = env.step(actions[lo:hi])
            obs.append(o), rew.append(r), term.append(te), trunc.append(tr)
            after = o  # what each copy's own episode looks like after the step (an ended one: its final obs)
            if "final_obs" in info:
                after = np.where(info["_final_obs"][:, None], info["final_obs"], o)
            after = after[:, :self._neighbours_columns]
            mine = self._ep_min_clearance[lo:hi]
            before = mine.copy()
            np.minimum(mine, observed_clearance_L(after), out=mine)
            if self.config.clearance_weight > 0.0:
                r -= clearance_charge(before, mine, self.config.clearance_weight)
            if self.config.progress_weight > 0.0:
                r += progress_term(self._obs[lo:hi, :self._neighbours_columns], after, te, self.config.gamma,
                                   self.config.progress_weight)
            codes = None  # the observed situations, classified once for the log and the COLREG terms
            if self.config.logs_give_way or self._alteration is not None or self._apparent is not None:
                codes = observed_situations(after, persisting_only=True)
            if self.config.logs_give_way:  # the log's port-turn rate under a duty (and the port-turn term's gate)
                duty = give_way_duty(after, codes)
                port = duty & (after[:, OWN_NAMES.index("r")] < 0.0)
                self.stats.duty_steps += int(duty.sum())
                self.stats.port_duty_steps += int(port.sum())
                if self.config.port_turn_weight > 0.0:
                    r -= port_turn_charge(after, self.config.port_turn_weight, duty)
            if self._alteration is not None:
                charge = self._alteration[f].step(after, te | tr, codes)
                self.stats.alteration_steps += int(np.count_nonzero(charge))
                r -= charge
            if self._apparent is not None:
                r -= self._apparent[f].step(after, te | tr, codes)
                self.stats.apparent_credits += self._apparent[f].take_closed()
            if "final_info" in info:
                fin = info["final_info"]
                for i in np.flatnonzero(info["_final_info"]):
                    end = ENDINGS[int(fin["end"][i])]
                    ended.append((f, end, float(fin["return"][i]), float(mine[i])))
                    mine[i] = np.inf
                    r[i] -= self._penalty.get(end, 0.0)
                    if tr[i]:
                        truncated_final.append((lo + i, info["final_obs"][i]))
        return (np.concatenate(obs).astype(np.float32), np.concatenate(rew), np.concatenate(term),
                np.concatenate(trunc), truncated_final, ended)

    # ---- the loop -------------------------------------------------------------------------------------------------

    def run(self, on_iteration=None) -> list[dict]:
        cfg = self.config
        n, T = self.n_copies, cfg.num_steps
        obs_buf = np.zeros((T, n, self.obs_size), dtype=np.float32)
        act_buf = np.zeros((T, n, self.action_size), dtype=np.float32)
        logp_buf = np.zeros((T, n), dtype=np.float32)
        val_buf = np.zeros((T, n), dtype=np.float32)
        rew_buf = np.zeros((T, n), dtype=np.float32)
        done_buf = np.zeros((T, n), dtype=np.float32)
        total_iterations = max(1, cfg.total_steps // cfg.batch_size)
        tb = TensorBoardLog(self.tensorboard_dir, purge_step=self.env_steps) if self.tensorboard_dir else None
        self._open_log()
        wall0, cpu0 = time.perf_counter() - self.wall_s, time.process_time() - self.cpu_s
        try:
            while self.env_steps < cfg.total_steps and not self.stop_requested:
                if cfg.time_limit_s is not None and self.wall_s >= cfg.time_limit_s:
                    break
                if cfg.anneal_lr:
                    frac = 1.0 - min(self.iteration, total_iterations - 1) / total_iterations
                    if cfg.time_limit_s is not None:  # anneal over whichever budget ends first
                        frac = min(frac, max(0.0, 1.0 - self.wall_s / cfg.time_limit_s))
                    lr = max(frac, 0.02) * cfg.learning_rate
                    for g in self.optimizer.param_groups:
                        g["lr"] = lr
                t_roll = time.perf_counter()
                for t in range(T):
                    self.obs_rms.update(self._obs)
                    x = torch.from_numpy(self.obs_rms.normalise(self._obs))
                    with torch.no_grad():
                        dist = self.net.distribution(x)
                        self.stats.mean_outside += int((dist.mean.abs() > self._mean_bound).sum())
                        action = dist.sample()
                        logp = dist.log_prob(action).sum(-1)
                        value = self.net.value(x)
                    obs_buf[t] = x.numpy()
                    act_buf[t] = action.numpy()
                    logp_buf[t] = logp.numpy()
                    val_buf[t] = value.numpy()
                    env_action = action.numpy().astype(np.float64)
                    if self._prior is not None:
                        env_action = self._prior.apply(env_action, self._obs, self._neighbours_columns)
                    next_obs, reward, term, trunc, truncated_final, ended = self._step_envs(env_action)
                    self._ep_return += reward
                    reward = self._scale_rewards(reward, term | trunc)
                    if truncated_final:
                        idx = [i for i, _ in truncated_final]
                        fin = np.stack([o for _, o in truncated_final]).astype(np.float32)
                        with torch.no_grad():
                            boot = self.net.value(torch.from_numpy(self.obs_rms.normalise(fin))).numpy()
                        reward[idx] += cfg.gamma * boot
                    rew_buf[t] = reward
                    done_buf[t] = (term | trunc).astype(np.float32)
                    self._record(ended)
                    self._obs = next_obs
                self.env_steps += T * n
                t_learn = time.perf_counter()
                losses = self._update(obs_buf, act_buf, logp_buf, val_buf, rew_buf, done_buf)
                self.iteration += 1
                self.wall_s = time.perf_counter() - wall0
                self.cpu_s = time.process_time() - cpu0
                row = self._row(losses, t_learn - t_roll, time.perf_counter() - t_learn, T * n)
                self.stats.duty_steps = self.stats.port_duty_steps = self.stats.mean_outside = 0
                self.stats.alteration_steps = 0
                self.stats.apparent_credits = []
                self.history.append(row)
                self._log(row)
                if tb is not None:
                    tb.scalars(self.env_steps, {k: v for k, v in row.items() if k not in ("iteration", "env_steps")})
                if on_iteration is not None:
                    on_iteration(row)
                if self.out is not None and self.iteration % cfg.checkpoint_every == 0:
                    self.save_training_checkpoint()
            if self.out is not None:
                self.save_training_checkpoint()
                self.save_policy_checkpoint(self.out / POLICY_CHECKPOINT)
                self.plot(self.out / CURVE_NAME)
        finally:
            self._close_log()
            if tb is not None:
                tb.close()
        return self.history

    def request_stop(self) -> None:
        self.stop_requested = True

    def _scale_rewards(self, reward: np.ndarray, done: np.ndarray) -> np.ndarray:
        """Rewards divided by the running std of the discounted return (NormalizeReward), clipped."""
        self._disc_return = self._disc_return * self.config.gamma + reward
        if len(self.ret_rms) == 1:
            self.ret_rms[0].update(self._disc_return[:, None])
            std = np.full(self.n_copies, math.sqrt(self.ret_rms[0].var[0] + 1e-8))
        else:
            std = np.empty(self.n_copies)
            for f, rms in enumerate(self.ret_rms):
                lo, hi = self._slices[f], self._slices[f + 1]
                rms.update(self._disc_return[lo:hi, None])
                std[lo:hi] = math.sqrt(rms.var[0] + 1e-8)
        self._disc_return[done] = 0.0
        scaled = reward / std
        return np.clip(scaled, -self.config.reward_clip, self.config.reward_clip).astype(np.float32)

    def _record(self, ended) -> None:
        for f, end, ret, clearance in ended:
            self.stats.recent.append((f, end, ret, clearance))
            self.stats.episodes += 1
        if len(self.stats.recent) > WINDOW * 4:
            del self.stats.recent[:-WINDOW * 2]

    def _update(self, obs_buf, act_buf, logp_buf, val_buf, rew_buf, done_buf) -> dict:
        cfg = self.config
        T, n = rew_buf.shape
        with torch.no_grad():
            x = torch.from_numpy(self.obs_rms.normalise(self._obs))
            next_value = self.net.value(x).numpy()
        # GAE; done_buf[t] = 1 when the episode ended at step t (the next observation starts a new one).
        adv = np.zeros((T, n), dtype=np.float32)
        last = np.zeros(n, dtype=np.float32)
        for t in reversed(range(T)):
            nv = next_value if t == T - 1 else val_buf[t + 1]
            nonterminal = 1.0 - done_buf[t]
            delta = rew_buf[t] + cfg.gamma * nv * nonterminal - val_buf[t]
            last = delta + cfg.gamma * cfg.gae_lambda * nonterminal * last
            adv[t] = last
        returns = adv + val_buf
        b_obs = torch.from_numpy(obs_buf.reshape(T * n, -1))
        b_act = torch.from_numpy(act_buf.reshape(T * n, -1))
        b_logp = torch.from_numpy(logp_buf.reshape(-1))
        b_adv = torch.from_numpy(adv.reshape(-1))
        b_ret = torch.from_numpy(returns.reshape(-1))
        b_val = torch.from_numpy(val_buf.reshape(-1))
        size = T * n
        mb = max(1, size // cfg.num_minibatches)
        pg_l, v_l, ent_l, kl_l, clip_l = [], [], [], [], []
        for _ in range(cfg.update_epochs):
            order = torch.from_numpy(self.rng.permutation(size))
            for start in range(0, size, mb):
                i = order[start:start + mb]
                new_logp, entropy, new_v, new_mean = self.net.evaluate(b_obs[i], b_act[i])
                log_ratio = new_logp - b_logp[i]
                ratio = log_ratio.exp()
                with torch.no_grad():
                    kl_l.append(float(((ratio - 1) - log_ratio).mean()))
                    clip_l.append(float(((ratio - 1.0).abs() > cfg.clip_coef).float().mean()))
                a = b_adv[i]
                a = (a - a.mean()) / (a.std() + 1e-8)
                pg_loss = torch.max(-a * ratio, -a * ratio.clamp(1 - cfg.clip_coef, 1 + cfg.clip_coef)).mean()
                if cfg.clip_vloss:
                    v_clipped = b_val[i] + (new_v - b_val[i]).clamp(-cfg.clip_coef, cfg.clip_coef)
                    v_loss = 0.5 * torch.max((new_v - b_ret[i]) ** 2, (v_clipped - b_ret[i]) ** 2).mean()
                else:
                    v_loss = 0.5 * ((new_v - b_ret[i]) ** 2).mean()
                ent = entropy.mean()
                loss = pg_loss - cfg.ent_coef * ent + cfg.vf_coef * v_loss
                if cfg.mean_bound_coef > 0.0:
                    loss = loss + cfg.mean_bound_coef * mean_bound_loss(new_mean, self._mean_bound)
                self.optimizer.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(self.net.parameters(), cfg.max_grad_norm)
                self.optimizer.step()
                pg_l.append(float(pg_loss.detach())), v_l.append(float(v_loss.detach())), ent_l.append(float(ent.detach()))
        var_y = float(np.var(returns))
        explained = math.nan if var_y == 0 else 1.0 - float(np.var(returns - val_buf)) / var_y
        return {"policy_loss": float(np.mean(pg_l)), "value_loss": float(np.mean(v_l)),
                "entropy": float(np.mean(ent_l)), "approx_kl": float(np.mean(kl_l)),
                "clip_fraction": float(np.mean(clip_l)), "explained_variance": explained}

    # ---- log ------------------------------------------------------------------------------------------------------

    def _row(self, losses: dict, rollout_s: float, learn_s: float, rollout_steps: int = 0) -> dict:
        """The log row; ``give_way_share``, ``port_turn_in_give_way``, ``mean_outside_range`` and
        ``port_alteration_share`` (copy-steps charged by the port-alteration term) cover this iteration's rollout
        only."""
        recent = self.stats.recent[-WINDOW:]
        rate = lambda end: sum(e == end for _, e, _, _ in recent) / len(recent) if recent else math.nan  # noqa: E731
        seen = [c for _, _, _, c in recent if math.isfinite(c)]  # episodes that had anything in view
        row = {"iteration": self.iteration, "env_steps": self.env_steps, "episodes": self.stats.episodes,
               "wall_s": round(self.wall_s, 2), "cpu_s": round(self.cpu_s, 2),
               "return": float(np.mean([r for _, _, r, _ in recent])) if recent else math.nan,
               "success": rate(END_GOAL), "collision": rate(END_COLLISION), "wandering": rate(END_WANDERING),
               "time": rate(END_TIME),
               "near_miss": sum(c < DEFAULT_BANDS.near_miss_L for c in seen) / len(seen) if seen else math.nan,
               "median_clearance": float(np.median(seen)) if seen else math.nan,
               "give_way_share": (self.stats.duty_steps / max(1, rollout_steps) if self.config.logs_give_way
                                  else math.nan),
               "port_turn_in_give_way": (self.stats.port_duty_steps / self.stats.duty_steps
                                         if self.stats.duty_steps else math.nan),
               "mean_outside_range": self.stats.mean_outside / max(1, rollout_steps),
               "port_alteration_share": (self.stats.alteration_steps / max(1, rollout_steps)
                                         if self.config.port_alteration_weight > 0.0 else math.nan),
               "apparent_credit": (float(np.mean(self.stats.apparent_credits)) if self.stats.apparent_credits
                                   else math.nan),
               "lr": self.optimizer.param_groups[0]["lr"],
               "log_std": self._effective_log_std(), "rollout_s": round(rollout_s, 3),
               "learn_s": round(learn_s, 3)}
        row.update(losses)
        for f, fam in enumerate(self.config.families):
            mine = [e for g, e, _, _ in self.stats.recent if g == f][-50:]
            row[f"success/{fam.name}"] = sum(e == END_GOAL for e in mine) / len(mine) if mine else math.nan
        return row

    def _effective_log_std(self) -> float:
        """The mean log std the rollout samples with (the parameter under the ``max_log_std`` ceiling)."""
        log_std = self.net.log_std.detach()
        if self.config.max_log_std is not None:
            log_std = log_std.clamp(max=self.config.max_log_std)
        return float(log_std.mean())

    def _open_log(self) -> None:
        self._csv = None
        if self.out is None:
            return
        self.out.mkdir(parents=True, exist_ok=True)
        self._csv_file = open(self.out / LOG_NAME, "w", newline="")
        self._fields = list(self._row({k: 0.0 for k in ("policy_loss", "value_loss", "entropy", "approx_kl",
                                                          "clip_fraction", "explained_variance")}, 0, 0))
        self._csv = csv.DictWriter(self._csv_file, fieldnames=self._fields)
        self._csv.writeheader()
        self._csv.writerows(self.history)  # a resumed run rewrites the checkpoint's rows first
        self._csv_file.flush()

    def _log(self, row: dict) -> None:
        if self._csv is not None:
            self._csv.writerow(row)
            self._csv_file.flush()

    def _close_log(self) -> None:
        if self._csv is not None:
            self._csv_file.close()
            self._csv = None

    def plot(self, path) -> Path:
        return plot_history(self.history, path, title=f"{self.config.name} (seed {self.seed})")

    # ---- checkpoints ----------------------------------------------------------------------------------------------

    def _header(self, kind: str) -> dict:
        data = stamp()
        data.update({"kind": kind, "config": self.config.to_dict(), "observation": OBSERVATION,
                     "observation_size": self.obs_size, "observation_names": list(self.observation_names),
                     "action": self.config.action, "action_size": self.action_size, "seed": self.seed,
                     "iteration": self.iteration, "env_steps": self.env_steps,
                     "model": {k: v.detach().clone() for k, v in self.net.state_dict().items()},
                     "obs_rms": self.obs_rms.state_dict()})
        if self.config.observation_options:  # only when there are any: earlier checkpoints' bytes stay as they were
            data["observation_options"] = dict(self.config.observation_options)
        if self._prior is not None:  # likewise
            data["steering_prior"] = self._prior.to_dict()
        return data

    def save_policy_checkpoint(self, path) -> Path:
        data = self._header(KIND_POLICY)
        data["training"] = {"wall_s": self.wall_s, "cpu_s": self.cpu_s, "episodes": self.stats.episodes}
        return save_checkpoint(data, path)

    def save_training_checkpoint(self, path=None) -> Path:
        data = self._header(KIND_TRAINING)
        data.update({"optimizer": self.optimizer.state_dict(), "reward_rms": self._reward_rms_state(),
                     "counters": {"wall_s": self.wall_s, "cpu_s": self.cpu_s, "restart": self.restart,
                                  "episodes": self.stats.episodes},
                     "history": [dict(r) for r in self.history]})
        return save_checkpoint(data, path or self.out / TRAINING_CHECKPOINT)

    def _reward_rms_state(self):
        """The return normaliser's state: one state dict (the global normaliser, as before) or a list per family."""
        states = [rms.state_dict() for rms in self.ret_rms]
        return states if self.config.reward_norm_per_family else states[0]

    def _load_reward_rms(self, state) -> None:
        states = state if isinstance(state, list) else [state]
        if len(states) != len(self.ret_rms):
            raise ValueError(f"{len(states)} return normalisers saved, {len(self.ret_rms)} expected")
        for rms, st in zip(self.ret_rms, states):
            rms.load_state_dict(st)

    def _resume(self) -> None:
        if self.out is None:
            raise ValueError("resume needs the output folder of the interrupted run")
        path = self.out / TRAINING_CHECKPOINT
        if not path.exists():
            raise FileNotFoundError(f"nothing to resume: no {TRAINING_CHECKPOINT} in {self.out}")
        ckpt = load_checkpoint(path, kind=KIND_TRAINING)
        data = ckpt.data
        try:
            saved = PPOConfig.from_dict(data["config"])
        except (TypeError, KeyError, ValueError) as exc:
            raise CheckpointError(path, f"its config does not fit this trainer ({type(exc).__name__})") from None
        keep = ("total_steps", "time_limit_s")
        if dataclasses.replace(saved, **{k: getattr(self.config, k) for k in keep}) != self.config:
            raise CheckpointError(path, "it was trained with other settings; resume with the same options")
        if int(data["seed"]) != self.seed:
            raise CheckpointError(path, f"it was trained with seed {data['seed']}, not {self.seed}")
        if data["observation_size"] != self.obs_size:
            raise CheckpointError(path, "its observation size differs from the environment's")
        try:
            self.net.load_state_dict(data["model"])
            self.optimizer.load_state_dict(data["optimizer"])
            self.obs_rms.load_state_dict(data["obs_rms"])
            self._load_reward_rms(data["reward_rms"])
            counters = data["counters"]
            self.wall_s, self.cpu_s = float(counters["wall_s"]), float(counters["cpu_s"])
            self.restart = int(counters["restart"]) + 1
            self.stats.episodes = int(counters["episodes"])
            self.history = [dict(r) for r in data["history"]]
        except (KeyError, ValueError, RuntimeError, TypeError) as exc:
            raise CheckpointError(path, f"its training state does not fit this trainer ({type(exc).__name__}: "
                                        f"{str(exc)[:200]})") from None
        self.iteration, self.env_steps = int(data["iteration"]), int(data["env_steps"])


def plot_history(history: list[dict], path, *, title: str = "PPO") -> Path:
    """Episode return and success rate (window of the last episodes over all families), and the losses."""
    from marinetraffic.viz.training_curves import Curve, Panel, training_curves

    x = np.array([r["env_steps"] for r in history], dtype=float)
    return training_curves(x, [
        Panel(Curve(f"episode return (last {WINDOW})", [r["return"] for r in history], "tab:blue"),
              twin=Curve("success rate", [r["success"] for r in history], "tab:green"), twin_limits=(0.0, 1.0)),
        Panel(Curve("value loss", [r["value_loss"] for r in history], "tab:red", log=True),
              twin=Curve("collision rate", [r["collision"] for r in history], "tab:orange"), twin_limits=(0.0, 1.0)),
    ], path, title=title, xlabel="env steps", window=1)


# ---- command line (``marinetraffic train ppo``, the ``marinetraffic.trainers`` entry point) ------------------------

def build_parser(prog: str = "marinetraffic train ppo") -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=prog, description="Train the PPO baseline (Gaussian rudder on the neighbours observation) on the "
                               "mixture of training distributions in the batched env; writes iterations.csv, "
                               "last.pt, policy.pt and training.png.  Ctrl-C finishes the iteration and writes a "
                               "checkpoint.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
               "  marinetraffic train ppo --config ppo-v14 --seed 1 --total-steps 12000000 --out runs/ppo"
               "    (the shipped network)\n"
               "  marinetraffic train ppo --config ppo-v12 --wandering-penalty 300 --seed 1 --out runs/ppo-w300\n"
               "  marinetraffic train ppo --config ppo-v12 --apparent-alteration-deg 45 --seed 0 --out runs/ppo-45\n"
               "  marinetraffic train ppo --config ppo-v4 --rays 16 --seed 0 --time-limit 2640 --out runs/ppo-rays\n"
               "  marinetraffic train ppo --seed 0 --time-limit 2400 --out runs/ppo\n"
               "  marinetraffic train ppo --seed 0 --time-limit 2400 --out runs/ppo --resume\n"
               "  marinetraffic train ppo --pilot --total-steps 200000 --out runs/ppo-pilot")
    parser.add_argument("--config", choices=sorted(CONFIGS), default="ppo",
                        help="named hyper-parameters (default ppo; the model card names the shipped one's)")
    parser.add_argument("--clearance-weight", type=float, default=None, metavar="W",
                        help="override the config's clearance term weight (0 = off; see shaping.py)")
    parser.add_argument("--port-turn-weight", type=float, default=None, metavar="W",
                        help="override the config's give-way port-turn charge (0 = off; see colreg_shaping.py)")
    parser.add_argument("--port-alteration-weight", type=float, default=None, metavar="W",
                        help="override the config's charge on a port alteration held from an encounter's onset "
                             "(0 = off; see colreg_shaping.PortAlterationCharge)")
    parser.add_argument("--apparent-alteration-weight", type=float, default=None, metavar="W",
                        help="override the config's charge on a give-way encounter whose course alteration stays "
                             "short of 30 deg (0 = off; see colreg_shaping.ApparentAlterationCharge)")
    parser.add_argument("--apparent-alteration-deg", type=float, default=None, metavar="DEG",
                        help="override the alteration that earns that charge's whole refund (default 30, the judge's "
                             "readily apparent threshold; at most 90)")
    parser.add_argument("--progress-weight", type=float, default=None, metavar="W",
                        help="override the config's potential-based progress term (0 = off; see progress_shaping.py)")
    parser.add_argument("--wandering-penalty", type=float, default=None, metavar="P",
                        help="override the config's training charge on a wandering ending (default 100; the paper's "
                             "wandering costs nothing, and the step reward r3 = -d_wp / 4 makes leaving a route "
                             "early cheap)")
    parser.add_argument("--max-log-std", type=float, default=None, metavar="X",
                        help="override the config's ceiling on the exploration noise's log std")
    parser.add_argument("--mean-bound-coef", type=float, default=None, metavar="C",
                        help="override the config's weight of the loss on the Gaussian's mean outside [-1, 1]")
    parser.add_argument("--rays", type=int, default=None, metavar="K",
                        help="override the config's range rays to land appended to the observation (0 = none; the "
                             "policy declares them, so evaluation builds its env with them)")
    parser.add_argument("--steering-prior", type=float, default=None, metavar="LIMIT", dest="prior_limit",
                        help="override the config's course-keeping prior added to the rudder, capped at LIMIT of full "
                             "rudder (0 = off; see steering_prior.py)")
    parser.add_argument("--steering-prior-gate", type=float, nargs=2, default=None, metavar=("NEAR", "FAR"),
                        dest="prior_gate", help="override the config's gate on the prior: off while a body would "
                                                "pass within NEAR L, whole from FAR L (0 0 = no gate)")
    parser.add_argument("--action", choices=ACTIONS, default=None,
                        help="override the config's env action mode: the rudder alone, or rudder and speed (the "
                             "propeller: -1 the hull's lowest validated speed, 0 design, +1 full ahead)")
    parser.add_argument("--log-give-way", action=argparse.BooleanOptionalAction, default=None,
                        help="classify every copy's neighbours for the log's give-way columns (default: only when "
                             "the port-turn term is on, which needs it; about 3.4 ms of CPU a step at 148 copies)")
    parser.add_argument("--seed", type=int, default=0, help="run seed (network init, minibatches, episode seeds)")
    parser.add_argument("--out", default=None, help="output folder (default runs/ppo-seed<S>)")
    parser.add_argument("--total-steps", type=int, default=None, help="env steps to train for (default 20 000 000)")
    parser.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                        help="stop after this many wall seconds (the running iteration finishes; the learning "
                             "rate anneals over whichever budget ends first)")
    parser.add_argument("--pilot", action="store_true", help="a quarter of the env copies of each of the config's "
                                                             "families")
    parser.add_argument("--resume", action="store_true", help="continue the interrupted run in --out")
    add_tensorboard_option(parser)
    parser.add_argument("--no-progress", action="store_true", help="no per-iteration line")
    return parser


def cli_main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    changes = {}
    if args.total_steps is not None:
        changes["total_steps"] = args.total_steps
    if args.time_limit is not None:
        changes["time_limit_s"] = args.time_limit
    if args.pilot:
        changes["families"] = pilot_families(CONFIGS[args.config].families)
    for weight in ("clearance_weight", "port_turn_weight", "port_alteration_weight", "apparent_alteration_weight",
                   "progress_weight", "mean_bound_coef", "wandering_penalty"):  # weights >= 0
        value = getattr(args, weight)
        if value is None:
            continue
        if not (math.isfinite(value) and value >= 0.0):
            print(f"error: --{weight.replace('_', '-')} must be a finite number >= 0, got {value}", file=sys.stderr)
            return 2
        changes[weight] = value
    if args.apparent_alteration_deg is not None:
        try:
            changes["apparent_alteration_deg"] = check_full_refund_deg(args.apparent_alteration_deg)
        except ValueError as error:
            print(f"error: --apparent-alteration-deg: {error}", file=sys.stderr)
            return 2
    if args.max_log_std is not None:
        if not math.isfinite(args.max_log_std):
            print(f"error: --max-log-std must be a finite number, got {args.max_log_std}", file=sys.stderr)
            return 2
        changes["max_log_std"] = args.max_log_std
    if args.rays is not None:
        if not 0 <= args.rays <= MAX_RAYS:
            print(f"error: --rays must be 0 to {MAX_RAYS}, got {args.rays}", file=sys.stderr)
            return 2
        changes["rays"] = args.rays
    if args.prior_limit is not None:
        if not (math.isfinite(args.prior_limit) and 0.0 <= args.prior_limit <= 1.0):
            print(f"error: --steering-prior must be 0 to 1, got {args.prior_limit}", file=sys.stderr)
            return 2
        changes["prior_limit"] = args.prior_limit
    if args.prior_gate is not None:
        near, far = args.prior_gate
        if not (math.isfinite(near) and math.isfinite(far) and ((near, far) == (0.0, 0.0) or 0.0 <= near < far)):
            print(f"error: --steering-prior-gate needs 0 <= NEAR < FAR (or 0 0), got {near:g} {far:g}",
                  file=sys.stderr)
            return 2
        changes["prior_gate_near"], changes["prior_gate_far"] = near, far
    if args.log_give_way is not None:
        changes["log_give_way"] = args.log_give_way
    if args.action is not None:
        changes["action"] = args.action
    config = dataclasses.replace(CONFIGS[args.config], **changes)
    if config.prior_limit == 0.0 and (config.prior_gate_near, config.prior_gate_far) != (0.0, 0.0):
        print("error: a gate on the steering prior needs the prior: pass --steering-prior LIMIT (or a config with "
              "one)", file=sys.stderr)
        return 2
    if config.port_turn_weight > 0.0 and config.log_give_way is False:
        print("error: --no-log-give-way with the port-turn term on: the term classifies the neighbours anyway",
              file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("runs") / f"ppo-seed{args.seed}"
    if not args.resume and (out / TRAINING_CHECKPOINT).exists():
        print(f"error: {out} already holds a run; pass --resume to continue it or choose another --out",
              file=sys.stderr)
        return 2
    try:
        trainer = Trainer(config, seed=args.seed, out=out, resume=args.resume,
                          tensorboard=tensorboard_dir(args.tensorboard, out))
    except (CheckpointError, FileNotFoundError, MissingExtra) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

    def on_iteration(row):
        if not args.no_progress:
            print(f"it {row['iteration']:4d}  steps {row['env_steps']:>9d}  wall {row['wall_s']:7.0f}s  "
                  f"ret {row['return']:8.2f}  succ {row['success']:.2f}  coll {row['collision']:.2f}  "
                  f"nm {row['near_miss']:.2f}  clr {row['median_clearance']:.2f}  "
                  f"gw {row['give_way_share']:.3f} port {row['port_turn_in_give_way']:.2f}  kl {row['approx_kl']:.4f}  "
                  f"ev {row['explained_variance']:.2f}  std {math.exp(row['log_std']):.3f}"
                  f"  roll {row['rollout_s']:.1f}s learn {row['learn_s']:.1f}s", flush=True)

    import threading

    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def stop(signum, frame):
        trainer.request_stop()
        signal.signal(signal.SIGINT, signal.default_int_handler)  # a second Ctrl-C quits at once
        print("\nstopping after this iteration", file=sys.stderr)

    in_main_thread = threading.current_thread() is threading.main_thread()  # signal.signal works only there
    if in_main_thread:
        signal.signal(signal.SIGINT, stop)
        signal.signal(signal.SIGTERM, stop)
    try:
        trainer.run(on_iteration)
    finally:
        if in_main_thread:
            for s, handler in previous.items():
                signal.signal(s, handler)
    last = trainer.history[-1] if trainer.history else {}
    print(f"{config.name}: {trainer.iteration} iterations, {trainer.env_steps} env steps, "
          f"{trainer.stats.episodes} episodes in {trainer.wall_s:.0f} s wall, {trainer.cpu_s:.0f} s CPU; success "
          f"over the last {WINDOW} episodes {last.get('success', math.nan):.0%}")
    print(f"policy checkpoint {out / POLICY_CHECKPOINT}; log {out / LOG_NAME}; plot {out / CURVE_NAME}")
    return 0
