"""DAgger-style labels (Ross, Gordon & Bagnell 2011): the plan search's action in the states a DQN itself visits.

Demonstrations (:mod:`.demonstrations`) are whole winning plans; a network trained on them still meets states they
never show (its own mistakes), and fails there.  A *label set* fixes that where it happens:

1. **roll out** the network (greedy, or epsilon-greedy with a small ``epsilon``) on each label seed of the training
   scenario in the standard env, recording its actions and its ending;
2. at chosen decisions t of a trajectory that failed (every ``every`` decisions from 0, and the decisions
   ``before_end`` steps before its end, where the mistake usually was; a trajectory that reached the goal is
   labelled only with ``successes``, since from each of its states the network's own actions already win) **search**
   the continuation with :class:`marinetraffic.baselines.plan_search.Search` from the state the network reached
   (``run(seed, prefix=its first t actions)``, ``pick="safest"`` as for demonstrations); a winning continuation is
   replayed in the standard env (prefix, then the plan) and kept as a **label**: the network's first t actions
   followed by the expert's, and the decision t where the expert takes over;
3. in training, each label gives ``label_steps`` transitions: the expert's first ``label_steps`` actions from the
   state the network reached (the first is exactly the network's state; the later ones stay near its trajectory).

**The file** (JSON, ``baselines/dqn/demos/NAME.json`` by bare name, like demonstrations): the scenario, action and
observation modes, the network (its name, or its checkpoint file's last three path parts, and its policy version),
the search's and the labelling's settings, per seed the network's rollout (its action string and ending) and per
label its seed, ``start`` (t), the whole action string (prefix + expert), step count, return, the network's own
action at t and the search's clearance bound.  States searched without a winning continuation are listed in ``lost``
as ``[seed, t]``.

**Verification** (:func:`rebuild`, when the trainer is built): every rollout is replayed and must end as stored;
every label's prefix must be its rollout's first ``start`` actions, and its actions replayed must reach the goal on
the last one with the stored return.  Anything else is refused with the label's index, seed and the reason (the
file, the scenario or the simulator changed since the set was made).

**Seeds.**  Label seeds are ``LABEL_SEED_BASE + i`` (2**62 + 2**61 + 2**60 + i): in the trainer's range [2**62,
2**63), above the demonstration seeds (2**62 + 2**61 + i, i < 2**60), never among the evaluation (1 000 000 + i),
validation (3 000 000 + i) or suite seeds.  A training run's episode seeds are drawn from the whole range, so the
trainer checks that no label seed is one of them or one of its demonstration seeds (:func:`overlapping_seeds`) and
refuses the set otherwise.  Successive DAgger rounds take successive blocks of label seeds (``--first-seed``).

**Making a set**::

    python -m marinetraffic.baselines.dqn.dagger --policy dqn-dynamic-plus --scenario encounter-dynamic-plus-v3.yaml \\
        --seeds 100 --out baselines/dqn/demos/dagger-1.json

writes the file atomically every ``SAVE_EVERY`` seeds; ``--resume`` continues one cut short (same header).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .demonstrations import (RETURN_TOLERANCE, SEARCH_OBSERVATION, DemonstrationError, Transitions, _seed_ok,
                             clearance_field, read_object, resolve, write_by_line)

FORMAT = "marinetraffic-dqn-dagger-labels"
FORMAT_VERSION = 1
LABEL_SEED_BASE = 2**62 + 2**61 + 2**60
"""Label seeds are ``LABEL_SEED_BASE + i``."""
SAVE_EVERY = 5  # seeds between atomic writes (each costs several searches)
ROLLOUT_RNG = 20261222  # epsilon-greedy rollouts draw from default_rng((ROLLOUT_RNG, seed))
MAX_LABELS = 1_000_000
MAX_STEPS = 100_000
HEADER_KEYS = ("format", "format_version", "scenario", "action", "observation", "policy_version", "search",
               "first_seed", "every", "before_end", "successes", "label_steps", "epsilon")
"""The header fields a resumed file must share with the command that continues it."""


class LabelError(DemonstrationError):
    """A label file that cannot be used: names the file, the field or label and the reason (never its contents)."""


@dataclass(frozen=True)
class Label:
    seed: int
    start: int  # the decision where the expert takes over
    actions: str  # the network's first ``start`` actions, then the expert's, one digit each
    steps: int
    ret: float
    network_action: int  # what the network did at ``start``
    clearance_L: float | None


@dataclass(frozen=True)
class LabelSet:
    path: str
    scenario: str
    action: str
    label_steps: int
    rollouts: dict  # seed -> (actions, end)
    labels: tuple[Label, ...]
    header: dict

    @property
    def seeds(self) -> list[int]:
        return sorted(self.rollouts)


# ---- the network's rollout and the label points ---------------------------------------------------------------


def rollout(policy, scenario: str, seed: int, *, epsilon: float = 0.0) -> dict:
    """``policy`` (a :class:`.policy.DQNPolicy`) flown on the episode of ``seed`` in the standard env of
    ``scenario`` with its own observation: its action indices and ending (greedy unless ``epsilon`` > 0)."""
    import marinetraffic

    env = marinetraffic.parallel_env(scenario, observation=policy.observation, action=policy.action)
    observations, _ = env.reset(seed=int(seed))
    agent = env.possible_agents[0]
    rng = np.random.default_rng((ROLLOUT_RNG, int(seed))) if epsilon > 0.0 else None
    n_actions = int(env.action_space(agent).n)
    actions: list[int] = []
    while env.agents:
        if rng is not None and rng.random() < epsilon:
            a = int(rng.integers(n_actions))
        else:
            a = int(np.argmax(policy.q_values(np.asarray(observations[agent], dtype=np.float32)[None])[0]))
        actions.append(a)
        observations, _, term, trunc, infos = env.step({agent: a})
        if term[agent] or trunc[agent]:
            return {"actions": actions, "end": str(infos[agent]["end"])}
    raise RuntimeError("the agent left without an ending")  # unreachable: the env always names one


def label_points(steps: int, end: str, *, every: int, before_end: tuple[int, ...],
                 successes: bool = False) -> list[int]:
    """The decisions of a ``steps``-step rollout to label: 0, every, 2 every, ... and, unless it reached the goal,
    ``steps - d`` for each d in ``before_end`` (those >= 0), in order without repeats.  A rollout that reached the
    goal gets none unless ``successes``: from each of its states the network's own actions already win."""
    if end == "goal" and not successes:
        return []
    points = set(range(0, steps, every)) if every > 0 else set()
    if end != "goal":
        points.update(steps - d for d in before_end if 0 <= steps - d < steps)
    return sorted(points)


