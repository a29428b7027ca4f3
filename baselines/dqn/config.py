"""Frozen DQN configurations: the seed paper's Table 1 and our documented deviations.

Source: Alam, Ramkumar Sudha & Somayajula, "AI on the Water: Applying DRL to Autonomous Vessel Navigation",
Section 3.4 (epsilon-greedy falling linearly 1 -> 0 over training, episodes of at most 160 steps) and Table 1
(hyper-parameters).  The algorithm is Mnih et al. (2013) DQN as implemented by TF-Agents ``DqnAgent`` (the paper
uses TensorFlow, and Table 1's "update frequency", "target update rate" and "decay steps / decay rate" are the
parameters of ``DqnAgent`` and ``tf.keras.optimizers.schedules.ExponentialDecay``).  Where Table 1 is silent we take
the TF-Agents defaults: Huber TD loss with delta 1 (``element_wise_huber_loss``), no gradient clipping, one-step
targets, vanilla (not double) DQN, bootstrapping through time-outs, and the ``QNetwork`` initialisation.

Two schedules are given as formulas so that tests can check them:

- learning rate of gradient step k (k = 0, 1, ...): ``lr0 * decay_rate ** (k / decay_steps)`` (continuous decay,
  ``staircase=False``);
- exploration of training episode e (e = 0 .. episodes - 1): ``epsilon_start + (epsilon_end - epsilon_start) *
  min(1, e / (epsilon_episodes - 1))``, so the first episode explores fully and the last is greedy.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from marinetraffic import PAPER_DYNAMIC_SCENARIO, PAPER_STATIC_SCENARIO


@dataclass(frozen=True)
class DQNConfig:
    """One training configuration.  ``deviations`` lists, in words, every difference from the paper's Table 1."""

    name: str
    scenario: str  # a library id, a YAML path, or a YAML file in baselines/dqn/scenarios/ by file name
    episodes: int
    # Table 1
    lr0: float = 0.00075
    lr_decay_steps: int = 50_000
    lr_decay_rate: float = 0.4
    hidden: tuple[int, ...] = (128, 128)
    activation: str = "tanh"
    gamma: float = 0.97
    batch_size: int = 128
    buffer_size: int = 100_000
    train_every: int = 10  # env steps (transitions) per gradient step
    target_update_every: int = 1  # gradient steps per soft target update
    tau: float = 0.01
    # Section 3.4
    max_episode_steps: int = 160
    epsilon_start: float = 1.0
    epsilon_end: float = 0.0
    epsilon_episodes: int | None = None  # None: over all training episodes (the paper)
    # Silent in the paper: TF-Agents DqnAgent / QNetwork defaults
    huber_delta: float = 1.0
    double_dqn: bool = False
    grad_clip: float | None = None
    learning_starts: int = 128  # transitions stored before the first gradient step (one batch)
    scale_observations: bool = False  # ours: fixed per-value input factors (network.OBSERVATION_SCALES)
    init: str = "tf-agents"  # hidden: VarianceScaling(2, fan_in, truncated normal); output U(-0.03, 0.03), bias -0.2
    # Ours: loop schedule (not the algorithm)
    num_envs: int = 1  # environment copies stepped in lock step (1 = the paper's strictly serial order)
    sync_every: int = 500  # episodes between checkpoint points (all env copies drained first when num_envs > 1)
    observation: str = "paper"
    action: str = "paper"
    eval_scenario: str | None = None  # None: evaluate on the training scenario
    deviations: tuple[str, ...] = ()
    # Ours: DQN from demonstrations (Hester et al. 2018; train.py's docstring), off unless ``demonstrations`` is set
    demonstrations: str | None = None  # a demonstration file (bare *.json: baselines/dqn/demos/)
    demo_pretrain_steps: int = 0  # gradient steps on demonstrations alone before the first episode
    demo_share: float = 0.0  # fraction of every batch drawn from the demonstrations once episodes run
    demo_margin: float = 0.8  # l(a_E, a) for a != a_E in the large-margin loss (Hester et al.: 0.8)
    demo_lambda: float = 1.0  # weight of the large-margin loss J_E beside the TD loss
    # Ours: DAgger-style labels (dagger.py; train.py's docstring), off unless ``dagger_labels`` names files
    dagger_labels: tuple[str, ...] = ()  # label files (bare *.json: baselines/dqn/demos/), rows with the demos'
    dagger_share: float = 0.0  # fraction of a batch's demonstration rows drawn from the labels (1 without demos)
    # Ours: start from a trained policy instead of a fresh initialisation, off unless ``init_policy`` is set
    init_policy: str | None = None  # a shipped name or a policy checkpoint path
    init_version: str | None = None  # the policy version it must have (DQNPolicy.version), checked at the start

    def __post_init__(self):
        _check_types(self)
        if not 1 <= len(self.hidden) <= MAX_LAYERS or not all(1 <= w <= MAX_WIDTH for w in self.hidden):
            raise ValueError(f"hidden must be 1 to {MAX_LAYERS} layer widths, each in [1, {MAX_WIDTH}], got "
                             f"{list(self.hidden)[:MAX_LAYERS + 1]}")
        if self.episodes < 1:
            raise ValueError(f"episodes must be >= 1, got {self.episodes}")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {ACTIVATIONS}, got {self.activation!r}")
        if self.init not in INITS:
            raise ValueError(f"init must be one of {INITS}, got {self.init!r}")
        for field in ("batch_size", "buffer_size", "train_every", "target_update_every", "num_envs", "sync_every",
                      "max_episode_steps", "lr_decay_steps"):
            if getattr(self, field) < 1:
                raise ValueError(f"{field} must be >= 1, got {getattr(self, field)}")
        if not 0.0 < self.tau <= 1.0:
            raise ValueError(f"tau must be in (0, 1], got {self.tau}")
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {self.gamma}")
        if self.learning_starts < self.batch_size:
            raise ValueError("learning_starts must be at least one batch")
        if self.demo_pretrain_steps < 0:
            raise ValueError(f"demo_pretrain_steps must be >= 0, got {self.demo_pretrain_steps}")
        if not 0.0 <= self.demo_share < 1.0:
            raise ValueError(f"demo_share must be in [0, 1), got {self.demo_share}")
        if self.demo_margin < 0.0 or self.demo_lambda < 0.0:
            raise ValueError("demo_margin and demo_lambda must be >= 0")
        learns_from_demos = self.demonstrations is not None or bool(self.dagger_labels)
        if not learns_from_demos and any(getattr(self, k) != v for k, v in DEMO_DEFAULTS.items()):
            raise ValueError("the demo_* fields need a demonstrations file (or DAgger labels)")
        if learns_from_demos and not (self.demo_share > 0.0 or self.demo_pretrain_steps > 0):
            raise ValueError("a demonstrations file needs demo_share > 0 or demo_pretrain_steps > 0")
        if not self.dagger_labels and self.dagger_share != 0.0:
            raise ValueError("dagger_share needs dagger_labels")
        if self.dagger_labels and not (0.0 < self.dagger_share <= 1.0):
            raise ValueError(f"dagger_share must be in (0, 1] with dagger_labels, got {self.dagger_share}")
        if self.dagger_labels and self.demonstrations is None and self.dagger_share != 1.0:
            raise ValueError("without a demonstrations file every demonstration row is a label: dagger_share 1")
        if (self.init_policy is None) != (self.init_version is None):
            raise ValueError("init_policy and init_version go together (the version pins the starting network)")

    @property
    def evaluation_scenario(self) -> str:
        """The scenario held-out seeds are drawn from (the training scenario unless a training variant is used)."""
        return self.eval_scenario or self.scenario

    def resolved_scenario(self) -> str:
        """``scenario`` with a bare ``*.yaml`` file name looked up in ``baselines/dqn/scenarios/``."""
        from pathlib import Path

        if self.scenario.endswith(".yaml") and Path(self.scenario).name == self.scenario:
            return str(Path(__file__).resolve().parent / "scenarios" / self.scenario)
        return self.scenario

    # ---- schedules ------------------------------------------------------------------------------------------------

    def learning_rate(self, gradient_step: int) -> float:
        """Adam's learning rate for gradient step ``gradient_step`` (0-based), continuous exponential decay."""
        return self.lr0 * self.lr_decay_rate ** (gradient_step / self.lr_decay_steps)

    def epsilon(self, episode: int) -> float:
        """Exploration probability of training episode ``episode`` (0-based), linear per episode."""
        n = self.epsilon_episodes if self.epsilon_episodes is not None else self.episodes
        fraction = 1.0 if n <= 1 else min(1.0, max(0.0, episode / (n - 1)))
        return self.epsilon_start + (self.epsilon_end - self.epsilon_start) * fraction

    # ---- (de)serialisation ----------------------------------------------------------------------------------------

    def to_dict(self) -> dict:
        """Plain types only (lists for tuples), so that a checkpoint loads with ``weights_only=True``.  Without
        demonstrations the demonstration fields are left out, and so are the DAgger and initial-policy fields at
        their defaults, so that such a config (every one before them) serialises, and its checkpoints and model cards
        read, exactly as before."""
        out = {}
        for f in dataclasses.fields(self):
            if self.demonstrations is None and not self.dagger_labels and f.name in DEMO_FIELDS:
                continue
            if f.name in OPTIONAL_DEFAULTS and getattr(self, f.name) == OPTIONAL_DEFAULTS[f.name]:
                continue
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "DQNConfig":
        if not isinstance(data, dict):
            raise TypeError(f"config must be a dict, got {type(data).__name__}")
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ValueError(f"unknown config fields {unknown}")
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in data.items()}
        return cls(**values)

    def replace(self, **changes) -> "DQNConfig":
        return dataclasses.replace(self, **changes)


