"""Batched env speed: steps per CPU second of :class:`marinetraffic.envs.vector.MarineTrafficVectorEnv` for
N = 1, 64, 1024, 4096 copies, beside Gymnasium's SyncVectorEnv of the standard env and of CartPole-v1, in one run.

    python benchmarks/vector.py [--seconds S] [--rounds R] [--threads K] [--sizes 1,64,1024,4096] [--no-families]
                                [--families ID,ID,...] [--json FILE] [--write-readme]

Every figure is steps (copy-steps: one ``step`` of N copies counts N) per CPU second of this process
(``time.process_time``, which counts every thread's time, so a 2-thread row is judged per core too), taken over at
least ``--seconds`` of wall time with uniformly random actions (the paper's five rudders), auto-resets included.
The configurations are measured in ``--rounds`` interleaved rounds (each row's best round is printed), so that a
change of load on a shared machine hits every row alike; the load average is printed at the start and the end.

Rows per N: the batched env with a pool of pre-sampled episodes (``pool_size = max(N, 1024)``, nothing sampled
while stepping), the batched env with a new seed for every episode (the default; sampling and starting each
episode in Python costs about 1 ms), the pool row again on ``--threads`` numba threads (if K > 1), SyncVectorEnv of
``gymnasium.make_vec("marinetraffic/PaperStatic-v0", vectorization_mode="sync")`` (up to N = 1024: per-env cost
does not depend on N, and 4096 standard envs take minutes to build), and SyncVectorEnv of CartPole-v1.

Then, unless ``--no-families``, one row per scenario family (``--families``: some of them) at N = 1024 (pool mode) against the standard env
(``SingleShipEnv``, one copy) in the same run: the paper's static and dynamic distributions, random crossings with
autopilot traffic, Imazu case 14 (three constant-course hulls), the gusting wind and current square, and head-on-v1,
whose avoiding (SB-MPC) traffic the batched env steps per copy (:class:`~marinetraffic.envs.vector.SteppedVectorEnv`).

Targets (issue 13): >= 500 000 steps per CPU second at N = 1024 on the paper's static distribution; >= 10x the
standard env per core on every family without avoiding traffic.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

TARGET_N1024 = 500_000.0
TARGET_RATIO = 10.0
FAMILIES = ("paper-static-v1", "paper-dynamic-v1", "crossing-random-v1", "imazu-14-v1", "square-wind-current-v1",
            "head-on-v1")


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


class _Row:
    """One configuration: built once, then timed in every round; ``step()`` returns the copy-steps it took."""

    def __init__(self, label: str, build, n: int):
        self.label = label
        self.n = n
        self.env = build()
        self.rng = np.random.default_rng(0)
        self.best = 0.0
        self.env.reset(seed=0)
        self._actions = None

    def _draw(self):
        space = self.env.action_space
        if self._actions is None:
            space.seed(0)
            self._actions = [space.sample() for _ in range(16)]
        return self._actions[self.rng.integers(16)]

    def time(self, seconds: float) -> float:
        for _ in range(3):  # warm-up (compiles, caches)
            self.env.step(self._draw())
        steps = 0
        cpu = time.process_time()
        deadline = time.perf_counter() + seconds
        while time.perf_counter() < deadline:
            for _ in range(5):
                self.env.step(self._draw())
                steps += self.n
        rate = steps / max(time.process_time() - cpu, 1e-9)
        self.best = max(self.best, rate)
        return rate


class _SingleRow(_Row):
    """The standard env, one copy, reset by hand when an episode ends."""

    def time(self, seconds: float) -> float:
        env = self.env
        steps = 0
        cpu = time.process_time()
        deadline = time.perf_counter() + seconds
        while time.perf_counter() < deadline:
            for _ in range(50):
                _, _, term, trunc, _ = env.step(int(self.rng.integers(5)))
                steps += 1
                if term or trunc:
                    env.reset()
        rate = steps / max(time.process_time() - cpu, 1e-9)
        self.best = max(self.best, rate)
        return rate


def _batched(scenario: str, n: int, **kwargs):
    from marinetraffic.envs.vector import make_vector_env

    return lambda: make_vector_env(n, scenario, **kwargs)


def _sync(env_id: str, n: int):
    import gymnasium

    return lambda: gymnasium.make_vec(env_id, num_envs=n, vectorization_mode="sync")


def _single(scenario: str):
    from marinetraffic.envs.single import SingleShipEnv

    return lambda: SingleShipEnv(scenario)


def _rounds(rows: list[_Row], rounds: int, seconds: float) -> None:
    for _ in range(rounds):
        for row in rows:
            row.time(seconds)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description="Batched env steps per CPU second, beside SyncVectorEnv and CartPole.")
    parser.add_argument("--seconds", type=float, default=2.0, help="timed wall seconds per row and round (2)")
    parser.add_argument("--rounds", type=int, default=2, help="interleaved rounds; the best is printed (2)")
    parser.add_argument("--threads", type=int, default=2, help="numba threads of the threaded rows (2; 1: none)")
    parser.add_argument("--sizes", default="1,64,1024,4096", help="numbers of copies (1,64,1024,4096)")
    parser.add_argument("--no-families", action="store_true", help="skip the per-family table")
    parser.add_argument("--families", default=",".join(FAMILIES),
                        help="scenario ids of the per-family table (default: all six); a short A/B run times a few")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    parser.add_argument("--write-readme", action="store_true",
                        help="write the figures into README.md between its vector-speed markers")
    args = parser.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    import marinetraffic  # noqa: F401  (registers the ids)

    load_start = _load()
    print(f"machine: {os.cpu_count()} cores, {platform.python_implementation()} {platform.python_version()}, "
          f"numpy {np.__version__}, load average {load_start:.2f} at start; {args.rounds} interleaved rounds of "
          f"{args.seconds:g} s per row")
    print("figures: copy-steps per CPU second of this process (time.process_time, all threads), best round")
    rows: list[_Row] = []
    for n in sizes:
        pool = max(n, 1024)
        rows.append(_Row(f"batched PaperStatic N={n}, pool {pool}", _batched("paper-static-v1", n, pool_size=pool), n))
        rows.append(_Row(f"batched PaperStatic N={n}, fresh seeds", _batched("paper-static-v1", n), n))
        if args.threads > 1 and n >= 64:
            rows.append(_Row(f"batched PaperStatic N={n}, pool {pool}, {args.threads} threads",
                             _batched("paper-static-v1", n, pool_size=pool, threads=args.threads), n))
        if n <= 1024:
            rows.append(_Row(f"SyncVectorEnv PaperStatic-v0 N={n}", _sync("marinetraffic/PaperStatic-v0", n), n))
        rows.append(_Row(f"SyncVectorEnv CartPole-v1 N={n}", _sync("CartPole-v1", n), n))
    _rounds(rows, args.rounds, args.seconds)
    figures: dict[str, object] = {"rows": {r.label: r.best for r in rows}}
    print(f"{'configuration':<58} {'steps/CPU s':>14} {'us/step':>9}")
    for r in rows:
        print(f"{r.label:<58} {r.best:>14,.0f} {1e6 / r.best:>9.2f}")
    by = figures["rows"]
    for n in sizes:
        pool = max(n, 1024)
        fast = by[f"batched PaperStatic N={n}, pool {pool}"]
        cart = by[f"SyncVectorEnv CartPole-v1 N={n}"]
        sync = by.get(f"SyncVectorEnv PaperStatic-v0 N={n}")
        line = f"  N={n:<5} batched (pool) / CartPole sync {fast / cart:6.2f}x"
        if sync:
            line += f"; / PaperStatic sync {fast / sync:6.1f}x"
        print(line)
    if 1024 in sizes:
        fast = by["batched PaperStatic N=1024, pool 1024"]
        verdict = "met" if fast >= TARGET_N1024 else "NOT met"
        print(f"target {TARGET_N1024:,.0f} steps per CPU second at N = 1024 (paper static, pool): {verdict}")

    if not args.no_families:
        frows: list[tuple[str, _Row, _Row]] = []
        for scenario in args.families.split(","):
            frows.append((scenario, _Row(f"batched {scenario} N=1024", _batched(scenario, 1024, pool_size=1024),
                                         1024), _SingleRow(f"standard {scenario}", _single(scenario), 1)))
        _rounds([r for _, a, b in frows for r in (a, b)], args.rounds, args.seconds)
        print(f"{'family (N = 1024, pool 1024)':<30} {'batched':>12} {'standard env':>13} {'ratio':>7}  note")
        fam = {}
        for scenario, a, b in frows:
            from marinetraffic.envs.vector import SteppedVectorEnv

            stepped = isinstance(a.env, SteppedVectorEnv)
            ratio = a.best / b.best
            note = "stepped per copy (avoiding traffic)" if stepped else (
                f"target {TARGET_RATIO:g}x: {'met' if ratio >= TARGET_RATIO else 'NOT met'}")
            print(f"{scenario:<30} {a.best:>12,.0f} {b.best:>13,.0f} {ratio:>6.1f}x  {note}")
            fam[scenario] = {"batched": a.best, "standard": b.best, "stepped": stepped}
        figures["families"] = fam
    load_end = _load()
    print(f"load average {load_end:.2f} at the end")
    figures["load_average"] = [load_start, load_end]
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(figures, fh, indent=2)
    if args.write_readme:
        write_readme(figures)
    return figures


def readme_sentence(figures: dict) -> str:
    """The README's batched-env sentence, from one run's figures."""
    by = figures["rows"]
    fast = by.get("batched PaperStatic N=1024, pool 1024")
    cart = by.get("SyncVectorEnv CartPole-v1 N=1024")
    sync = by.get("SyncVectorEnv PaperStatic-v0 N=1024")
    load = figures["load_average"]
    text = f"about {fast:,.0f} steps per CPU second with 1 024 copies of the paper's static env"
    if sync and cart:
        text += (f" ({fast / sync:,.0f} times Gymnasium's SyncVectorEnv of the standard env and {fast / cart:.1f} "
                 f"times SyncVectorEnv of CartPole-v1, in the same run)")
    return text + f"; load average {load[0]:.1f}-{load[1]:.1f}"


def write_readme(figures: dict) -> None:
    from pathlib import Path

    from marinetraffic.files import replace_marked_block

    path = replace_marked_block(Path(__file__).resolve().parents[1] / "README.md", "vector-speed",
                                readme_sentence(figures))
    print(f"wrote the figures into {path}")


if __name__ == "__main__":
    main()
