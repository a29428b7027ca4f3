"""Regenerate every picture of the README and the docs: ``python docs/figures.py [NAME ...] [--list]``.

Each picture in ``docs/images/`` is made by exactly one entry of :data:`FIGURES`, most by the ``marinetraffic``
command a user would type (shown in the README beside the picture), so a changed figure is regenerated, never
edited.  ``tests/docs/test_figures.py`` checks that every file in ``docs/images/`` has an entry here and is shown
by the README or a docs page, and that every picture they show exists.  The docs site's own pictures (one chart per
library scenario) are drawn at build time by ``docs/build_site.py`` and never committed.

Run from the repository root with the package installed; a figure takes seconds (the paper overview about a minute).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
IMAGES = ROOT / "docs" / "images"


@dataclass(frozen=True)
class Figure:
    file: str  # under docs/images/
    what: str
    make: Callable[[Path], None]  # writes the picture to the given path


def _cli(*args: str) -> Callable[[Path], None]:
    """A picture written by ``marinetraffic ARGS... OUT`` (OUT appended as the last argument)."""

    def make(out: Path) -> None:
        subprocess.run([sys.executable, "-m", "marinetraffic.cli", *args, str(out)], check=True, cwd=ROOT)

    make.command = "marinetraffic " + " ".join(args) + " FILE"  # type: ignore[attr-defined]
    return make


def _paper_overview(out: Path) -> None:
    """``marinetraffic reproduce paper``: the overview figure and docs/paper_results.md (its results.md)."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-m", "marinetraffic.cli", "reproduce", "paper", "--out", tmp,
                        "--compare", "--no-progress"], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
        shutil.copyfile(Path(tmp) / "paper_overview.png", out)
        shutil.copyfile(Path(tmp) / "results.md", ROOT / "docs" / "paper_results.md")


_paper_overview.command = "marinetraffic reproduce paper --compare --out DIR"  # type: ignore[attr-defined]


WEATHER_HULLS = ("kcs-mmg-standard", "kvlcc2")
WEATHER_SEAS = ((2.0, 7.0), (4.0, 9.0), (6.0, 11.0))  # (Hs m, Tp s)
WEATHER_WINDS_MPS = (10.0, 20.0, 30.0)


def _weather(out: Path) -> None:
    """Straight runs in head seas, beam seas and beam wind (``maneuvers.weather_run``, heading north, weather from
    ahead or from port), drawn to ``out`` and tabulated into docs/ships.md between its ``weather-table`` markers."""
    import math

    from marinetraffic.sim import maneuvers, vessels
    from marinetraffic.sim.dynamics.weather import Sea, Wind
    from marinetraffic.viz.maneuver_plots import plot_weather_runs

    port = math.radians(270.0)
    runs = {title: {} for title in ("head seas", "beam seas from port", "beam wind from port")}
    for name in WEATHER_HULLS:
        hull = vessels.get_vessel(name)
        head = [maneuvers.weather_run(hull, sea=Sea(hs, tp, 0.0)) for hs, tp in WEATHER_SEAS]
        beam = [maneuvers.weather_run(hull, sea=Sea(hs, tp, port)) for hs, tp in WEATHER_SEAS]
        wind = [maneuvers.weather_run(hull, wind=Wind(w, port)) for w in WEATHER_WINDS_MPS]
        hs = [h for h, _ in WEATHER_SEAS]
        runs["head seas"][name] = (hs, head, "significant wave height Hs (m)")
        runs["beam seas from port"][name] = (hs, beam, "significant wave height Hs (m)")
        runs["beam wind from port"][name] = (list(WEATHER_WINDS_MPS), wind, "wind speed (m/s)")
    plot_weather_runs(runs, out)

    def sig(x: float) -> str:  # two significant digits, three from 10
        x = abs(x)
        return f"{x:.3g}" if x >= 10.0 else f"{x:#.2g}"

    def pct(r):
        return f"{sig(100.0 * (1.0 - r.speed_ratio))} %"

    sea_head = " | ".join(f"Hs {h:g} m" for h, _ in WEATHER_SEAS)
    lines = [f"| | {sea_head} |", "|---|---|---|---|"]
    for name in WEATHER_HULLS:
        lines.append(f"| {name}, head seas: speed loss | " + " | ".join(pct(r) for r in runs["head seas"][name][1])
                     + " |")
    for name in WEATHER_HULLS:
        lines.append(f"| {name}, beam seas: crab / rudder | " + " | ".join(
            f"{sig(r.crab_deg)} / {sig(r.rudder_deg)} deg" for r in runs["beam seas from port"][name][1])
            + " |")
    lines += ["", "| beam wind from port | " + " | ".join(f"{w:g} m/s" for w in WEATHER_WINDS_MPS) + " |",
              "|---|---|---|---|"]
    for name in WEATHER_HULLS:
        lines.append(f"| {name}: speed loss / crab | " + " | ".join(
            f"{pct(r)} / {sig(r.crab_deg)} deg" for r in runs["beam wind from port"][name][1]) + " |")
    _replace_block(ROOT / "docs" / "ships.md", "weather-table", "\n".join(lines))


