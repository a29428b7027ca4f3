"""Demonstrations for DQN from demonstrations (DQfD, Hester et al. 2018): winning plans of the plan search, stored
compactly and rebuilt into transitions when training starts.

**The file** (JSON, ``baselines/dqn/demos/NAME.json``; a bare file name in a config is looked up there): the
scenario the episodes were searched on, the action mode, the search's settings, the seed range searched, and per
won seed its action index sequence (a string of digits, one per decision), step count, return and the search's
clearance bound.  Episodes are deterministic, so nothing else is stored: :func:`rebuild` replays every action
sequence in the standard env (:class:`marinetraffic.envs.parallel.MarineTrafficEnv`) with the *trainer's*
observation and action modes and collects the transitions (s, a, r, s', terminated).  A replay that does not reach
the goal on its last action (or earlier), or whose return or step count differs from the file's, is refused with
the episode's index and seed: the file, the scenario or the simulator has changed since the set was made.

**Seeds.**  Demonstration seeds are ``DEMO_SEED_BASE + i`` (2**62 + 2**61 + i), in the trainer's range [2**62,
2**63) (the batched env takes seeds below 2**63) but not among a run's episode seeds: the trainer checks that
(:func:`overlapping_seeds`) and refuses a set that shares a seed with its episodes.  They never meet the
evaluation (1 000 000 + i), validation (3 000 000 + i) or suite seeds.

**Making a set**::

    python -m marinetraffic.baselines.dqn.demonstrations --scenario encounter-dynamic-plus-v3.yaml --seeds 1500 \\
        --out baselines/dqn/demos/encounter-dynamic-plus-v3.json

runs :class:`marinetraffic.baselines.plan_search.Search` with ``pick="safest"`` on each seed (the most hull
clearance up to 1 L, then the highest return, among the winning round's winners; its docstring says why),
replays the winner in the standard env to record its actions, and writes the file atomically every
``SAVE_EVERY`` seeds; ``--resume`` continues a file cut short (same scenario, settings and first seed).  Seeds no
plan wins are listed in the file and carry no demonstration.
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

from marinetraffic.files import atomic_write_text

FORMAT = "marinetraffic-dqn-demonstrations"
FORMAT_VERSION = 1
DEMO_DIR = Path(__file__).resolve().parent / "demos"
DEMO_SEED_BASE = 2**62 + 2**61
"""Demonstration seeds are ``DEMO_SEED_BASE + i``."""
SAVE_EVERY = 25  # seeds between atomic writes of a set being made
RETURN_TOLERANCE = 1e-6  # the replayed return may differ from the file's by float32 observation rounding at most
SEARCH_OBSERVATION = "neighbours"  # the search reads the clearance bound from it (plan_search, "Which winner")
MAX_EPISODES = 1_000_000
MAX_STEPS = 100_000


class DemonstrationError(ValueError):
    """A demonstration file that cannot be used: names the file, the field and the reason (never its contents)."""

    def __init__(self, path, reason: str):
        self.path = str(path)
        super().__init__(f"{path}: {reason}")


@dataclass(frozen=True)
class Demo:
    seed: int
    actions: str  # one digit per decision: the action index
    steps: int
    ret: float
    plan: str
    clearance_L: float | None


@dataclass(frozen=True)
class DemoSet:
    path: str
    scenario: str
    action: str
    episodes: tuple[Demo, ...]
    lost: tuple[int, ...]
    header: dict


@dataclass
class Transitions:
    """Rebuilt demonstration transitions, as the replay buffer keeps them."""

    obs: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_obs: np.ndarray
    done: np.ndarray
    episodes: int

    def __len__(self) -> int:
        return int(self.action.shape[0])

    def sample(self, rng: np.random.Generator, batch_size: int):
        idx = rng.integers(0, len(self), size=batch_size)
        return self.obs[idx], self.action[idx], self.reward[idx], self.next_obs[idx], self.done[idx]


def resolve(name_or_path: str) -> Path:
    """A bare ``*.json`` file name is looked up in ``baselines/dqn/demos/``; anything else is a path."""
    if name_or_path.endswith(".json") and Path(name_or_path).name == name_or_path:
        return DEMO_DIR / name_or_path
    return Path(name_or_path)


# ---- reading --------------------------------------------------------------------------------------------------


def read_object(path: Path, fmt: str, fmt_version: int, error) -> dict:
    """The JSON object of a demonstration or label file, with its ``format``, ``format_version`` and its
    ``scenario`` and ``action`` strings checked; otherwise ``error(path, reason)`` is raised (the reason names the
    line or field, never the file's contents)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise error(path, f"cannot be read ({type(exc).__name__})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(path, f"line {exc.lineno}: not JSON ({exc.msg})") from None
    if not isinstance(data, dict):
        raise error(path, "the top level is not an object")
    if data.get("format") != fmt:
        raise error(path, f"field 'format': expected {fmt!r}")
    if data.get("format_version") != fmt_version:
        raise error(path, f"field 'format_version': expected {fmt_version}")
    for key in ("scenario", "action"):
        if not isinstance(data.get(key), str) or not data[key]:
            raise error(path, f"field {key!r}: expected a non-empty string")
    return data


def load(name_or_path: str) -> DemoSet:
    """Read and validate a demonstration file (structure and types; :func:`rebuild` checks the episodes)."""
    path = resolve(name_or_path)
    data = read_object(path, FORMAT, FORMAT_VERSION, DemonstrationError)
    episodes = data.get("episodes")
    if not isinstance(episodes, list) or not 0 < len(episodes) <= MAX_EPISODES:
        raise DemonstrationError(path, f"field 'episodes': expected a list of 1 to {MAX_EPISODES} episodes")
    lost = data.get("lost", [])
    if not isinstance(lost, list) or not all(_seed_ok(s) for s in lost):
        raise DemonstrationError(path, "field 'lost': expected a list of seeds")
    out = []
    seen = set()
    for i, e in enumerate(episodes):
        where = f"field 'episodes[{i}]'"
        if not isinstance(e, dict):
            raise DemonstrationError(path, f"{where}: not an object")
        seed, actions, steps, ret = e.get("seed"), e.get("actions"), e.get("steps"), e.get("return")
        if not _seed_ok(seed):
            raise DemonstrationError(path, f"{where}.seed: expected a whole number in [0, 2**63)")
        if seed in seen:
            raise DemonstrationError(path, f"{where}.seed: seed {seed} appears twice")
        seen.add(seed)
        if not isinstance(actions, str) or not actions.isdigit() or not actions.isascii():
            raise DemonstrationError(path, f"{where}.actions: expected a string of action digits")
        if type(steps) is not int or not 0 < steps <= MAX_STEPS or steps != len(actions):
            raise DemonstrationError(path, f"{where}.steps: expected the number of actions ({len(actions)})")
        if type(ret) not in (int, float) or not math.isfinite(ret):
            raise DemonstrationError(path, f"{where}.return: expected a finite number")
        clearance = e.get("clearance_L")
        if clearance is not None and (type(clearance) not in (int, float) or not clearance >= 0.0):
            raise DemonstrationError(path, f"{where}.clearance_L: expected a number >= 0 or null")
        plan = e.get("plan", "")
        if not isinstance(plan, str):
            raise DemonstrationError(path, f"{where}.plan: expected a string")
        out.append(Demo(int(seed), actions, steps, float(ret), plan, None if clearance is None else float(clearance)))
    header = {k: v for k, v in data.items() if k not in ("episodes", "lost")}
    return DemoSet(str(path), data["scenario"], data["action"], tuple(out), tuple(lost), header)


def _seed_ok(seed) -> bool:
    return type(seed) is int and 0 <= seed < 2**63


def overlapping_seeds(demos: DemoSet, training_seeds) -> list[int]:
    """Demonstration seeds that are also training episode seeds (a set the trainer must refuse)."""
    mine = {d.seed for d in demos.episodes}
    return sorted(mine.intersection(training_seeds))


def rebuild(demos: DemoSet, scenario: str, *, observation: str, action: str, max_steps: int | None = None,
            progress: bool = False) -> Transitions:
    """Every demonstration replayed in the standard env of ``scenario`` (the trainer's resolved training scenario)
    with the trainer's ``observation`` and ``action`` modes: its transitions, in file order.  Refused
    (:class:`DemonstrationError`) when the set was made on another scenario or action mode, or when an episode does
    not replay as stored (module docstring)."""
    import marinetraffic

    from marinetraffic.envs.rewards import END_GOAL

    path = demos.path
    if Path(demos.scenario).name != Path(scenario).name:
        raise DemonstrationError(path, f"field 'scenario': the set was made on {demos.scenario!r}, the run trains "
                                       f"on {Path(scenario).name!r}")
    if demos.action != action:
        raise DemonstrationError(path, f"field 'action': the set was made with action mode {demos.action!r}, the "
                                       f"run uses {action!r}")
    env = marinetraffic.parallel_env(scenario, observation=observation, action=action)
    agent = env.possible_agents[0]
    n_actions = int(env.action_space(agent).n)
    total = sum(d.steps for d in demos.episodes)
    size = int(env.observation_space(agent).shape[0])
    obs = np.zeros((total, size), dtype=np.float32)
    next_obs = np.zeros((total, size), dtype=np.float32)
    act = np.zeros(total, dtype=np.int64)
    reward = np.zeros(total, dtype=np.float32)
    done = np.zeros(total, dtype=np.float32)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(demos.episodes), desc="demonstrations", unit="ep", file=sys.stderr)
    k = 0
    for i, d in enumerate(demos.episodes):
        where = f"episode {i} (seed {d.seed})"
        observations, _ = env.reset(seed=d.seed)
        if max_steps is not None and env.instance.termination.max_steps != max_steps:
            raise DemonstrationError(path, f"{where}: the scenario limits episodes to "
                                           f"{env.instance.termination.max_steps} steps, the run to {max_steps}")
        o = np.asarray(observations[agent], dtype=np.float32)
        ret = 0.0
        end = None
        for t, ch in enumerate(d.actions):
            a = int(ch)
            if a >= n_actions:
                raise DemonstrationError(path, f"field 'episodes[{i}].actions': action {a} at step {t} is not one "
                                               f"of the {n_actions} actions")
            observations, rewards, term, trunc, infos = env.step({agent: a})
            o2 = np.asarray(observations[agent], dtype=np.float32)
            r = float(rewards[agent])
            obs[k], act[k], reward[k], next_obs[k], done[k] = o, a, r, o2, float(bool(term[agent]))
            k += 1
            ret += r
            o = o2
            if term[agent] or trunc[agent]:
                end = infos[agent].get("end")
                if t != d.steps - 1:
                    raise DemonstrationError(path, f"{where}: the replay ended ({end}) after {t + 1} of its "
                                                   f"{d.steps} actions; the file, the scenario or the simulator "
                                                   "changed since the set was made")
                break
        if end != END_GOAL:
            raise DemonstrationError(path, f"{where}: the replay does not reach the goal (it ends "
                                           f"{end or 'still running'} after {d.steps} actions); the file, the "
                                           "scenario or the simulator changed since the set was made")
        if abs(ret - d.ret) > RETURN_TOLERANCE * max(1.0, abs(d.ret)):
            raise DemonstrationError(path, f"{where}: the replay's return {ret:.6f} differs from the file's "
                                           f"{d.ret:.6f}; the file, the scenario or the simulator changed since the "
                                           "set was made")
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return Transitions(obs, act, reward, next_obs, done, len(demos.episodes))