DEMO_FIELDS = ("demonstrations", "demo_pretrain_steps", "demo_share", "demo_margin", "demo_lambda")
DEMO_DEFAULTS = {f.name: f.default for f in dataclasses.fields(DQNConfig) if f.name in DEMO_FIELDS[1:]}
"""The demonstration fields and the values that switch DQfD off (a config without demonstrations keeps them)."""
OPTIONAL_DEFAULTS = {f.name: f.default for f in dataclasses.fields(DQNConfig)
                     if f.name in ("dagger_labels", "dagger_share", "init_policy", "init_version")}
"""Fields left out of :meth:`DQNConfig.to_dict` at these values (their features off)."""

MAX_LAYERS = 8
MAX_WIDTH = 4096  # 8 layers of 4096: 134 M parameters at most; a checkpoint's own size bounds it far lower


_NULLABLE = {"epsilon_episodes": int, "grad_clip": float, "eval_scenario": str, "demonstrations": str,
             "init_policy": str, "init_version": str}


def _check_types(config: "DQNConfig") -> None:
    """Each field of the type its default has (bools are not ints, a float is not an int), so that a checkpoint's
    config cannot smuggle in a tensor, a string or ``True`` where a number belongs."""
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        default = f.default
        wanted = _NULLABLE.get(f.name) if default is None or f.name in _NULLABLE else type(default)
        if f.default is dataclasses.MISSING:
            wanted = {"name": str, "scenario": str, "episodes": int}[f.name]
        if value is None and f.name in _NULLABLE:
            continue
        if wanted is float:
            ok = type(value) in (int, float) and value == value and abs(value) < 1e300
        elif wanted is tuple:
            ok = type(value) is tuple and all(type(v) is (str if f.name in ("deviations", "dagger_labels") else int)
                                              for v in value)
        else:
            ok = type(value) is wanted
        if not ok:
            raise ValueError(f"config field {f.name!r} must be {wanted.__name__}, got {type(value).__name__}")