# ---- reading and verifying ------------------------------------------------------------------------------------


def load(name_or_path: str) -> LabelSet:
    """Read and validate a label file's structure (:func:`rebuild` replays it)."""
    path = resolve(name_or_path)
    data = read_object(path, FORMAT, FORMAT_VERSION, LabelError)
    label_steps = data.get("label_steps")
    if type(label_steps) is not int or not 1 <= label_steps <= MAX_STEPS:
        raise LabelError(path, "field 'label_steps': expected a whole number >= 1")
    rollouts = {}
    raw = data.get("rollouts")
    if not isinstance(raw, list) or len(raw) > MAX_LABELS:
        raise LabelError(path, "field 'rollouts': expected a list")
    for i, r in enumerate(raw):
        where = f"field 'rollouts[{i}]'"
        if not isinstance(r, dict) or not _seed_ok(r.get("seed")):
            raise LabelError(path, f"{where}.seed: expected a whole number in [0, 2**63)")
        if r["seed"] in rollouts:
            raise LabelError(path, f"{where}.seed: seed {r['seed']} appears twice")
        if not _digits(r.get("actions")) or not isinstance(r.get("end"), str):
            raise LabelError(path, f"{where}: expected 'actions' (a string of action digits) and 'end'")
        rollouts[r["seed"]] = (r["actions"], r["end"])
    raw = data.get("labels")
    if not isinstance(raw, list) or not 0 < len(raw) <= MAX_LABELS:
        raise LabelError(path, f"field 'labels': expected a list of 1 to {MAX_LABELS} labels")
    labels = []
    for i, e in enumerate(raw):
        where = f"field 'labels[{i}]'"
        if not isinstance(e, dict):
            raise LabelError(path, f"{where}: not an object")
        seed, start, actions, steps, ret = (e.get(k) for k in ("seed", "start", "actions", "steps", "return"))
        if seed not in rollouts:
            raise LabelError(path, f"{where}.seed: seed {seed!r} has no rollout")
        if not _digits(actions):
            raise LabelError(path, f"{where}.actions: expected a string of action digits")
        if type(steps) is not int or not 0 < steps <= MAX_STEPS or steps != len(actions):
            raise LabelError(path, f"{where}.steps: expected the number of actions ({len(actions)})")
        if type(start) is not int or not 0 <= start < steps:
            raise LabelError(path, f"{where}.start: expected a decision in [0, {steps})")
        if type(ret) not in (int, float) or not math.isfinite(ret):
            raise LabelError(path, f"{where}.return: expected a finite number")
        net = e.get("network_action")
        if type(net) is not int or not 0 <= net <= 9:
            raise LabelError(path, f"{where}.network_action: expected an action index")
        clearance = e.get("clearance_L")
        if clearance is not None and (type(clearance) not in (int, float) or not clearance >= 0.0):
            raise LabelError(path, f"{where}.clearance_L: expected a number >= 0 or null")
        labels.append(Label(seed, start, actions, steps, float(ret), net,
                            None if clearance is None else float(clearance)))
    header = {k: v for k, v in data.items() if k not in ("rollouts", "labels", "lost")}
    return LabelSet(str(path), data["scenario"], data["action"], label_steps, rollouts, tuple(labels), header)