_weather.command = "python docs/figures.py ships_weather.png (maneuvers.weather_run)"  # type: ignore[attr-defined]


def _ship_overview(out: Path) -> None:
    """The README's ship picture: crash stops and spirals of both MMG-standard hulls, a KVLCC2 pull-out and the
    speed loss in head seas (:func:`marinetraffic.viz.maneuver_plots.plot_ship_overview`)."""
    from marinetraffic.sim import maneuvers as mv
    from marinetraffic.sim import vessels
    from marinetraffic.sim.dynamics.weather import Sea
    from marinetraffic.viz.maneuver_plots import plot_ship_overview

    hulls = [vessels.get_vessel(name) for name in WEATHER_HULLS]
    heights = [hs for hs, _ in WEATHER_SEAS]
    head = {v.name: (heights, [mv.weather_run(v, sea=Sea(hs, tp, 0.0)) for hs, tp in WEATHER_SEAS]) for v in hulls}
    plot_ship_overview({v.name: mv.stopping(v) for v in hulls}, {v.name: mv.spiral(v) for v in hulls},
                       mv.pullout(vessels.get_vessel("kvlcc2")), head, out)


_ship_overview.command = "python docs/figures.py ships_overview.png (maneuvers.stopping, spiral, pullout)"  # type: ignore[attr-defined]


def _imazu_sbmpc(out: Path) -> None:
    """The 22 Imazu cases steered by SB-MPC v2 (policy ``sbmpc``, seed 0), one small panel each
    (:func:`marinetraffic.viz.imazu_overview.imazu_overview`)."""
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy
    from marinetraffic.viz.imazu_overview import imazu_overview

    records = [(case, run_episode(f"imazu-{case:02d}-v1", load_policy("sbmpc"), 0)) for case in range(1, 23)]
    imazu_overview(records, out, title="The Imazu problem steered by SB-MPC v2 (policy sbmpc, seed 0)")


_imazu_sbmpc.command = "python docs/figures.py imazu_sbmpc.png (run_episode on imazu-01..22-v1)"  # type: ignore[attr-defined]


def _replace_block(path: Path, marker: str, body: str) -> None:
    """The block between ``<!-- MARKER:begin/end -->`` in ``path``, on lines of its own."""
    from marinetraffic.files import replace_marked_block

    replace_marked_block(path, marker, f"\n{body}\n")


def readme_leaderboard() -> None:
    """The project README's leaderboard summary, from the committed results (``leaderboard.summary_md``)."""
    from marinetraffic.evaluation.leaderboard import summary_md

    _replace_block(ROOT / "README.md", "leaderboard-summary", summary_md(ROOT / "leaderboard" / "results"))


