"""Did moving a scenario file to format 2 change its episodes?  Digests of fixed-policy rollouts of every library
file as it is now against the same file at an earlier git revision (issue 11: files converted in place must keep
their episodes exactly).

    python benchmarks/format2_equivalence.py [--before REV] [--policies los-pid,random] [--seeds 3] [FILE ...]

For each YAML file (default: every file under ``scenarios/`` and ``baselines/dqn/scenarios/``) that also exists at
``REV`` (default ``HEAD``), both versions are loaded (the earlier one from ``git show REV:path``, replay tracks
found beside the file), each policy plays each seed (the file's first evaluation seeds, or 0, 1, 2), and the
golden-rollout digest (:func:`marinetraffic.evaluation.golden.digest_episode`: positions to 1 mm, angles to 1e-6
rad, observations, rewards, endings) of every episode is compared.  Prints one row per file: its format and
waypoint rule before and after, and whether every digest matched.  Exit status 1 if any file's episodes changed.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import subprocess
import sys
from pathlib import Path

from marinetraffic.evaluation import golden
from marinetraffic.scenario import loads

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("scenarios", "baselines/dqn/scenarios")


@contextlib.contextmanager
def _inside(folder: Path):
    """Work inside ``folder`` (a scenario loaded from text finds its replay tracks in the working directory)."""
    here = Path.cwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(here)


def _text_at(rev: str, path: Path) -> str | None:
    rel = path.resolve().relative_to(ROOT).as_posix()
    done = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:{rel}"], capture_output=True, text=True)
    return done.stdout if done.returncode == 0 else None


def _digests(text: str, folder: Path, policies: list[str], n_seeds: int) -> tuple[dict, str, str]:
    with _inside(folder):
        scenario = loads(text)
        seeds = list(scenario.eval_seeds)[:n_seeds] if len(scenario.eval_seeds) >= n_seeds else list(range(n_seeds))
        instance = scenario.sample(seeds[0])
        out = {}
        for policy in policies:
            for seed in seeds:
                case = golden.Case(f"{policy}-{seed}", text, seed, policy)
                out[(policy, seed)] = golden.digest_episode(golden.rollout(case))
    fmt = text.split("format_version:", 1)[1].split()[0] if "format_version:" in text else "?"
    return out, fmt, instance.termination.waypoint_acceptance


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--before", default="HEAD", help="git revision of the earlier files (default HEAD)")
    parser.add_argument("--policies", default="los-pid,random")
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args(argv)
    files = args.files or sorted(p for folder in FOLDERS for p in (ROOT / folder).rglob("*.yaml"))
    policies = [p for p in args.policies.split(",") if p]
    changed = 0
    print(f"| file | format | waypoint rule | episodes ({', '.join(policies)} x {args.seeds} seeds) |")
    print("|---|---|---|---|")
    for path in files:
        path = path.resolve()
        rel = path.relative_to(ROOT).as_posix()
        before = _text_at(args.before, path)
        if before is None:
            print(f"| {rel} | new | | (no earlier version) |")
            continue
        now = path.read_text(encoding="utf-8")
        old, fmt_old, rule_old = _digests(before, path.parent, policies, args.seeds)
        new, fmt_new, rule_new = _digests(now, path.parent, policies, args.seeds)
        same = old == new
        changed += not same
        verdict = "identical" if same else f"CHANGED in {sum(old[k] != new.get(k) for k in old)} of {len(old)}"
        print(f"| {rel} | {fmt_old} -> {fmt_new} | {rule_old} -> {rule_new} | {verdict} |")
        sys.stdout.flush()
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