def _digits(text) -> bool:
    return isinstance(text, str) and text.isascii() and text.isdigit()


def overlapping_seeds(labels: LabelSet, other_seeds) -> list[int]:
    """Label seeds that are also in ``other_seeds`` (a run's episode seeds or its demonstration seeds)."""
    return sorted(set(labels.rollouts).intersection(other_seeds))


def rebuild(labels: LabelSet, scenario: str, *, observation: str, action: str,
            max_steps: int | None = None) -> Transitions:
    """The labelled transitions (each label's expert actions ``start`` .. ``start + label_steps - 1``) replayed in
    the standard env of ``scenario`` with the trainer's ``observation`` and ``action`` modes, after verifying the
    whole set (module docstring); refused with :class:`LabelError` otherwise."""
    import marinetraffic

    from marinetraffic.envs.rewards import END_GOAL

    path = labels.path
    if Path(labels.scenario).name != Path(scenario).name:
        raise LabelError(path, f"field 'scenario': the set was made on {labels.scenario!r}, the run trains on "
                               f"{Path(scenario).name!r}")
    if labels.action != action:
        raise LabelError(path, f"field 'action': the set was made with action mode {labels.action!r}, the run uses "
                               f"{action!r}")
    env = marinetraffic.parallel_env(scenario, observation=observation, action=action)
    agent = env.possible_agents[0]
    n_actions = int(env.action_space(agent).n)

    def play(seed, actions, where, keep=None):
        """Replays ``actions``; returns (ending, steps flown, return, kept transitions) ."""
        observations, _ = env.reset(seed=seed)
        if max_steps is not None and env.instance.termination.max_steps != max_steps:
            raise LabelError(path, f"{where}: the scenario limits episodes to {env.instance.termination.max_steps} "
                                   f"steps, the run to {max_steps}")
        o = np.asarray(observations[agent], dtype=np.float32)
        ret, kept = 0.0, []
        for t, ch in enumerate(actions):
            a = int(ch)
            if a >= n_actions:
                raise LabelError(path, f"{where}: action {a} at step {t} is not one of the {n_actions} actions")
            observations, rewards, term, trunc, infos = env.step({agent: a})
            o2 = np.asarray(observations[agent], dtype=np.float32)
            r = float(rewards[agent])
            if keep is not None and keep[0] <= t < keep[1]:
                kept.append((o, a, r, o2, float(bool(term[agent]))))
            ret += r
            o = o2
            if term[agent] or trunc[agent]:
                return infos[agent].get("end"), t + 1, ret, kept
        return None, len(actions), ret, kept

    stale = "the file, the scenario or the simulator changed since the set was made"
    for seed, (actions, end) in labels.rollouts.items():
        got, steps, _, _ = play(seed, actions, f"rollout of seed {seed}")
        if got != end or steps != len(actions):
            raise LabelError(path, f"rollout of seed {seed}: the replay ends {got or 'still running'} after {steps} "
                                   f"of its {len(actions)} actions, the file says {end}; {stale}")
    rows = []
    for i, lab in enumerate(labels.labels):
        where = f"label {i} (seed {lab.seed})"
        prefix = labels.rollouts[lab.seed][0]
        if lab.actions[:lab.start] != prefix[:lab.start] or len(prefix) <= lab.start \
                or int(prefix[lab.start]) != lab.network_action:
            raise LabelError(path, f"{where}: its first {lab.start} actions and its network action are not its "
                                   "rollout's: the label was not made in a state the network visited")
        end, steps, ret, kept = play(lab.seed, lab.actions, where,
                                     keep=(lab.start, lab.start + labels.label_steps))
        if end != END_GOAL or steps != lab.steps:
            raise LabelError(path, f"{where}: the replay ends {end or 'still running'} after {steps} of its "
                                   f"{lab.steps} actions, not at the goal on the last; {stale}")
        if abs(ret - lab.ret) > RETURN_TOLERANCE * max(1.0, abs(lab.ret)):
            raise LabelError(path, f"{where}: the replay's return {ret:.6f} differs from the file's {lab.ret:.6f}; "
                                   f"{stale}")
        rows.extend(kept)
    obs, act, reward, next_obs, done = zip(*rows)
    return Transitions(np.stack(obs), np.array(act, dtype=np.int64), np.array(reward, dtype=np.float32),
                       np.stack(next_obs), np.array(done, dtype=np.float32), len(labels.labels))


