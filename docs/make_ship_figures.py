"""Regenerate the ship pictures of the README and docs/ships.md (issue 12) from the code as it is.

    python docs/make_ship_figures.py [--only NAME ...] [--out docs/images]

Every picture is the plot of a manoeuvre or of straight runs in weather (:mod:`marinetraffic.sim.maneuvers`,
drawn by :mod:`marinetraffic.viz.maneuver_plots`); the command-line equivalents, where there is one, are given
beside each.  The other pictures in docs/images name their command in their caption (``marinetraffic maneuver
turning --plot``, ``marinetraffic scenario show``, ``marinetraffic run``, ``marinetraffic reproduce paper``).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from marinetraffic.sim import maneuvers as mv
from marinetraffic.sim.dynamics import weather
from marinetraffic.sim.vessels import KCS_MMG_STANDARD, KVLCC2
from marinetraffic.viz import maneuver_plots as plots

HULLS = (KCS_MMG_STANDARD, KVLCC2)
HEAD_SEAS = ((2.0, 7.0), (4.0, 9.0), (6.0, 11.0))
"""(Hs m, Tp s) of docs/ships.md's tables."""
BEAM_WIND_MPS = (10.0, 20.0, 30.0)


def _head_seas(vessel):
    return [mv.weather_run(vessel, sea=weather.Sea(hs, tp, 0.0)) for hs, tp in HEAD_SEAS]


def stopping_kvlcc2(out: Path) -> None:
    # marinetraffic maneuver stopping --vessel kvlcc2 --plot docs/images/ships_stopping_kvlcc2.png
    plots.plot_stopping(mv.stopping(KVLCC2), out / "ships_stopping_kvlcc2.png")


def spiral_kvlcc2(out: Path) -> None:
    # marinetraffic maneuver spiral --vessel kvlcc2 --plot docs/images/ships_spiral_kvlcc2.png
    plots.plot_spiral(mv.spiral(KVLCC2), out / "ships_spiral_kvlcc2.png")


def weather_runs(out: Path) -> None:
    heights = [hs for hs, _ in HEAD_SEAS]
    series = {
        "head seas (from ahead)": {v.name: (heights, _head_seas(v), "Hs (m)") for v in HULLS},
        "beam seas (from port)": {v.name: (heights, [mv.weather_run(v, sea=weather.Sea(hs, tp, -math.pi / 2))
                                                     for hs, tp in HEAD_SEAS], "Hs (m)") for v in HULLS},
        "beam wind (from port)": {v.name: (list(BEAM_WIND_MPS), [mv.weather_run(v, wind=weather.Wind(s, -math.pi / 2))
                                                                 for s in BEAM_WIND_MPS], "mean wind (m/s)")
                                  for v in HULLS},
    }
    plots.plot_weather_runs(series, out / "ships_weather.png")


def overview(out: Path) -> None:
    stops = {v.name: mv.stopping(v) for v in HULLS}
    spirals = {v.name: mv.spiral(v) for v in HULLS}
    head = {v.name: ([hs for hs, _ in HEAD_SEAS], _head_seas(v)) for v in HULLS}
    plots.plot_ship_overview(stops, spirals, mv.pullout(KVLCC2), head, out / "ships_overview.png")


FIGURES = {"ships_stopping_kvlcc2": stopping_kvlcc2, "ships_spiral_kvlcc2": spiral_kvlcc2,
           "ships_weather": weather_runs, "ships_overview": overview}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="+", choices=sorted(FIGURES), help="only these pictures")
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent / "images"), help="output folder")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.only or FIGURES:
        FIGURES[name](out)
        print(out / f"{name}.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
