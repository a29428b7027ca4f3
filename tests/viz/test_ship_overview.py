"""The README's ship picture (viz.maneuver_plots.plot_ship_overview) draws what the manoeuvres computed."""

from __future__ import annotations

import math

from marinetraffic.sim import maneuvers as mv
from marinetraffic.sim.dynamics import weather
from marinetraffic.sim.vessels import KCS_MMG_STANDARD, KVLCC2
from marinetraffic.viz import maneuver_plots as plots


def test_the_overview_has_its_four_panels_and_the_figures_in_its_legends(tmp_path):
    stop = mv.stopping(KCS_MMG_STANDARD)
    spiral = mv.spiral(KCS_MMG_STANDARD, rudders_deg=(5.0, 0.0, -5.0))
    pull = mv.pullout(KVLCC2, turn_nd=10.0)
    runs = [mv.weather_run(KCS_MMG_STANDARD, sea=weather.Sea(hs, tp, 0.0), duration_nd=20.0, average_nd=5.0)
            for hs, tp in ((2.0, 7.0), (4.0, 9.0))]
    path = tmp_path / "overview.png"
    fig = plots.plot_ship_overview({"kcs-mmg-standard": stop}, {"kcs-mmg-standard": spiral}, pull,
                                   {"kcs-mmg-standard": ([2.0, 4.0], runs)}, path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    axes = fig.axes
    assert len(axes) == 4
    labels = [[t.get_text() for t in ax.get_legend().get_texts()] for ax in axes]
    assert labels[0] == [f"kcs-mmg-standard: track reach {stop.track_reach_L:.2f} L, {stop.stop_time_s:.0f} s"]
    assert labels[1] == [f"kcs-mmg-standard: loop {spiral.loop_width_deg:.2f} deg"]
    assert labels[2] == [f"{side}: residual r' {pull.residual_yaw_rate_nd[side]:+.3f}"
                         for side in ("starboard", "port")]
    # the speed-loss panel plots 100 (1 - U/U0) of each run
    ys = axes[3].get_lines()[0].get_ydata()
    assert all(math.isclose(y, 100.0 * (1.0 - r.speed_ratio)) for y, r in zip(ys, runs))