@dataclass
class Mixture:
    """Demonstration rows of a batch drawn from two sets: ``round(share * n)`` from the labels, the rest from the
    demonstrations (all from the labels without demonstrations); labels last."""

    demos: Transitions | None
    labels: Transitions
    share: float

    def __len__(self) -> int:
        return len(self.labels) + (0 if self.demos is None else len(self.demos))

    def sample(self, rng: np.random.Generator, batch_size: int):
        if self.demos is None:
            return self.labels.sample(rng, batch_size)
        n_labels = int(round(self.share * batch_size))
        parts = [self.demos.sample(rng, batch_size - n_labels), self.labels.sample(rng, n_labels)]
        return tuple(np.concatenate(arrays) for arrays in zip(*parts))


def concatenate(sets: list[Transitions]) -> Transitions:
    """Several label sets' transitions as one."""
    if len(sets) == 1:
        return sets[0]
    return Transitions(*(np.concatenate([getattr(s, k) for s in sets])
                         for k in ("obs", "action", "reward", "next_obs", "done")),
                       sum(s.episodes for s in sets))


# ---- making a set ---------------------------------------------------------------------------------------------


def _policy_label(policy_name) -> str:
    """How the file names the network: a registered name as it is; a checkpoint file by its last three path parts
    (run, folder, file), never this machine's absolute path (the policy version identifies the weights)."""
    path = Path(str(policy_name))
    if path.suffix == ".pt" or len(path.parts) > 1:
        return "/".join(path.parts[-3:])
    return str(policy_name)


