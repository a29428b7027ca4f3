"""Greedy evaluation of a policy on held-out seeds of a scenario, and the model card of a shipped checkpoint.

Held-out seeds are ``EVAL_SEED_BASE + i`` (1 000 000, 1 000 001, ...): training episode seeds are all >= 2**62
(:func:`marinetraffic.baselines.dqn.train.episode_seed`), so the two sets are disjoint by construction.  Every agent
ship's episode ends in exactly one of ``goal`` (success), ``collision``, ``wandering`` (the paper's eq. 11) or
``time_limit``; the rates are fractions of agent episodes.

Model cards are generated, never edited by hand: :func:`ship` writes one for a finished run, :func:`refresh_card`
rewrites a shipped one when :func:`model_card` changes (``--refresh-card NAME``).  :func:`stage_snapshot` turns a
run's snapshot after E episodes into a run folder that :func:`ship` takes (``--ship RUN --snapshot E --config
KEY``), for a checkpoint chosen among a run's snapshots.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from marinetraffic.files import atomic_path, atomic_write_text

from .train import EVAL_SEED_BASE

ENDS = ("goal", "collision", "wandering", "time_limit")


@dataclass
class Evaluation:
    scenario: str
    seeds: list[int]
    counts: dict[str, int]
    episodes: int
    mean_return: float
    mean_steps: float
    failures: dict[str, list[int]] = field(default_factory=dict)  # seeds by non-goal ending
    doomed: list[int] = field(default_factory=list)  # seeds no policy can save (see doomed_seeds)

    def rate(self, end: str) -> float:
        return self.counts.get(end, 0) / max(self.episodes, 1)

    @property
    def success_rate(self) -> float:
        return self.rate("goal")

    def summary(self) -> str:
        return ", ".join(f"{e} {self.rate(e):.1%}" for e in ENDS)


def held_out_seeds(n: int = 200, base: int = EVAL_SEED_BASE) -> list[int]:
    return [base + i for i in range(int(n))]


def evaluate(policy, scenario: str, seeds) -> Evaluation:
    """Run ``policy`` greedily on ``scenario`` for each seed; every agent's ending is counted."""
    import marinetraffic

    env = marinetraffic.parallel_env(scenario, observation=policy.observation, action=policy.action)
    counts = {e: 0 for e in ENDS}
    failures: dict[str, list[int]] = {}
    returns, steps = [], []
    seeds = [int(s) for s in seeds]
    for seed in seeds:
        policy.reset(seed)
        observations, infos = env.reset(seed=seed)
        ret = {a: 0.0 for a in env.agents}
        n = {a: 0 for a in env.agents}
        while env.agents:
            actions = policy.act(observations, infos)
            observations, rewards, terminations, truncations, infos = env.step(actions)
            for a, r in rewards.items():
                ret[a] += float(r)
                n[a] += 1
                if terminations[a] or truncations[a]:
                    end = infos[a]["end"]
                    counts[end] = counts.get(end, 0) + 1
                    if end != "goal":
                        failures.setdefault(end, []).append(seed)
            observations = {a: observations[a] for a in env.agents}
            infos = {a: infos[a] for a in env.agents}
        returns.extend(ret.values())
        steps.extend(n.values())
    return Evaluation(scenario=str(scenario), seeds=seeds, counts=counts, episodes=sum(counts.values()),
                      mean_return=float(np.mean(returns)), mean_steps=float(np.mean(steps)), failures=failures)


