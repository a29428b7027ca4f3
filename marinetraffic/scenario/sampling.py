"""Which seeds of a random scenario cannot be drawn: a seeded check beyond the file's evaluation seeds.

Loading a random file compiles only its ``eval_seeds`` (seed 0 without any), so a family whose draws sometimes
overlap, leave the boundary or break a bound loads "ok" and then raises :class:`~.errors.ScenarioError` at the
reset of another seed, which stops an evaluation.  Draws are not redrawn on failure (that would make a seed mean
something other than one draw, and keep no existing episode the same by construction); instead
``marinetraffic scenario validate`` samples more seeds (:func:`failing_seeds`) and names the ones that fail, and
``marinetraffic evaluate`` checks an author's scenario on every seed it is about to play before the first episode.
"""

from __future__ import annotations

from typing import Iterable

from .errors import ScenarioError


def failing_seeds(scenario, seeds: Iterable[int]) -> list[tuple[int, ScenarioError]]:
    """``[(seed, error), ...]`` for every seed whose draw does not compile, in the order given.  A fixed scenario
    has one instance (checked when it loaded): nothing to sample."""
    if not scenario.is_random:
        return []
    failed = []
    for seed in seeds:
        try:
            scenario.sample(int(seed))
        except ScenarioError as exc:
            failed.append((int(seed), exc))
    return failed


def describe(scenario, failed: list[tuple[int, ScenarioError]], tried: int, shown: int = 5) -> str:
    """One message: how many of the ``tried`` seeds fail, which, and the first problem of the first few."""
    seeds = [seed for seed, _ in failed]
    listed = ", ".join(str(s) for s in seeds[:20]) + (", ..." if len(seeds) > 20 else "")
    where = scenario.path if scenario.path is not None else scenario.id
    lines = [f"{where}: {len(failed)} of {tried} seed(s) cannot be drawn (a reset with one of them raises): "
             f"{listed}"]
    for seed, exc in failed[:shown]:
        lines.append(f"  seed {seed}: {exc.problems[0]}")
    return "\n".join(lines)