ACTIVATIONS = ("tanh", "relu")
INITS = ("tf-agents", "torch")

PAPER_STATIC = DQNConfig(name="dqn-paper-static", scenario=PAPER_STATIC_SCENARIO, episodes=9_000,
                         lr_decay_rate=0.4, train_every=10)
"""Table 1, static obstacle environment."""

PAPER_DYNAMIC = DQNConfig(name="dqn-paper-dynamic", scenario=PAPER_DYNAMIC_SCENARIO, episodes=8_000,
                          lr_decay_rate=0.5, train_every=5)
"""Table 1, dynamic obstacle environment."""

_IMPROVEMENTS = (
    "double DQN (van Hasselt et al. 2016): the online network picks the next action, the target network values it",
    "epsilon falls linearly 1 -> 0.02 over the first half of the episodes, then stays at 0.02 (paper: 1 -> 0 over "
    "all episodes, so that half of training is spent mostly exploring and the last episodes never explore)",
    "a gradient step every 4 environment steps (Mnih et al. 2015's value; paper: 10 static / 5 dynamic)",
)

IMPROVED_STATIC = PAPER_STATIC.replace(name="dqn-static", double_dqn=True, epsilon_end=0.02,
                                       epsilon_episodes=PAPER_STATIC.episodes // 2, train_every=4,
                                       deviations=_IMPROVEMENTS)
"""Our static configuration (shipped as ``dqn-static``): Table 1 plus double DQN, the shorter epsilon schedule and
more gradient steps.  It still falls short of the static target; see its model card for the variants tried."""

SCALED_STATIC = IMPROVED_STATIC.replace(
    name="dqn-static-scaled", scale_observations=True,
    deviations=_IMPROVEMENTS + ("observations multiplied by fixed factors (about 1 / their range: distances / 18 L, "
                                "angles / pi, ...) before the first layer, so that the tanh units do not saturate",))
"""``IMPROVED_STATIC`` with scaled observations (tried; worse: 80.5 % success on the 200 held-out seeds)."""

IMPROVED_DYNAMIC = PAPER_DYNAMIC.replace(name="dqn-dynamic", double_dqn=True, epsilon_end=0.02,
                                         epsilon_episodes=PAPER_DYNAMIC.episodes // 2, train_every=4,
                                         deviations=_IMPROVEMENTS)
"""Our dynamic configuration: Table 1 plus the documented deviations (shipped as ``dqn-dynamic``)."""

PAPER_STATIC_SCALED = PAPER_STATIC.replace(name="dqn-paper-static-scaled", scale_observations=True,
                                           deviations=SCALED_STATIC.deviations[-1:])
"""Table 1 with scaled observations as the only deviation (to tell what the scaling alone does)."""

_COLLISION400 = ("trained on paper-static-collision400-v1.yaml: paper-static-v1's generator and parameters (the "
                 "same draw for every seed) with a static-collision reward of -400 instead of -100; evaluated on "
                 "paper-static-v1",)

PAPER_STATIC_COLLISION400 = PAPER_STATIC.replace(
    name="dqn-static-collision400", scenario="paper-static-collision400-v1.yaml",
    eval_scenario=PAPER_STATIC_SCENARIO, deviations=_COLLISION400)
"""Table 1 with the stronger collision penalty as the only deviation."""

IMPROVED_STATIC_COLLISION400 = IMPROVED_STATIC.replace(
    name="dqn-static-ddqn-collision400", scenario="paper-static-collision400-v1.yaml",
    eval_scenario=PAPER_STATIC_SCENARIO, deviations=_IMPROVEMENTS + _COLLISION400)
"""``IMPROVED_STATIC`` with the stronger collision penalty."""

_PLUS_COMMON = (
    "trained with a safety radius of 1 L (termination.safety_radius: an approach of the ship's centre within 1 L of "
    "a body's edge ends the episode as a collision), so that the hull keeps at least 0.5 L clear; evaluation "
    "uses the scenarios as they are (hull contact)",
    "collision rewards -400 (paper: -100 static, -200 moving)",
)

STATIC_PLUS = IMPROVED_STATIC.replace(
    name="dqn-static-plus", scenario="paper-static-plus-v1.yaml", eval_scenario=PAPER_STATIC_SCENARIO,
    episodes=7_000, epsilon_episodes=3_500,
    deviations=_IMPROVEMENTS + _PLUS_COMMON + (
        "trained on paper-static-plus-v1.yaml: paper-static-v1's draw in 85 % of the episodes, free water (no "
        "obstacle, destination 8-30 L away) in 15 %, so that the network learns to hold its track with nothing "
        "in view (the paper's observation and its 50 L placeholder, unchanged)",
        "7 000 episodes (paper: 9 000; fewer to fit the CPU this machine had), epsilon 1 -> 0.02 over the first "
        "3 500"))
"""The first ``dqn-static-plus`` (session 4, seed 0; shipped until session 8, when ``STATIC_PLUS_8K``, the same
configuration stopped at 8 000 episodes with seed 1, replaced it): the paper's static network earning the paper's
claims (issue 13); the model card says what was tried and measured."""