def doomed_seeds(scenario: str, seeds, *, horizon_steps: int = 8) -> list[int]:
    """Seeds on which *every* constant rudder of the paper's five collides within ``horizon_steps`` decisions.

    Within a few decision intervals (0.3 L/U each) the rudder has barely moved, so no rudder sequence does better
    than the best held one: these episodes are lost to any policy (the obstacle starts within reach of the bow).
    """
    import marinetraffic

    env = marinetraffic.parallel_env(scenario)
    doomed = []
    for seed in seeds:
        lost = True
        for action in range(env.action_space(env.possible_agents[0]).n):
            env.reset(seed=int(seed))
            end = None
            for _ in range(horizon_steps):
                _, _, _, _, infos = env.step({a: action for a in env.agents})
                ended = [i.get("end") for i in infos.values() if i.get("end")]
                if ended:
                    end = "collision" if "collision" in ended else ended[0]
                    break
            if end != "collision":
                lost = False
                break
        if lost:
            doomed.append(int(seed))
    return doomed


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def model_card(*, name: str, ckpt, evaluation: Evaluation, plot_name: str, notes: str = "") -> str:
    """Markdown: what the network is, how it was trained (hyper-parameters, seed, wall time), how it scores."""
    cfg = ckpt.config
    data = ckpt.data
    training = data.get("training", {})
    rows = "\n".join(f"| `{k}` | {_fmt(v) if not isinstance(v, list) else ', '.join(map(str, v))} |"
                     for k, v in cfg.to_dict().items() if k != "deviations")
    deviations = "\n".join(f"- {d}" for d in cfg.deviations) or "- none: Table 1 and Section 3.4 exactly as written"
    seeds = evaluation.seeds
    fail = "\n".join(f"- {end}: seeds {', '.join(map(str, s[:20]))}{' ...' if len(s) > 20 else ''}"
                     for end, s in sorted(evaluation.failures.items())) or "- none"
    wall = training.get("wall_s")
    wall_text = f"{wall:.0f} s ({wall / 60:.1f} min)" if isinstance(wall, (int, float)) else "unknown"
    return f"""# Model card: `{name}`

The seed paper's DQN (Alam, Ramkumar Sudha & Somayajula, "AI on the Water", Section 3 and Table 1; Mnih et al.
2013) trained with `marinetraffic train dqn` on `{cfg.scenario}`.  Load it with
`marinetraffic.policies.load_policy("{name}")` or
`marinetraffic.baselines.dqn.policy.DQNPolicy("{name}")`.

## Network
- MLP {data['observation_size']} -> {' -> '.join(map(str, cfg.hidden))} -> {data['action_size']}, {cfg.activation};
  greedy argmax over the Q-values.
- Observation `{data['observation']}` ({data['observation_size']} values: {', '.join(data['observation_names'])}),
  the paper's eq. (8) in ship lengths and L/U time; action `{data['action']}`: rudder [-35, -20, 0, 20, 35] deg.
- File: `{name}.pt`, format `{data['format']}` v{data['format_version']}, {data['kind']} checkpoint, loads with
  `torch.load(..., weights_only=True)`.

## Training
- Run seed {data['seed']}; {data['episode']} episodes, {training.get('env_steps', '?')} environment steps,
  {training.get('gradient_steps', '?')} gradient steps.
- Training wall time on this machine (2 cores, shared with other jobs while it ran): {wall_text}.
- marinetraffic {data.get('package_version', '?')}, trained {data.get('created', '?')}.

| hyper-parameter | value |
|---|---|
{rows}

Deviations from the paper:
{deviations}

![training curve]({plot_name})

Training loss and episode return, each averaged over 100 episodes (the paper's Figs. 3-4), and the success rate.

## Evaluation
Greedy, on {len(seeds)} held-out seeds {seeds[0]}..{seeds[-1]} of `{evaluation.scenario}` (training episodes use
seeds >= 2**62 from the run's SeedSequence, so the sets are disjoint).

| success | collision | wandering | time-out | mean return | mean steps |
|---|---|---|---|---|---|
| {evaluation.rate('goal'):.1%} | {evaluation.rate('collision'):.1%} | {evaluation.rate('wandering'):.1%} | {evaluation.rate('time_limit'):.1%} | {evaluation.mean_return:.1f} | {evaluation.mean_steps:.1f} |

Failures by ending:
{fail}

Unavoidable: {len(evaluation.doomed)} of the {len(seeds)} seeds collide within 8 decisions under every constant
rudder (the obstacle starts within reach of the bow), so no policy can reach the goal on them:
{', '.join(map(str, evaluation.doomed)) or 'none'}.  Success on the other seeds:
{_avoidable_rate(evaluation):.1%}; collisions on them: {_avoidable_collisions(evaluation)}.
{notes}
"""


def _avoidable_rate(ev: Evaluation) -> float:
    lost = set(ev.doomed)
    failed = {s for seeds in ev.failures.values() for s in seeds}
    rest = [s for s in ev.seeds if s not in lost]
    return sum(1 for s in rest if s not in failed) / max(len(rest), 1)