def generate(policy_name: str, scenario: str, out: str | Path, *, seeds: int, first_seed: int = LABEL_SEED_BASE,
             every: int = 8, before_end: tuple[int, ...] = (4, 8, 12, 16, 24), successes: bool = False,
             label_steps: int = 4, epsilon: float = 0.0, batch: int = 192, rounds: int = 5, cpu_budget_s: float = 8.0,
             resume: bool = False, progress: bool = True) -> dict:
    """Roll out ``policy_name`` on ``seeds`` seeds from ``first_seed``, search its chosen states and write the label
    file ``out`` (module docstring); returns the file's data."""
    from marinetraffic.baselines.plan_search import SEARCH_SEED, Search, replay

    from .config import DQNConfig
    from .policy import DQNPolicy

    policy = DQNPolicy(policy_name)
    resolved = DQNConfig(name="labels", scenario=scenario, episodes=1).resolved_scenario()
    search = Search(resolved, batch=batch, rounds=rounds, cpu_budget_s=cpu_budget_s, pick="safest",
                    observation=SEARCH_OBSERVATION, action_mode=policy.action)
    data = {"format": FORMAT, "format_version": FORMAT_VERSION, "scenario": scenario, "action": search.action_mode,
            "observation": policy.observation, "policy": _policy_label(policy_name), "policy_version": policy.version,
            "search": {"batch": int(batch), "rounds": int(rounds), "cpu_budget_s": float(cpu_budget_s),
                       "search_seed": SEARCH_SEED, "pick": "safest", "observation": SEARCH_OBSERVATION},
            "first_seed": int(first_seed), "every": int(every), "before_end": [int(d) for d in before_end],
            "successes": bool(successes),
            "label_steps": int(label_steps), "epsilon": float(epsilon),
            "seeds_done": 0, "cpu_s": 0.0, "searches": 0, "cut": 0, "unverified": [], "lost": [],
            "rollouts": [], "labels": []}
    out = Path(out)
    if resume and out.exists():
        try:
            old = json.loads(out.read_text())
        except json.JSONDecodeError as exc:
            raise LabelError(out, f"line {exc.lineno}: not JSON ({exc.msg}); cannot resume it") from None
        if not isinstance(old, dict):
            raise LabelError(out, "the top level is not an object; cannot resume it")
        for key in HEADER_KEYS:
            if old.get(key) != data[key]:
                raise LabelError(out, f"field {key!r} differs from this command's; cannot resume it")
        data = old
    elif out.exists():
        raise LabelError(out, "exists; pass --resume to continue it or choose another --out")
    done = int(data["seeds_done"])
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=seeds, initial=done, desc=f"labels {Path(scenario).stem}", unit="seed", file=sys.stderr)
    t_cpu, cpu0 = time.process_time(), float(data["cpu_s"])
    for j, seed in enumerate(range(first_seed + done, first_seed + seeds)):
        run = rollout(policy, resolved, seed, epsilon=epsilon)
        actions = run["actions"]
        data["rollouts"].append({"seed": int(seed), "actions": "".join(map(str, actions)), "end": run["end"]})
        for t in label_points(len(actions), run["end"], every=every, before_end=tuple(before_end),
                              successes=successes):
            res = search.run(seed, prefix=actions[:t])
            data["searches"] += 1
            data["cut"] += int(res.cut)
            if not res.won:
                data["lost"].append([int(seed), t])
                continue
            rep = replay(resolved, seed, *res.best, search.action_mode, observation=SEARCH_OBSERVATION,
                         prefix=actions[:t])
            if rep["end"] != "goal":
                data["unverified"].append([int(seed), t])
                continue
            data["labels"].append({"seed": int(seed), "start": t, "actions": "".join(map(str, rep["actions"])),
                                   "steps": rep["steps"], "return": rep["return"], "network_action": actions[t],
                                   "clearance_L": clearance_field(res)})
        data["seeds_done"] = done + j + 1
        data["cpu_s"] = round(cpu0 + time.process_time() - t_cpu, 3)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(labels=len(data["labels"]), cpu_per_search=f"{data['cpu_s'] / max(data['searches'], 1):.2f}s",
                            refresh=False)
        if (j + 1) % SAVE_EVERY == 0:
            _write(out, data)
    if bar is not None:
        bar.close()
    _write(out, data)
    return data