DYNAMIC_PLUS = IMPROVED_DYNAMIC.replace(
    name="dqn-dynamic-plus", scenario="encounter-dynamic-plus-v1.yaml", eval_scenario="encounter-dynamic-v1",
    observation="paper-dynamic", episodes=12_000, epsilon_episodes=6_000,
    deviations=_IMPROVEMENTS + _PLUS_COMMON + (
        "trained on encounter-dynamic-plus-v1.yaml: the encounter-rich distribution encounter-dynamic-v1 (each "
        "moving circle drawn to meet the ship on its route; 15 % free water) instead of paper-dynamic-v1, whose "
        "obstacles rarely meet the ship (LOS-PID, which avoids nothing, succeeds in 92.5 % of its episodes)",
        "observation mode paper-dynamic named explicitly (the paper's 9 values; 'paper' would give 7 in a "
        "free-water episode, where nothing moves)",
        "12 000 episodes (paper: 8 000), epsilon 1 -> 0.02 over the first 6 000"))
"""The first ``dqn-dynamic-plus``: the paper's dynamic network trained where avoidance is needed (issue 13);
replaced in session 8 by ``DYNAMIC_PLUS_4_9500`` (its card lists both)."""

_PLUS2_SHAPING = (
    "a narrower cross-track reward: r1 = 2 exp(-d_c^2 / 2) - 1 (paper eq. 9: / 12.5, nearly flat within 1 L of the "
    "track, where the first plus networks weaved), so that holding the track within a fraction of a ship length pays",
)

STATIC_PLUS_2 = IMPROVED_STATIC.replace(
    name="dqn-static-plus", scenario="paper-static-plus-v2.yaml", eval_scenario=PAPER_STATIC_SCENARIO,
    episodes=7_000, epsilon_episodes=3_500,
    deviations=_IMPROVEMENTS + (
        "trained with a safety radius of 0.5 L (termination.safety_radius: an approach of the ship's centre within "
        "0.5 L of a body's edge ends the episode as a collision; the first attempt's 1 L lost the multi-leg paths); "
        "evaluation uses the scenarios as they are (hull contact)",
        "collision rewards -400 (paper: -100 static, -200 moving)",
    ) + _PLUS2_SHAPING + (
        "trained on paper-static-plus-v2.yaml: paper-static-v1's draw in 85 % of the episodes, free water (no "
        "obstacle, destination 8-30 L away) in 15 %, so that the network learns to hold its track with nothing "
        "in view (the paper's observation and its 50 L placeholder, unchanged)",
        "7 000 episodes (paper: 9 000; fewer to fit the CPU this machine had), epsilon 1 -> 0.02 over the first "
        "3 500"))
"""Second ``dqn-static-plus`` attempt (session 5): a 0.5 L safety radius and the narrower cross-track reward.
Tried (one run, seed 0) and not shipped: on its targets it was worse than the shipped ``dqn-static-plus``
(``python benchmarks/dqn_targets.py --policies RUN/policy.pt`` measures it)."""

_SCALED_INPUTS = (
    "observations multiplied by fixed factors (network.OBSERVATION_SCALES: distances / 18 L, angles / pi, d_c / 5 L, "
    "r / 0.5) before the first layer, against the suspicion that unscaled d_wp and d_obs of 20-50 L saturate the first "
    "tanh layer, so that d_c and chi_e barely move the Q-values (the first plus network weaved far from its "
    "waypoint and circled in head-on-v1 with the other ship 40 L ahead, its five Q-values within 1 of -320)",
)

STATIC_PLUS_3 = STATIC_PLUS.replace(scale_observations=True, deviations=STATIC_PLUS.deviations + _SCALED_INPUTS)
"""Third ``dqn-static-plus`` attempt (session 8): ``STATIC_PLUS`` with scaled observations.  Tried (one run, seed
0), not shipped: 82-88 % success on the validation seeds from 3 500 episodes on (the model card of
``dqn-static-plus`` lists every run)."""

STATIC_PLUS_10K = STATIC_PLUS.replace(
    episodes=10_000,
    deviations=STATIC_PLUS.deviations[:-1] + (
        "10 000 episodes (paper: 9 000), epsilon 1 -> 0.02 over the first 3 500 (so that the first 7 000 episodes "
        "are those of a static-plus run with the same seed)",))
"""``STATIC_PLUS`` trained on to 10 000 episodes (session 8: seed 1 as a static-plus run resumed with
``--episodes 10000``, seed 2 from the start); the shipped ``dqn-static-plus`` is seed 1's checkpoint at 8 000
(``STATIC_PLUS_8K``)."""

STATIC_PLUS_4 = STATIC_PLUS.replace(
    scenario="paper-static-plus-v3.yaml",
    deviations=STATIC_PLUS.deviations[:-2] + (
        "trained on paper-static-plus-v3.yaml: paper-static-v1's draw with obstacle radii 0.25-2.5 L (paper: "
        "0.25-1 L; Fig. 6 case II's obstacle is 2.5 L) in 85 % of the episodes, free water (no obstacle, "
        "destination 8-30 L away) in 15 %",
        STATIC_PLUS.deviations[-1]))
"""Fourth ``dqn-static-plus`` attempt (session 8): ``STATIC_PLUS`` on obstacles up to 2.5 L.  Tried (seed 1, and
seed 2 as ``STATIC_PLUS_4_10K``), not shipped: Fig. 6 II reached, but no checkpoint beat ``STATIC_PLUS_8K`` on the
validation targets."""

STATIC_PLUS_4_10K = STATIC_PLUS_4.replace(
    episodes=10_000, deviations=STATIC_PLUS_4.deviations[:-1] + STATIC_PLUS_10K.deviations[-1:])
"""``STATIC_PLUS_4`` trained on to 10 000 episodes (session 8: seed 1 as a static-plus-4 run resumed with
``--episodes 10000``, seed 2 from the start)."""

