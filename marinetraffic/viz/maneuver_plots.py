"""Manoeuvre plots: the turning-circle track with its IMO measures, the zig-zag time histories, the crash-stop track
and speed, the spiral curve r'(delta) and the pull-out yaw-rate decay.

The drawing conventions are those of the manoeuvring-trial reports of MSC/Circ.1053 and ITTC 7.5-04-02-01: the track
of midship in ship lengths with the original course pointing up (north, +x) and starboard to the right (east, +y),
advance measured along the original course to the 90 deg heading point, transfer and tactical diameter across it at
90 and 180 deg; zig-zag as heading change and rudder angle against time with the overshoots marked.

matplotlib is imported inside the functions (it is optional and heavy), and only through ``matplotlib.figure.Figure``:
no pyplot, so no global figure state and no GUI backend, which keeps these safe in worker processes and on headless
machines.  Each function returns the figure and, given a path, also writes it.
"""

from __future__ import annotations

import math

import numpy as np

from ..files import atomic_path
from ..geometry import hull_outline
from ..sim.maneuvers import (IMO_TRACK_REACH_MAX_L, PulloutResult, SpiralResult, StoppingResult, TurningResult,
                             ZigzagResult, imo_criteria)
from .colours import MANOEUVRE_HULL_COLOUR as _HULL
from .colours import MANOEUVRE_MARK_COLOUR as _MARK
from .colours import MANOEUVRE_TRACK_COLOUR as _TRACK


def _save(fig, path) -> None:
    if path is not None:
        with atomic_path(path) as tmp:  # creates the folder; same suffix, so savefig picks the format
            fig.savefig(tmp, dpi=150)


def _dimension(ax, p0, p1, label: str, *, offset=(0.0, 0.0), rotation=0.0) -> None:
    """A double-headed dimension arrow from p0 to p1 (plot coordinates) with a label at its middle."""
    ax.annotate("", xy=p1, xytext=p0,
                arrowprops=dict(arrowstyle="<->", color=_MARK, lw=1.1, shrinkA=0, shrinkB=0))
    mid = (0.5 * (p0[0] + p1[0]) + offset[0], 0.5 * (p0[1] + p1[1]) + offset[1])
    ax.text(mid[0], mid[1], label, color=_MARK, fontsize=8.5, ha="center", va="center", rotation=rotation,
            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85))