def _write(out: Path, data: dict) -> None:
    write_by_line(out, data, inline=("unverified", "lost"), per_line=("rollouts", "labels"))


def agreement(labels: LabelSet) -> float:
    """The share of labels whose expert action is the network's own (how often the network already agreed)."""
    same = sum(int(lab.actions[lab.start]) == lab.network_action for lab in labels.labels)
    return same / max(len(labels.labels), 1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m marinetraffic.baselines.dqn.dagger",
                                     description="Make a DAgger label set: the plan search's actions in the states "
                                                 "a DQN visits.")
    parser.add_argument("--policy", required=True, help="shipped DQN name or policy checkpoint path")
    parser.add_argument("--scenario", required=True, help="training scenario id or YAML (bare *.yaml: "
                                                          "baselines/dqn/scenarios/)")
    parser.add_argument("--seeds", type=int, default=100, help="label seeds to roll out (default 100)")
    parser.add_argument("--first-seed", type=int, default=LABEL_SEED_BASE, help="default 2**62 + 2**61 + 2**60")
    parser.add_argument("--out", required=True, help="the JSON file to write")
    parser.add_argument("--resume", action="store_true", help="continue a file cut short")
    parser.add_argument("--every", type=int, default=8, help="label every K decisions from 0 (0: none)")
    parser.add_argument("--successes", action="store_true", help="label rollouts that reached the goal too")
    parser.add_argument("--before-end", default="4,8,12,16,24",
                        help="on failed rollouts also label these many decisions before the end (comma list)")
    parser.add_argument("--label-steps", type=int, default=4, help="expert actions per label used in training")
    parser.add_argument("--epsilon", type=float, default=0.0, help="random actions in the rollouts")
    parser.add_argument("--batch", type=int, default=192)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--cpu-budget", type=float, default=8.0, help="CPU s per search, checked between rounds")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    if not (LABEL_SEED_BASE <= args.first_seed and args.first_seed + args.seeds <= 2**63) or args.seeds < 1:
        parser.error("--first-seed and --seeds must keep the seeds in [2**62 + 2**61 + 2**60, 2**63)")
    try:
        before_end = tuple(int(x) for x in args.before_end.split(",") if x.strip())
    except ValueError:
        parser.error("--before-end: expected whole numbers separated by commas")
    if args.label_steps < 1 or args.every < 0 or not 0.0 <= args.epsilon < 1.0:
        parser.error("--label-steps >= 1, --every >= 0 and 0 <= --epsilon < 1")
    import torch

    torch.set_num_threads(1)
    try:
        data = generate(args.policy, args.scenario, args.out, seeds=args.seeds, first_seed=args.first_seed,
                        every=args.every, before_end=before_end, successes=args.successes, label_steps=args.label_steps, epsilon=args.epsilon,
                        batch=args.batch, rounds=args.rounds, cpu_budget_s=args.cpu_budget, resume=args.resume,
                        progress=not args.no_progress)
    except DemonstrationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n = data["seeds_done"]
    ends = [r["end"] for r in data["rollouts"]]
    print(f"{args.out}: {len(data['labels'])} labels from {data['searches']} searches on {n} rollouts "
          f"({ends.count('goal')} reached the goal; {len(data['lost'])} states lost, {len(data['unverified'])} "
          f"unconfirmed, {data['cut']} searches cut by the CPU budget); {data['cpu_s']:.0f} CPU s "
          f"({data['cpu_s'] / max(data['searches'], 1):.2f} per search)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