STATIC_PLUS_8K = STATIC_PLUS_10K.replace(
    episodes=8_000,
    deviations=STATIC_PLUS.deviations[:-1] + (
        "8 000 episodes (paper: 9 000), epsilon 1 -> 0.02 over the first 3 500: the checkpoint after 8 000 episodes "
        "of a static-plus-10k run (seed 1), chosen on validation seeds and the fixed cases among the checkpoints "
        "written every 500 episodes of session 8's runs (the model card gives the rule and every figure)",))
"""``dqn-static-plus`` since session 8: ``STATIC_PLUS`` stopped at 8 000 episodes; with seed 1 it trains the shipped
network (the first 8 000 episodes of a static-plus-10k run with the same seed)."""

DYNAMIC_PLUS_2 = IMPROVED_DYNAMIC.replace(
    name="dqn-dynamic-plus", scenario="encounter-dynamic-plus-v2.yaml", eval_scenario="encounter-dynamic-v1",
    observation="neighbours", episodes=8_000, epsilon_episodes=4_000,
    deviations=_IMPROVEMENTS + (
        "trained with a safety radius of 0.5 L (termination.safety_radius: an approach of the ship's centre within "
        "0.5 L of a body's edge ends the episode as a collision; with the first attempt's 1 L it reached the goal "
        "in a third of its training episodes); evaluation uses the scenarios as they are (hull contact)",
        "collision rewards -400 (paper: -100 static, -200 moving)",
    ) + _PLUS2_SHAPING + (
        "trained on encounter-dynamic-plus-v2.yaml: the encounter-rich distribution encounter-dynamic-v1 (each "
        "moving circle drawn to meet the ship on its route; 15 % free water) instead of paper-dynamic-v1, whose "
        "obstacles rarely meet the ship (LOS-PID, which avoids nothing, succeeds in 92.5 % of its episodes)",
        "observation neighbours instead of the paper's eq. 8: own [d_c, chi_e, d_wp, r', u', v', rudder / 35 deg] "
        "and the 8 nearest bodies, each [x, y, vx, vy relative in the body frame, size, CR, present] (63 values): "
        "up to three obstacles meet the ship, and the paper's vector shows one at a time",
        "8 000 episodes (the paper's count), epsilon 1 -> 0.02 over the first 4 000"))
"""Second ``dqn-dynamic-plus`` attempt (session 5): the neighbours observation, a 0.5 L safety radius and the
narrower cross-track reward.  Tried (one run, seed 0) and not shipped: on its targets it was no better than the
shipped ``dqn-dynamic-plus`` (``python benchmarks/dqn_targets.py --policies RUN/policy.pt`` measures it)."""

_PLUS3_COMMON = (
    "no safety radius in training (a collision is hull contact, as in evaluation; the first two attempts' 1 L and "
    "0.5 L ended many training episodes early)",
    "collision rewards -400 (paper: -100 static, -200 moving)",
) + _PLUS2_SHAPING + (
    "trained on encounter-dynamic-plus-v3.yaml: the encounter-rich distribution encounter-dynamic-v1 (each moving "
    "circle drawn to meet the ship on its route; 15 % free water) instead of paper-dynamic-v1, whose obstacles "
    "rarely meet the ship (LOS-PID, which avoids nothing, succeeds in 92.5 % of its episodes)",
)

DYNAMIC_PLUS_3 = IMPROVED_DYNAMIC.replace(
    name="dqn-dynamic-plus", scenario="encounter-dynamic-plus-v3.yaml", eval_scenario="encounter-dynamic-v1",
    observation="paper-dynamic", episodes=12_000, epsilon_episodes=6_000,
    deviations=_IMPROVEMENTS + _PLUS3_COMMON + (
        "observation mode paper-dynamic named explicitly (the paper's 9 values; 'paper' would give 7 in a "
        "free-water episode, where nothing moves)",
        "12 000 episodes (paper: 8 000), epsilon 1 -> 0.02 over the first 6 000"))
"""Third ``dqn-dynamic-plus`` attempt (session 8): the paper's observation without a safety radius, with the
narrower cross-track reward.  Its runs and figures are in the ``dqn-dynamic-plus`` model card."""

_NEIGHBOURS_12K = (
    "observation neighbours instead of the paper's eq. 8: own [d_c, chi_e, d_wp, r', u', v', rudder / 35 deg] "
    "and the 8 nearest bodies, each [x, y, vx, vy relative in the body frame, size, CR, present] (63 values): "
    "up to three obstacles meet the ship, and the paper's vector shows one at a time",
    "12 000 episodes (paper: 8 000), epsilon 1 -> 0.02 over the first 6 000",
)

DYNAMIC_PLUS_4 = IMPROVED_DYNAMIC.replace(
    name="dqn-dynamic-plus", scenario="encounter-dynamic-plus-v3.yaml", eval_scenario="encounter-dynamic-v1",
    observation="neighbours", episodes=12_000, epsilon_episodes=6_000,
    deviations=_IMPROVEMENTS + _PLUS3_COMMON + _NEIGHBOURS_12K)
"""Fourth ``dqn-dynamic-plus`` attempt (session 8): ``DYNAMIC_PLUS_3`` with the neighbours observation.  Its runs
and figures are in the ``dqn-dynamic-plus`` model card."""