def plot_turning(result: TurningResult, path=None, *, hull_every_deg: float = 45.0):
    """Turning-circle track of midship in ship lengths, with hull outlines to scale every ``hull_every_deg`` of
    heading change over the first turn, advance / transfer / tactical diameter dimensioned, the fitted steady
    circle dashed, and a table of the figures with the IMO verdicts."""
    from matplotlib.figure import Figure

    vessel = result.vessel
    traj = result.trajectory
    L = vessel.length_m
    sign = 1.0 if result.rudder_deg > 0 else -1.0
    # Plot axes: horizontal = east (y), vertical = north (x), both in L.
    east = traj.y_m / L
    north = traj.x_m / L
    heading_change = sign * (traj.psi_rad - traj.psi_rad[0])

    fig = Figure(figsize=(10.0, 7.2), layout="constrained")
    grid = fig.add_gridspec(1, 2, width_ratios=(3.0, 1.0))
    ax = fig.add_subplot(grid[0, 0])
    panel = fig.add_subplot(grid[0, 1])
    panel.set_axis_off()

    first = heading_change <= 2 * math.pi
    ax.plot(east[first], north[first], color=_TRACK, lw=1.8, label="track of midship (first turn)")
    ax.plot(east[~first], north[~first], color=_TRACK, lw=0.9, alpha=0.45, label="later turns")
    ax.plot([0, 0], [-0.6, max(north.max(), 1.0) + 0.5], color="0.55", lw=0.8, ls=(0, (6, 4)), zorder=0,
            label="original course")

    # Hull outlines to scale at equal heading steps, so that the drift angle shows against the track.
    for target in np.arange(0.0, 360.0 + 1e-9, hull_every_deg):
        i = int(np.searchsorted(heading_change, math.radians(target)))
        if i >= len(traj):
            break
        outline = hull_outline(L, vessel.beam_m, traj.x_m[i], traj.y_m[i], traj.psi_rad[i]) / L
        ax.fill(outline[:, 1], outline[:, 0], fc=_HULL, ec="black", lw=0.6, alpha=0.55, zorder=3)

    # IMO measures at the interpolated 90 and 180 deg points, dimensioned outside the track where possible:
    # advance beside the original course on the side away from the turn, transfer above the 90 deg point.
    def point_at(deg: float):
        rad = math.radians(deg)
        return (float(np.interp(rad, heading_change, east)), float(np.interp(rad, heading_change, north)))

    def extension(p0, p1) -> None:
        ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=_MARK, lw=0.5, ls=":", zorder=1)

    gap = 0.3
    if math.isfinite(result.advance_L):
        e90, n90 = point_at(90.0)
        side_x = -sign * gap
        extension((0.0, 0.0), (side_x, 0.0))
        extension((e90, n90), (side_x, n90))
        _dimension(ax, (side_x, 0.0), (side_x, n90), f"advance {result.advance_L:.2f} L",
                   rotation=90.0)
        top = n90 + gap
        extension((0.0, 0.0), (0.0, top))
        extension((e90, n90), (e90, top))
        _dimension(ax, (0.0, top), (e90, top), f"transfer {result.transfer_L:.2f} L", offset=(0.0, 0.12))
        ax.plot([e90], [n90], marker="o", color=_MARK, ms=3.5, zorder=4)
    if math.isfinite(result.tactical_diameter_L):
        e180, n180 = point_at(180.0)
        _dimension(ax, (0.0, n180), (e180, n180), f"tactical diameter {result.tactical_diameter_L:.2f} L",
                   offset=(0.0, 0.14))
        ax.plot([e180], [n180], marker="o", color=_MARK, ms=3.5, zorder=4)
    if math.isfinite(result.steady_diameter_L):
        cx, cy = result.steady_centre_m
        theta = np.linspace(0.0, 2 * math.pi, 361)
        radius = 0.5 * result.steady_diameter_L
        ax.plot(cy / L + radius * np.sin(theta), cx / L + radius * np.cos(theta), color=_MARK, lw=0.9,
                ls=(0, (3, 3)), label=f"steady circle, D = {result.steady_diameter_L:.2f} L")
    ax.plot([0.0], [0.0], marker="o", color=_MARK, ms=4, zorder=4, ls="none", label="rudder order")

    ax.set_aspect("equal")
    ax.set_xlabel("y / L  (east, starboard of the original course)")
    ax.set_ylabel("x / L  (north, along the original course)")
    ax.set_title(f"{vessel.name}: turning circle, rudder {abs(result.rudder_deg):g} deg {result.side}, "
                 f"{_speed_label(vessel)}")
    ax.grid(True, color="0.9", lw=0.6)
    ax.margins(0.06)
    ax.legend(loc="lower right" if sign > 0 else "lower left", fontsize=8, framealpha=0.9)

    lines = [
        f"{vessel.name}",
        f"L = {L:g} m, L/U = {vessel.time_scale_s:.2f} s",
        f"rudder {result.rudder_deg:+g} deg",
        f"rate {math.degrees(vessel.rudder_rate_max_radps):g} deg/s, dt' {result.dt_nd:g}",
        "",
        f"advance         {result.advance_L:6.2f} L",
        f"transfer        {result.transfer_L:6.2f} L",
        f"tactical diam.  {result.tactical_diameter_L:6.2f} L",
        f"steady diam.    {result.steady_diameter_L:6.2f} L",
        f"t(90 deg)       {result.t90_s:6.1f} s",
        f"t(180 deg)      {result.t180_s:6.1f} s",
        f"t(360 deg)      {result.t360_s:6.1f} s",
        f"steady U/U0     {result.speed_ratio:6.3f}",
        f"steady drift    {result.drift_deg:6.1f} deg",
    ]
    criteria = imo_criteria(vessel, [result])
    if criteria:
        lines += ["", "IMO MSC.137(76)"]
        for c in criteria:
            lines.append(f"{c.criterion.split(',')[0]:<17} <= {c.limit:g} L  {'pass' if c.passed else 'FAIL'}")
    panel.text(0.0, 0.98, "\n".join(lines), transform=panel.transAxes, family="monospace", fontsize=8.2,
               va="top", ha="left", bbox=dict(boxstyle="round,pad=0.5", fc="white", ec="0.7"))
    _save(fig, path)
    return fig