# ---- making a set ---------------------------------------------------------------------------------------------


def generate(scenario: str, out: str | Path, *, seeds: int, first_seed: int = DEMO_SEED_BASE, batch: int = 192,
             rounds: int = 5, cpu_budget_s: float = 8.0, resume: bool = False, progress: bool = True) -> dict:
    """Search ``seeds`` seeds from ``first_seed`` and write the demonstration file ``out`` (module docstring);
    returns the file's data."""
    from marinetraffic.baselines.dqn.config import DQNConfig
    from marinetraffic.baselines.plan_search import SEARCH_SEED, Search, replay

    resolved = DQNConfig(name="demo", scenario=scenario, episodes=1).resolved_scenario()
    search_settings = {"batch": int(batch), "rounds": int(rounds), "cpu_budget_s": float(cpu_budget_s),
                       "search_seed": SEARCH_SEED, "pick": "safest", "observation": SEARCH_OBSERVATION}
    out = Path(out)
    search = Search(resolved, batch=batch, rounds=rounds, cpu_budget_s=cpu_budget_s, pick="safest",
                    observation=SEARCH_OBSERVATION)
    data = {"format": FORMAT, "format_version": FORMAT_VERSION, "scenario": scenario,
            "action": search.action_mode, "search": search_settings, "first_seed": int(first_seed),
            "seeds_searched": 0, "cpu_s": 0.0, "cut": [], "unverified": [], "episodes": [], "lost": []}
    if resume and out.exists():
        try:
            old = json.loads(out.read_text())
        except json.JSONDecodeError as exc:
            raise DemonstrationError(out, f"line {exc.lineno}: not JSON ({exc.msg}); cannot resume it") from None
        if not isinstance(old, dict):
            raise DemonstrationError(out, "the top level is not an object; cannot resume it")
        for key in ("format", "format_version", "scenario", "action", "search", "first_seed"):
            if old.get(key) != data[key]:
                raise DemonstrationError(out, f"field {key!r} differs from this command's; cannot resume it")
        data = old
    elif out.exists():
        raise DemonstrationError(out, "exists; pass --resume to continue it or choose another --out")
    done = int(data["seeds_searched"])
    todo = range(first_seed + done, first_seed + seeds)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=seeds, initial=done, desc=f"demonstrations {Path(scenario).stem}", unit="seed",
                   file=sys.stderr)
    t_cpu = time.process_time()
    cpu0 = float(data["cpu_s"])
    for j, seed in enumerate(todo):
        res = search.run(seed)
        if res.cut:
            data["cut"].append(int(seed))
        if res.won:
            rep = replay(resolved, seed, *res.best, search.action_mode, observation=SEARCH_OBSERVATION)
            if rep["end"] == "goal":
                data["episodes"].append({"seed": int(seed), "actions": "".join(map(str, rep["actions"])),
                                         "steps": rep["steps"], "return": rep["return"], "plan": res.plan,
                                         "clearance_L": clearance_field(res)})
            else:
                data["unverified"].append(int(seed))
        else:
            data["lost"].append(int(seed))
        data["seeds_searched"] = done + j + 1
        data["cpu_s"] = round(cpu0 + time.process_time() - t_cpu, 3)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(won=len(data["episodes"]), cpu_per_seed=f"{data['cpu_s'] / data['seeds_searched']:.2f}s",
                            refresh=False)
        if (j + 1) % SAVE_EVERY == 0:
            _write(out, data)
    if bar is not None:
        bar.close()
    _write(out, data)
    return data