DYNAMIC_PLUS_5 = IMPROVED_DYNAMIC.replace(
    name="dqn-dynamic-plus", scenario="encounter-dynamic-plus-v4.yaml", eval_scenario="encounter-dynamic-v1",
    observation="neighbours", episodes=12_000, epsilon_episodes=6_000,
    deviations=_IMPROVEMENTS + _PLUS3_COMMON[:2] + _PLUS2_SHAPING + (
        "a wandering penalty of -400 (paper: none), the collision rewards' value: evaluation counts wandering "
        "(eq. 11) as a failure like a collision, and without a penalty a ship that dodged near the end lost only "
        "the +20 goal reward by wandering past the 0.5 L circle",
        "trained on encounter-dynamic-plus-v4.yaml: the encounter-rich distribution encounter-dynamic-v1 (each moving "
        "circle drawn to meet the ship on its route; 15 % free water) instead of paper-dynamic-v1, whose obstacles "
        "rarely meet the ship (LOS-PID, which avoids nothing, succeeds in 92.5 % of its episodes)",
    ) + _NEIGHBOURS_12K)
"""Fifth ``dqn-dynamic-plus`` attempt (session 8): ``DYNAMIC_PLUS_4`` with a wandering penalty.  Its runs and
figures are in the ``dqn-dynamic-plus`` model card."""

DYNAMIC_PLUS_4_9500 = DYNAMIC_PLUS_4.replace(
    episodes=9_500, deviations=DYNAMIC_PLUS_4.deviations[:-1] + (
        "9 500 episodes (paper: 8 000), epsilon 1 -> 0.02 over the first 6 000: the checkpoint after 9 500 of the "
        "12 000-episode run of DYNAMIC_PLUS_4 (seed 0), chosen by success on validation seeds of "
        "encounter-dynamic-v1 (3 000 000 .. 3 000 599, disjoint from the held-out seeds) and on the fixed cases "
        "among the checkpoints written every 500 episodes (the schedules do not depend on the episode count, so "
        "a 9 500-episode run is that run's first 9 500 episodes)",))
"""``DYNAMIC_PLUS_4`` stopped after 9 500 episodes: what shipped as ``dqn-dynamic-plus`` (session 8)."""

DYNAMIC_PLUS_DQFD = DYNAMIC_PLUS_4.replace(
    demonstrations="encounter-dynamic-plus-v3.json", demo_pretrain_steps=30_000, demo_share=0.25,
    demo_margin=0.8, demo_lambda=1.0, episodes=8_000, epsilon_start=0.1, epsilon_end=0.01, epsilon_episodes=2_000,
    deviations=tuple(d for d in DYNAMIC_PLUS_4.deviations[:-1] if d != _IMPROVEMENTS[1]) + (  # epsilon: the last
        "DQN from demonstrations (DQfD, Hester et al. 2018): 1 500 seeds of encounter-dynamic-plus-v3.yaml searched "
        "by the plan search (marinetraffic.baselines.plan_search, the most hull clearance up to 1 L, then the "
        "highest return, among each seed's winning plans), the winners' action sequences replayed into "
        "demonstration transitions (demos/encounter-dynamic-plus-v3.json, seeds 2**62 + 2**61 + i) kept apart "
        "from the replay buffer; 30 000 gradient steps on them alone before the first episode, then a quarter of "
        "every batch from them; on those rows the large-margin loss max_a [Q(s, a) + 0.8 [a != a_E]] - Q(s, a_E) "
        "(weight 1) beside the TD loss (the paper's n-step and L2 terms and its prioritised replay left out)",
        "8 000 episodes (paper: 8 000), epsilon 0.1 -> 0.01 over the first 2 000 (little random exploration, as "
        "in DQfD, with demonstrations in every batch; paper: 1 -> 0 over all episodes)"))
"""``dqn-dynamic-plus`` trained from demonstrations (session 10): ``DYNAMIC_PLUS_4`` (the neighbours observation,
``encounter-dynamic-plus-v3.yaml``) with DQfD's pre-training, demonstration share and large-margin loss."""

DYNAMIC_PLUS_DQFD_2 = DYNAMIC_PLUS_DQFD.replace(
    demo_pretrain_steps=50_000, demo_share=0.5,
    deviations=DYNAMIC_PLUS_DQFD.deviations[:-2] + (
        DYNAMIC_PLUS_DQFD.deviations[-2].replace("30 000 gradient steps", "50 000 gradient steps").replace(
            "a quarter of every batch", "half of every batch"),
        DYNAMIC_PLUS_DQFD.deviations[-1]))
"""Second DQfD attempt (session 10): ``DYNAMIC_PLUS_DQFD`` with half of every batch from the demonstrations and
50 000 pre-training steps (the first run's pre-trained network agreed with 82 % of the demonstrated actions but
won 12 % of the validation episodes, and its collisions stayed at about 30 % after 8 000 episodes)."""

DYNAMIC_PLUS_DQFD_3 = DYNAMIC_PLUS_DQFD.replace(
    demo_share=0.1,
    deviations=DYNAMIC_PLUS_DQFD.deviations[:-2] + (
        DYNAMIC_PLUS_DQFD.deviations[-2].replace("a quarter of every batch", "a tenth of every batch"),
        DYNAMIC_PLUS_DQFD.deviations[-1]))
"""Third DQfD attempt (session 10): ``DYNAMIC_PLUS_DQFD`` with a tenth of every batch from the demonstrations (half,
in ``DYNAMIC_PLUS_DQFD_2``, did worse on validation than a quarter)."""

DYNAMIC_PLUS_DQFD_5500 = DYNAMIC_PLUS_DQFD.replace(
    episodes=5_500, deviations=DYNAMIC_PLUS_DQFD.deviations[:-1] + (
        "5 500 episodes (paper: 8 000), epsilon 0.1 -> 0.01 over the first 2 000: the checkpoint after 5 500 of the "
        "8 000-episode run of DYNAMIC_PLUS_DQFD (seed 0), chosen by the rule of marinetraffic.baselines.dqn.select "
        "(success on validation seeds 3 000 000 .. 3 000 599 of encounter-dynamic-v1 and the four dynamic "
        "encounters) among the snapshots written every 500 episodes of three runs (the schedules do not depend on "
        "the episode count, so a 5 500-episode run is that run's first 5 500 episodes)",))