def plot_zigzag(result: ZigzagResult, path=None):
    """Heading change and rudder angle against time, with the switching headings, the rudder reversals and the
    overshoot angles marked."""
    from matplotlib.figure import Figure

    vessel = result.vessel
    traj = result.trajectory
    t = traj.t_s
    heading = np.degrees(result.heading_change_rad)
    rudder = np.degrees(traj.delta_rad)

    fig = Figure(figsize=(9.0, 5.0), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(t, heading, color=_TRACK, lw=1.8, label="heading change  psi - psi0")
    ax.plot(t, rudder, color=_MARK, lw=1.3, label="rudder angle  delta")
    ax.plot(t, np.degrees(traj.delta_c_rad), color=_MARK, lw=0.7, ls=(0, (2, 2)), alpha=0.7,
            label="rudder command")
    for level in (result.heading_deg, -result.heading_deg):
        ax.axhline(level, color="0.5", lw=0.7, ls=(0, (6, 4)))
    ax.axhline(0.0, color="0.75", lw=0.6)
    for ts in result.switch_times_s:
        ax.axvline(ts, color="0.8", lw=0.6, ls=":")

    # Overshoot k is beyond the switching heading on the side the ship was turning to before reversal k.
    side = -1.0 if result.port_first else 1.0
    for k, (ov, tp) in enumerate(zip(result.overshoots_deg, result.peak_times_s)):
        s = side if k % 2 == 0 else -side
        peak = s * (result.heading_deg + ov)
        ax.annotate("", xy=(tp, peak), xytext=(tp, s * result.heading_deg),
                    arrowprops=dict(arrowstyle="<->", color=_TRACK, lw=0.9, shrinkA=0, shrinkB=0))
        ax.text(tp, peak + s * 1.2, f"overshoot {k + 1}: {ov:.2f} deg", ha="center" if tp < 0.9 * t[-1] else "right",
                va="bottom" if s > 0 else "top", fontsize=8.5, color=_TRACK)

    lo = min(heading.min(), rudder.min())
    hi = max(heading.max(), rudder.max())
    pad = 0.18 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0.0, 1.06 * t[-1])
    ax.set_xlabel("time since the first rudder order (s)")
    ax.set_ylabel("angle (deg; + = starboard)")
    first = "port" if result.port_first else "starboard"
    ax.set_title(f"{vessel.name}: {result.name} zig-zag, {first} first, {_speed_label(vessel)}, "
                 f"rudder rate {math.degrees(vessel.rudder_rate_max_radps):g} deg/s")
    ax.grid(True, color="0.92", lw=0.6)
    ax.legend(loc="lower left", fontsize=8, framealpha=0.9, ncol=3)
    _save(fig, path)
    return fig


def plot_stopping(result: StoppingResult, path=None):
    """Crash stop: midship's track in L (original course up) with the head reach and lateral deviation marked,
    and u/U0 and the propeller rpm against time."""
    from matplotlib.figure import Figure

    vessel = result.vessel
    traj = result.trajectory
    L = vessel.length_m
    fig = Figure(figsize=(10.0, 5.6), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.6))
    ax = fig.add_subplot(grid[:, 0])
    ax.plot(traj.y_m / L, traj.x_m / L, color=_TRACK, lw=1.8, label="track of midship")
    for i in np.linspace(0, len(traj) - 1, 6).astype(int):
        outline = hull_outline(L, vessel.beam_m, traj.x_m[i], traj.y_m[i], traj.psi_rad[i]) / L
        ax.fill(outline[:, 1], outline[:, 0], fc=_HULL, ec="black", lw=0.6, alpha=0.45, zorder=3)
    ax.axhline(result.head_reach_L, color=_MARK, lw=0.8, ls=(0, (4, 3)))
    ax.axhline(IMO_TRACK_REACH_MAX_L, color="0.5", lw=0.8, ls=(0, (2, 2)), label="IMO track reach 15 L")
    ax.text(0.05, result.head_reach_L, f" head reach {result.head_reach_L:.2f} L\n track reach "
            f"{result.track_reach_L:.2f} L", color=_MARK, fontsize=8.5, va="bottom")
    ax.set_aspect("equal")
    ax.set_xlim(-2.0, 2.0)
    ax.set_ylim(-0.8, max(IMO_TRACK_REACH_MAX_L, result.head_reach_L) + 1.0)
    ax.set_xlabel("y / L")
    ax.set_ylabel("x / L (original course)")
    ax.grid(True, color="0.9", lw=0.6)
    ax.legend(loc="lower right", fontsize=8)
    top = fig.add_subplot(grid[0, 1])
    top.plot(traj.t_s, traj.u_mps / vessel.design_speed_mps, color=_TRACK, lw=1.6, label="u / U0")
    top.axvline(result.stop_time_s, color=_MARK, lw=0.8, ls=":")
    top.set_ylabel("u / U0")
    top.grid(True, color="0.92", lw=0.6)
    top.set_title(f"{vessel.name}: crash stop from {_speed_label(vessel)}, stopped after "
                  f"{result.stop_time_s:.0f} s")
    bottom = fig.add_subplot(grid[1, 1], sharex=top)
    bottom.plot(traj.t_s, traj.n_rps * 60.0, color=_MARK, lw=1.4)
    bottom.axhline(0.0, color="0.7", lw=0.6)
    bottom.set_ylabel("propeller (rpm)")
    bottom.set_xlabel("time since the astern order (s)")
    bottom.grid(True, color="0.92", lw=0.6)
    _save(fig, path)
    return fig