def _write(out: Path, data: dict) -> None:
    write_by_line(out, data, inline=("lost",), per_line=("episodes",))


def write_by_line(out: Path, data: dict, *, inline: tuple[str, ...], per_line: tuple[str, ...]) -> None:
    """Write a demonstration or label file atomically: the header indented, then each ``inline`` list on one line
    and each ``per_line`` list with one entry per line, so that the file stays readable and diffs by entry."""
    out.parent.mkdir(parents=True, exist_ok=True)
    head = {k: v for k, v in data.items() if k not in inline + per_line}
    parts = [json.dumps(head, indent=1)[:-2]]
    parts += [f' "{k}": {json.dumps(data[k])}' for k in inline]
    parts += [f' "{k}": [\n' + ",\n".join(json.dumps(e) for e in data[k]) + "\n ]" for k in per_line]
    text = ",\n".join(parts) + "\n}\n"
    json.loads(text)  # what is written must read back
    atomic_write_text(out, text)


def clearance_field(res) -> float | None:
    """A search result's clearance bound as stored (L, 4 decimals; None when the search has none)."""
    bound = res.best_clearance_L
    return None if bound is None or not math.isfinite(bound) else round(bound, 4)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m marinetraffic.baselines.dqn.demonstrations",
                                     description="Make a DQfD demonstration set from the plan search's winning plans.")
    parser.add_argument("--scenario", required=True, help="training scenario id or YAML (bare *.yaml: "
                                                          "baselines/dqn/scenarios/)")
    parser.add_argument("--seeds", type=int, default=1500, help="seeds to search (default 1500)")
    parser.add_argument("--first-seed", type=int, default=DEMO_SEED_BASE, help="default 2**62 + 2**61")
    parser.add_argument("--out", required=True, help="the JSON file to write")
    parser.add_argument("--resume", action="store_true", help="continue a file cut short")
    parser.add_argument("--batch", type=int, default=192)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--cpu-budget", type=float, default=8.0, help="CPU s per seed, checked between rounds")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    if not (2**62 <= args.first_seed and args.first_seed + args.seeds <= 2**63) or args.seeds < 1:
        parser.error("--first-seed and --seeds must keep the seeds in [2**62, 2**63)")
    try:
        data = generate(args.scenario, args.out, seeds=args.seeds, first_seed=args.first_seed, batch=args.batch,
                        rounds=args.rounds, cpu_budget_s=args.cpu_budget, resume=args.resume,
                        progress=not args.no_progress)
    except DemonstrationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n = data["seeds_searched"]
    print(f"{args.out}: {len(data['episodes'])} demonstrations from {n} seeds ({len(data['lost'])} lost, "
          f"{len(data['unverified'])} unconfirmed, {len(data['cut'])} cut by the CPU budget), "
          f"{sum(len(e['actions']) for e in data['episodes'])} transitions; {data['cpu_s']:.0f} CPU s "
          f"({data['cpu_s'] / max(n, 1):.2f} per seed)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