"""``DYNAMIC_PLUS_DQFD`` stopped after 5 500 episodes: the network the session-10 rule chose, measured and not shipped
(the model card of ``dqn-dynamic-plus`` says why)."""

STATIC_PLUS_DQFD = STATIC_PLUS_8K.replace(
    demonstrations="paper-static-plus-v1.json", demo_pretrain_steps=30_000, demo_share=0.25, demo_margin=0.8,
    demo_lambda=1.0, episodes=8_000, epsilon_start=0.1, epsilon_end=0.01, epsilon_episodes=2_000,
    deviations=tuple(d for d in STATIC_PLUS_8K.deviations[:-1] if d != _IMPROVEMENTS[1]) + (
        DYNAMIC_PLUS_DQFD.deviations[-2].replace("1 500 seeds of encounter-dynamic-plus-v3.yaml",
                                                 "1 000 seeds of paper-static-plus-v1.yaml").replace(
            "demos/encounter-dynamic-plus-v3.json", "demos/paper-static-plus-v1.json"),
        DYNAMIC_PLUS_DQFD.deviations[-1].replace("(paper: 8 000)", "(paper: 9 000)")))
"""``dqn-static-plus`` trained from demonstrations (session 10, the stretch): ``STATIC_PLUS_8K``'s set-up
(``paper-static-plus-v1.yaml``, the paper's observation) with ``DYNAMIC_PLUS_DQFD``'s DQfD settings."""

SHIPPED_DYNAMIC_PLUS_VERSION = "2+3b305ab2b9"
"""The policy version of the ``dqn-dynamic-plus`` network of session 8 (config ``dynamic-plus-4-9500``, seed 0), where
the DAgger rounds start; its checkpoint is ``baselines/dqn/checkpoints/dqn-dynamic-plus.pt`` as of commit 7579b2a."""

_DAGGER_COMMON = (
    "started from the shipped dqn-dynamic-plus network of session 8 (config dynamic-plus-4-9500, seed 0, policy "
    "version 2+3b305ab2b9) instead of a fresh initialisation (paper: trained from scratch)",
    "learning rate 0.0001 decaying by half every 50 000 gradient steps (paper: 0.00075; a fine-tuning rate near the "
    "starting network's final 0.00007), epsilon 0.02 throughout (paper: 1 -> 0 over all episodes)",
)

DYNAMIC_PLUS_DAGGER_1 = DYNAMIC_PLUS_4.replace(
    demonstrations="encounter-dynamic-plus-v3.json", dagger_labels=("dagger-1.json",), dagger_share=0.5,
    demo_pretrain_steps=5_000, demo_share=0.25, demo_margin=0.8, demo_lambda=1.0,
    init_policy="dqn-dynamic-plus", init_version=SHIPPED_DYNAMIC_PLUS_VERSION,
    lr0=0.0001, episodes=2_000, epsilon_start=0.02, epsilon_end=0.02, epsilon_episodes=1,
    deviations=tuple(d for d in DYNAMIC_PLUS_4.deviations[:-1] if d != _IMPROVEMENTS[1]) + _DAGGER_COMMON + (
        "DAgger-style labels (Ross et al. 2011) beside DQfD's demonstrations: the starting network rolled out "
        "greedily on 300 label seeds of encounter-dynamic-plus-v3.yaml (2**62 + 2**61 + 2**60 + i), the plan search "
        "run from the states of its failed episodes (every 8 decisions and 4-24 decisions before the failure), the "
        "expert's first 4 actions from each such state kept as label transitions (demos/dagger-1.json); "
        "demonstrations as in DYNAMIC_PLUS_DQFD (demos/encounter-dynamic-plus-v3.json), 5 000 gradient steps on "
        "demonstrations and labels alone before the first episode, then a quarter of every batch from them, half "
        "of those rows labels; the large-margin loss (0.8, weight 1) on all of them",
        "2 000 episodes (paper: 8 000)"))
"""First DAgger round (session 11): the session-8 ``dqn-dynamic-plus`` network fine-tuned with DQfD on the
demonstrations and the labels of its own failed states (``demos/dagger-1.json``)."""

DYNAMIC_PLUS_DAGGER_1B = DYNAMIC_PLUS_DAGGER_1.replace(
    demonstrations=None, dagger_share=1.0, demo_pretrain_steps=0, lr0=0.00003, episodes=1_000,
    deviations=DYNAMIC_PLUS_DAGGER_1.deviations[:-4] + (
        DYNAMIC_PLUS_DAGGER_1.deviations[-4],
        "learning rate 0.00003 decaying by half every 50 000 gradient steps (paper: 0.00075; below the starting "
        "network's final 0.00007, since 0.0001 with pre-training took it from 58.5 % to 15 % on validation), "
        "epsilon 0.02 throughout (paper: 1 -> 0 over all episodes)",
        "DAgger-style labels (Ross et al. 2011) in place of demonstrations: the starting network rolled out "
        "greedily on 300 label seeds of encounter-dynamic-plus-v3.yaml (2**62 + 2**61 + 2**60 + i), the plan search "
        "run from the states of its failed episodes (every 8 decisions and 4-24 decisions before the failure), the "
        "expert's first 4 actions from each such state kept as label transitions (demos/dagger-1.json); no "
        "pre-training, a quarter of every batch from the labels with the large-margin loss (0.8, weight 1) on them",
        "1 000 episodes (paper: 8 000)"))