def plot_spiral(result: SpiralResult, path=None):
    """Spiral curve: steady r' against the rudder angle, the descending and ascending passes (direct spiral) or
    the reverse-spiral points joined in order."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    d = np.asarray(result.rudder_deg)
    r = np.asarray(result.yaw_rate_nd)
    if result.kind == "dieudonne":
        half = (len(d) + 1) // 2
        ax.plot(d[:half], r[:half], "o-", color=_TRACK, ms=4, lw=1.2, label="rudder stepped to port")
        ax.plot(d[half - 1:], r[half - 1:], "s--", color=_MARK, ms=4, lw=1.0, label="rudder stepped back")
        title = "direct (Dieudonne) spiral"
    else:
        ax.plot(d, r, "o-", color=_TRACK, ms=4, lw=1.2, label="mean rudder for each commanded r'")
        title = "reverse (Bech) spiral"
    ax.axhline(0.0, color="0.6", lw=0.7)
    ax.axvline(0.0, color="0.6", lw=0.7)
    ax.set_xlabel("rudder angle (deg; + = starboard)")
    ax.set_ylabel("steady yaw rate  r' = r L / U")
    ax.set_title(f"{result.vessel.name}: {title}, loop width {result.loop_width_deg:.2f} deg")
    ax.grid(True, color="0.92", lw=0.6)
    ax.legend(loc="upper left", fontsize=8)
    _save(fig, path)
    return fig


def plot_pullout(result: PulloutResult, path=None):
    """Pull-out: r' against time for the starboard and the port turn, the rudder returned to zero at the mark."""
    from matplotlib.figure import Figure

    vessel = result.vessel
    fig = Figure(figsize=(8.5, 4.8), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    for side, colour in (("starboard", _TRACK), ("port", _MARK)):
        traj = result.trajectories[side]
        ax.plot(traj.t_s, traj.yaw_rate_nd(vessel.length_m), color=colour, lw=1.5,
                label=f"{side}: residual r' {result.residual_yaw_rate_nd[side]:+.4f}")
        zero = np.flatnonzero(traj.delta_c_rad == 0.0)
        if zero.size:
            ax.axvline(traj.t_s[zero[0]], color="0.7", lw=0.7, ls=":")
    ax.axhline(0.0, color="0.6", lw=0.7)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("yaw rate  r' = r L / U")
    ax.set_title(f"{vessel.name}: pull-out after a {result.rudder_deg:g} deg turn, {_speed_label(vessel)}")
    ax.grid(True, color="0.92", lw=0.6)
    ax.legend(loc="upper right", fontsize=8)
    _save(fig, path)
    return fig


def plot_weather_runs(series: dict, path=None):
    """Straight runs in weather (:func:`marinetraffic.sim.maneuvers.weather_run`): ``series`` maps a panel title to
    {label: (x values, results, x label)}; each panel shows the speed loss (%) and the crab angle (deg) of every
    label against x."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * len(series), 6.2), layout="constrained")
    axes = fig.subplots(2, len(series), squeeze=False)
    colours = (_TRACK, _MARK, "#27ae60", "#8e44ad")
    for col, (title, lines) in enumerate(series.items()):
        top, bottom = axes[0][col], axes[1][col]
        for colour, (label, (xs, results, xlabel)) in zip(colours, lines.items()):
            top.plot(xs, [100.0 * (1.0 - r.speed_ratio) for r in results], "o-", color=colour, label=label)
            bottom.plot(xs, [r.crab_deg for r in results], "o-", color=colour, label=label)
            bottom.set_xlabel(xlabel)
        crabs = [abs(r.crab_deg) for _, results, _ in lines.values() for r in results]
        if max(crabs, default=0.0) < 1e-6:
            bottom.set_ylim(-1.0, 1.0)  # no crab at all (rounding noise only)
        top.set_title(title, fontsize=10)
        top.set_ylabel("speed loss at fixed rpm (%)")
        bottom.set_ylabel("crab angle, course minus heading (deg)")
        for ax in (top, bottom):
            ax.grid(True, color="0.92", lw=0.6)
            ax.legend(fontsize=8)
    _save(fig, path)
    return fig


def _speed_label(vessel) -> str:
    from ..units import mps_to_kn

    return f"{mps_to_kn(vessel.design_speed_mps):.1f} kn"


def plot_ship_overview(stops: dict, spirals: dict, pullout: PulloutResult, head_seas: dict, path=None):
    """One picture of the ships outside the design point (the README's ship section), four panels: crash stops
    (u/U0 against time, one line per hull in ``stops``: name -> StoppingResult), spiral curves (``spirals``: name ->
    SpiralResult), one pull-out (r' against time, both sides) and the speed loss in head seas (``head_seas``: name
    -> (Hs list in m, WeatherRunResult list))."""
    from matplotlib.figure import Figure

    colours = (_TRACK, _MARK, "#27ae60", "#8e44ad")
    fig = Figure(figsize=(11.0, 8.0), layout="constrained")
    (a, b), (c, d) = fig.subplots(2, 2)
    for colour, (name, result) in zip(colours, stops.items()):
        traj = result.trajectory
        a.plot(traj.t_s, traj.u_mps / result.vessel.design_speed_mps, color=colour, lw=1.6,
               label=f"{name}: track reach {result.track_reach_L:.2f} L, {result.stop_time_s:.0f} s")
    a.axhline(0.0, color="0.6", lw=0.7)
    a.set_title("crash stop: full astern from full ahead (IMO: track reach <= 15 L)", fontsize=10)
    a.set_xlabel("time since the astern order (s)")
    a.set_ylabel("u / U0")
    for colour, (name, result) in zip(colours, spirals.items()):
        b.plot(result.rudder_deg, result.yaw_rate_nd, "o-", color=colour, ms=3, lw=1.0,
               label=f"{name}: loop {result.loop_width_deg:.2f} deg")
    b.axhline(0.0, color="0.6", lw=0.7)
    b.axvline(0.0, color="0.6", lw=0.7)
    b.set_title("direct (Dieudonne) spiral", fontsize=10)
    b.set_xlabel("rudder angle (deg; + = starboard)")
    b.set_ylabel("steady r' = r L / U")
    vessel = pullout.vessel
    for colour, side in zip(colours, ("starboard", "port")):
        traj = pullout.trajectories[side]
        c.plot(traj.t_s, traj.yaw_rate_nd(vessel.length_m), color=colour, lw=1.5,
               label=f"{side}: residual r' {pullout.residual_yaw_rate_nd[side]:+.3f}")
    c.axhline(0.0, color="0.6", lw=0.7)
    c.set_title(f"{vessel.name}: pull-out after a {pullout.rudder_deg:g} deg turn", fontsize=10)
    c.set_xlabel("time (s)")
    c.set_ylabel("r' = r L / U")
    for colour, (name, (heights, results)) in zip(colours, head_seas.items()):
        d.plot(heights, [100.0 * (1.0 - r.speed_ratio) for r in results], "o-", color=colour, label=name)
    d.set_title("head seas (JONSWAP) at fixed rpm", fontsize=10)
    d.set_xlabel("significant wave height Hs (m)")
    d.set_ylabel("speed loss (%)")
    for ax in (a, b, c, d):
        ax.grid(True, color="0.92", lw=0.6)
        ax.legend(fontsize=8)
    _save(fig, path)
    return fig