def _avoidable_collisions(ev: Evaluation) -> int:
    lost = set(ev.doomed)
    return sum(1 for s in ev.failures.get("collision", []) if s not in lost)


def ship(run_dir: str | Path, name: str, *, n_seeds: int = 200, notes: str = "") -> Evaluation:
    """Copy a finished run's policy checkpoint into ``checkpoints/NAME.pt`` with its plot and model card."""
    from .checkpoint import SHIPPED_DIR, load_checkpoint
    from .policy import DQNPolicy
    from .train import PLOT_NAME, POLICY_CHECKPOINT

    run_dir = Path(run_dir)
    src = run_dir / POLICY_CHECKPOINT
    ckpt = load_checkpoint(src, kind="policy")
    policy = DQNPolicy(src, name=name)
    evaluation = evaluate(policy, ckpt.config.evaluation_scenario, held_out_seeds(n_seeds))
    evaluation.doomed = doomed_seeds(ckpt.config.evaluation_scenario, evaluation.seeds)
    for source, target in ((src, SHIPPED_DIR / f"{name}.pt"), (run_dir / PLOT_NAME, SHIPPED_DIR / f"{name}.png")):
        with atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
    _write_card(name, ckpt, evaluation, notes)
    return evaluation


def stage_snapshot(run_dir: str | Path, episode: int, config_key: str, staging: str | Path) -> Path:
    """A folder as a finished run of config ``config_key`` would leave it, from the snapshot ``run_dir`` kept after
    ``episode`` episodes: its policy checkpoint with the stored configuration set to ``config_key``'s (which must be
    the run's configuration but for the episode count and the deviation sentences: the run's first ``episode``
    episodes are then that configuration's run, as long as its schedules do not depend on the episode count) and the
    training curve of the log's first ``episode`` rows.  Weights, counters and dates stay as the run wrote them."""
    import csv

    from .checkpoint import load_checkpoint, save_checkpoint
    from .config import get_config
    from .train import LOG_FIELDS, LOG_NAME, PLOT_NAME, POLICY_CHECKPOINT, plot_history, snapshot_path

    run_dir, staging = Path(run_dir), Path(staging)
    target = get_config(config_key)
    ckpt = load_checkpoint(snapshot_path(run_dir, episode), kind="policy")
    ran = ckpt.config
    if target.episodes != episode or ckpt.episode != episode:
        raise ValueError(f"config {config_key!r} has {target.episodes} episodes, the snapshot {ckpt.episode}")
    if target.replace(episodes=ran.episodes, deviations=ran.deviations) != ran:
        raise ValueError(f"config {config_key!r} differs from the run's {ran.name!r} beyond the episode count")
    eps_fixed = ran.epsilon_episodes is not None and ran.epsilon_episodes <= episode
    if not eps_fixed:
        raise ValueError("the run's epsilon schedule depends on its episode count: its prefix is not that config's run")
    data = dict(ckpt.data)
    data["config"] = target.to_dict()
    staging.mkdir(parents=True, exist_ok=True)
    save_checkpoint(data, staging / POLICY_CHECKPOINT)
    with open(run_dir / LOG_NAME, newline="") as fh:
        rows = list(csv.DictReader(fh))[:episode]
    history = [{k: (float(r[k]) if k not in ("end",) else r[k]) for k in LOG_FIELDS} for r in rows]
    for r in history:
        r["episode"], r["success"] = int(r["episode"]), int(r["success"])
    plot_history(history, staging / PLOT_NAME, title=target.name)
    return staging


def refresh_card(name: str) -> Evaluation:
    """Rewrite the model card of shipped checkpoint ``name`` with the current :func:`model_card`, keeping its notes
    (the text after the generated part, which ends with the sentence "... collisions on them: N.").

    The checkpoint is evaluated again on the seeds of its stored evaluation; if the outcomes differ from the stored
    ones the network or the scenario no longer behaves as shipped, and the card is left alone (ship it again)."""
    from .checkpoint import SHIPPED_DIR, load_checkpoint
    from .policy import DQNPolicy

    notes = card_notes((SHIPPED_DIR / f"{name}.md").read_text())
    stored = json.loads((SHIPPED_DIR / f"{name}.eval.json").read_text())
    ckpt = load_checkpoint(name, kind="policy")
    evaluation = evaluate(DQNPolicy(name), stored["scenario"], stored["seeds"])
    evaluation.doomed = doomed_seeds(stored["scenario"], evaluation.seeds)
    if asdict(evaluation) != stored:
        raise ValueError(f"{name} no longer reproduces its stored evaluation on {stored['scenario']}; ship it again")
    _write_card(name, ckpt, evaluation, notes)
    return evaluation