"""First DAgger round, second attempt (session 11): labels only, no pre-training, a lower rate (the first attempt's
pre-training undid most of what the starting network could do)."""

DYNAMIC_PLUS_DAGGER_1C = DYNAMIC_PLUS_DAGGER_1B.replace(
    learning_starts=20_000, demo_share=0.1,
    deviations=DYNAMIC_PLUS_DAGGER_1B.deviations[:-2] + (
        DYNAMIC_PLUS_DAGGER_1B.deviations[-2].replace("a quarter of every batch", "a tenth of every batch"),
        "the first gradient step after 20 000 transitions (paper: after one batch), so that the fresh replay buffer "
        "holds the starting network's own experience before it learns (the second attempt, learning from the "
        "first batch, fell from 58.5 % to 43 % on validation in 1 000 episodes)",
        DYNAMIC_PLUS_DAGGER_1B.deviations[-1]))
"""First DAgger round, third attempt (session 11): ``DYNAMIC_PLUS_DAGGER_1B`` with a tenth of every batch from the
labels and a replay buffer filled before the first gradient step."""

DYNAMIC_PLUS_DAGGER_2 = DYNAMIC_PLUS_DAGGER_1C.replace(
    dagger_labels=("dagger-1.json", "dagger-2.json"),
    deviations=DYNAMIC_PLUS_DAGGER_1C.deviations[:-3] + (
        "DAgger-style labels (Ross et al. 2011) in place of demonstrations, two rounds: the starting network rolled "
        "out greedily on 300 label seeds of encounter-dynamic-plus-v3.yaml (2**62 + 2**61 + 2**60 + 0 .. 299; "
        "demos/dagger-1.json) and the network of the first round (config dynamic-plus-dagger-1c, seed 0, after "
        "1 000 episodes) on 50 more (2**62 + 2**61 + 2**60 + 300 .. 349; demos/dagger-2.json); the plan search run "
        "from the states of their failed episodes (every 8 decisions and 4-24 decisions before the failure), the "
        "expert's first 4 actions from each such state kept as label transitions; no pre-training, a tenth of "
        "every batch from the labels with the large-margin loss (0.8, weight 1) on them",) + DYNAMIC_PLUS_DAGGER_1C.deviations[-2:])
"""Second DAgger round (session 11): ``DYNAMIC_PLUS_DAGGER_1C`` from the same starting network on both rounds'
labels (DAgger's aggregate; the second round's made in the states of the first round's network).  Its network after
1 000 episodes was the one the selection rule chose among the session's DAgger runs, measured and not shipped (the
model card of ``dqn-dynamic-plus`` says why)."""

CONFIGS: dict[str, DQNConfig] = {
    "static": PAPER_STATIC,
    "dynamic": PAPER_DYNAMIC,
    "static-improved": IMPROVED_STATIC,
    "static-scaled": SCALED_STATIC,
    "static-paper-scaled": PAPER_STATIC_SCALED,
    "static-collision400": PAPER_STATIC_COLLISION400,
    "static-ddqn-collision400": IMPROVED_STATIC_COLLISION400,
    "dynamic-improved": IMPROVED_DYNAMIC,
    "static-plus": STATIC_PLUS,
    "dynamic-plus": DYNAMIC_PLUS,
    "static-plus-2": STATIC_PLUS_2,
    "static-plus-3": STATIC_PLUS_3,
    "static-plus-10k": STATIC_PLUS_10K,
    "static-plus-4": STATIC_PLUS_4,
    "static-plus-4-10k": STATIC_PLUS_4_10K,
    "static-plus-8k": STATIC_PLUS_8K,
    "dynamic-plus-2": DYNAMIC_PLUS_2,
    "dynamic-plus-3": DYNAMIC_PLUS_3,
    "dynamic-plus-4": DYNAMIC_PLUS_4,
    "dynamic-plus-5": DYNAMIC_PLUS_5,
    "dynamic-plus-4-9500": DYNAMIC_PLUS_4_9500,
    "dynamic-plus-dqfd": DYNAMIC_PLUS_DQFD,
    "dynamic-plus-dqfd-2": DYNAMIC_PLUS_DQFD_2,
    "dynamic-plus-dqfd-3": DYNAMIC_PLUS_DQFD_3,
    "dynamic-plus-dqfd-5500": DYNAMIC_PLUS_DQFD_5500,
    "static-plus-dqfd": STATIC_PLUS_DQFD,
    "dynamic-plus-dagger-1": DYNAMIC_PLUS_DAGGER_1,
    "dynamic-plus-dagger-1b": DYNAMIC_PLUS_DAGGER_1B,
    "dynamic-plus-dagger-1c": DYNAMIC_PLUS_DAGGER_1C,
    "dynamic-plus-dagger-2": DYNAMIC_PLUS_DAGGER_2,
}
"""Configurations by the name given to ``marinetraffic train dqn --config``."""

SHIPPED_POLICIES: dict[str, str] = {
    "static": "dqn-paper-static",
    "static-improved": "dqn-static",
    "dynamic": "dqn-dynamic",
    "static-plus-8k": "dqn-static-plus",
    "dynamic-plus-4-9500": "dqn-dynamic-plus",
}
"""``--config`` -> the shipped policy (``--policy``) whose checkpoint that configuration trained; a test checks
each against the checkpoint's own configuration.  (``dqn-dynamic`` is Table 1 as written, which met the dynamic
target; ``--config dynamic-improved`` names its runs ``dqn-dynamic`` too but is not what shipped.)"""


def get_config(name: str) -> DQNConfig:
    try:
        return CONFIGS[name]
    except KeyError:
        from marinetraffic.names import unknown_name

        raise ValueError(unknown_name("DQN config", name, CONFIGS)) from None