def readme_networks() -> None:
    """The README's table of the shipped DQN networks: each one's greedy evaluation on 200 held-out seeds of the
    distribution it is judged on (the ``.eval.json`` beside its checkpoint, written by ``train dqn``)."""
    from marinetraffic.baselines.dqn.checkpoint import SHIPPED_DIR, load_checkpoint, shipped_names

    lines = ["| network | judged on | success | collision | wandering | training |", "|---|---|---|---|---|---|"]
    for name in shipped_names():
        evaluation = json.loads((SHIPPED_DIR / f"{name}.eval.json").read_text())
        counts, n = evaluation["counts"], evaluation["episodes"]
        share = {end: f"{100 * counts.get(end, 0) / n:.1f} %" for end in ("goal", "collision", "wandering")}
        episodes = load_checkpoint(SHIPPED_DIR / f"{name}.pt").episode
        lines.append(f"| `{name}` | `{evaluation['scenario']}` | {share['goal']} | {share['collision']} | "
                     f"{share['wandering']} | {episodes:,} episodes |".replace(",", " "))
    _replace_block(ROOT / "README.md", "dqn-networks", "\n".join(lines))


TABLES = {"readme-leaderboard": readme_leaderboard, "readme-networks": readme_networks}
"""Text blocks regenerated like the pictures (between ``<!-- NAME:begin/end -->`` markers)."""


FIGURES = (
    Figure("quickstart_imazu14.png", "README quick start: Imazu case 14 steered by SB-MPC",
           _cli("run", "imazu-14-v1", "--policy", "sbmpc", "--no-progress", "--out")),
    Figure("turning_kcs.png", "README ships: KCS 35 deg turning circle",
           _cli("maneuver", "turning", "--vessel", "kcs", "--rudder", "35", "--plot")),
    Figure("scenario_crossing-random.png", "README and docs/scenarios.md: a drawn random scenario",
           _cli("scenario", "show", "crossing-random-v1", "--seed", "1000", "--out")),
    Figure("ships_stopping_kvlcc2.png", "docs/ships.md: KVLCC2 crash stop",
           _cli("maneuver", "stopping", "--vessel", "kvlcc2", "--plot")),
    Figure("ships_spiral_kvlcc2.png", "docs/ships.md: KVLCC2 spiral",
           _cli("maneuver", "spiral", "--vessel", "kvlcc2", "--plot")),
    Figure("ships_overview.png", "README ships: stops, spirals, a pull-out and the speed loss in head seas",
           _ship_overview),
    Figure("ships_weather.png", "docs/ships.md: speed loss and crab angle in wind and waves, with its tables",
           _weather),
    Figure("paper_overview.png", "README paper section: the seed paper's cases reproduced", _paper_overview),
    Figure("imazu_sbmpc.png", "README baselines and docs/baselines.md: the 22 Imazu cases steered by SB-MPC v2",
           _imazu_sbmpc),
)


def by_name() -> dict[str, Figure]:
    return {f.file: f for f in FIGURES}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python docs/figures.py", description=__doc__.splitlines()[0],
                                     epilog="example: python docs/figures.py turning_kcs.png")
    parser.add_argument("names", nargs="*", metavar="NAME", help="pictures to make (default: all)")
    parser.add_argument("--list", action="store_true", help="list the pictures and how each is made")
    args = parser.parse_args(argv)
    figures = by_name()
    if args.list:
        for f in FIGURES:
            print(f"{f.file:32s} {getattr(f.make, 'command', f.make.__name__)}")
        for name, f in TABLES.items():
            print(f"{name:32s} {f.__doc__.splitlines()[0]}")
        return 0
    figures = {**figures, **{name: Figure(name, "a text block", lambda _out, f=f: f()) for name, f in TABLES.items()}}
    unknown = [n for n in args.names if n not in figures]
    if unknown:
        import difflib

        hints = [f" (did you mean {m[0]}?)" if (m := difflib.get_close_matches(n, figures, 1)) else "" for n in unknown]
        parser.error("unknown picture " + ", ".join(f"{n!r}{h}" for n, h in zip(unknown, hints)))
    IMAGES.mkdir(parents=True, exist_ok=True)
    for name in args.names or list(figures):
        out = IMAGES / name
        print(f"making {name if name in TABLES else out.relative_to(ROOT)}", file=sys.stderr)
        figures[name].make(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