def card_notes(card: str) -> str:
    """The ``notes`` a model card was written with: the text after its generated part."""
    end = re.search(r"collisions on them: \d+\.\n", card)
    if end is None:
        raise ValueError("not a model card as model_card writes it (no 'collisions on them: N.' line)")
    return card[end.end():].removesuffix("\n")


def _write_card(name: str, ckpt, evaluation: Evaluation, notes: str) -> None:
    from .checkpoint import SHIPPED_DIR

    atomic_write_text(SHIPPED_DIR / f"{name}.md", model_card(name=name, ckpt=ckpt, evaluation=evaluation,
                                                             plot_name=f"{name}.png", notes=notes))
    atomic_write_text(SHIPPED_DIR / f"{name}.eval.json", json.dumps(asdict(evaluation), indent=1) + "\n")


def main(argv: list[str] | None = None) -> int:
    """``python -m marinetraffic.baselines.dqn.evaluate CHECKPOINT [--seeds N]``, ``--ship RUN_DIR --name NAME`` or
    ``--refresh-card NAME``."""
    parser = argparse.ArgumentParser(prog="python -m marinetraffic.baselines.dqn.evaluate")
    parser.add_argument("checkpoint", nargs="?", help="shipped name or checkpoint path to evaluate")
    parser.add_argument("--scenario", default=None, help="default: the checkpoint's training scenario")
    parser.add_argument("--seeds", type=int, default=200, help="number of held-out seeds (from 1 000 000)")
    parser.add_argument("--ship", metavar="RUN_DIR", help="ship a finished run as checkpoints/NAME.pt + card")
    parser.add_argument("--name", help="shipped name (with --ship)")
    parser.add_argument("--notes", default="", help="extra markdown for the model card (with --ship)")
    parser.add_argument("--notes-file", default=None, help="the model card's extra markdown from a file (with --ship)")
    parser.add_argument("--snapshot", type=int, default=None, metavar="E",
                        help="with --ship: ship RUN_DIR's snapshot after E episodes as --config KEY")
    parser.add_argument("--config", default=None, metavar="KEY", help="with --snapshot: the config it ships as")
    parser.add_argument("--refresh-card", metavar="NAME", help="rewrite shipped NAME's model card with the current "
                        "generator (its notes kept), after checking that it reproduces its stored evaluation")
    args = parser.parse_args(argv)
    if args.refresh_card:
        ev = refresh_card(args.refresh_card)
        print(f"{args.refresh_card}: card rewritten; {ev.summary()} on {ev.episodes} episodes, as stored")
        return 0
    if args.ship:
        if not args.name:
            parser.error("--ship needs --name")
        notes = Path(args.notes_file).read_text() if args.notes_file else args.notes
        run_dir = args.ship
        if args.snapshot is not None:
            if not args.config:
                parser.error("--snapshot needs --config")
            run_dir = stage_snapshot(args.ship, args.snapshot, args.config,
                                     Path(args.ship) / f"ship-ep-{args.snapshot:05d}")
        ev = ship(run_dir, args.name, n_seeds=args.seeds, notes=notes)
        print(f"{args.name}: {ev.summary()} on {ev.episodes} episodes")
        return 0
    if not args.checkpoint:
        parser.error("give a checkpoint or --ship")
    from .policy import DQNPolicy

    policy = DQNPolicy(args.checkpoint)
    scenario = args.scenario or policy.checkpoint.config.evaluation_scenario
    ev = evaluate(policy, scenario, held_out_seeds(args.seeds))
    print(f"{policy.name} on {scenario}: {ev.summary()} ({ev.episodes} episodes, mean return "
          f"{ev.mean_return:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
