"""Rendering of a running :class:`~marinetraffic.envs.parallel.MarineTrafficEnv`: a top-down chart per frame.

Everything that changes during an episode is read from the env's read-only :meth:`~marinetraffic.envs.parallel.
MarineTrafficEnv.snapshot`; the ships' particulars (names, kinds, hull sizes) from its world.

The frame is the scenario chart of :func:`marinetraffic.viz.scenario_chart.draw_instance` (routes, destinations with
their success radius, static obstacles, land, boundary, current, legend), in ship lengths of the scenario's
reference ship, north up and east to the right, with the moving part drawn over it:

* every ship at its current pose, hull ships as their outlines to scale (:func:`marinetraffic.geometry.hull_outline`,
  the very shape the collision test uses), circular obstacles as circles of their radius, coloured by control kind
  (agent / autopilot / constant / replay, the chart's colours); ships that have left the episode stay faded where
  they ended, labelled with how they ended;
* each ship's wake (its recent track, ``env.snapshot().trails``);
* each live agent's current waypoint (the world owns the route; observation and reward follow the same leg);
* a line from each live agent to its critical obstacle (highest collision risk, paper Section 2.2 / eqs. 4-5),
  labelled with CR and coloured from green (CR 0) to red (CR 1);
* scale bars in L and NM, and the simulated time in s and L/U with the decision step.

Speed: the static chart is drawn once per episode into an Agg canvas and kept as a background; each frame only
restores it and draws the moving artists, which are created once and updated in place (``set_xy``/``set_data``),
so a frame costs a few milliseconds rather than a full figure draw.  If a ship sails out of view the chart is
redrawn once with room to spare.  ``human=True`` draws the same figure in an interactive pyplot window instead.

matplotlib is imported lazily (only when a Renderer is built).
"""

from __future__ import annotations

import inspect
from collections import Counter
from pathlib import Path

import numpy as np

from .. import geometry
from . import labels as labels_layout
from . import scenario_chart
from .colours import cr_colour, ship_colours

FIGURE_SIZE_IN = (7.2, 6.4)
"""Figure size; at the default 100 dpi the frame is 720 x 640 px, both multiples of 16 as video encoders like."""
DEFAULT_DPI = 100
FADED_ALPHA = 0.3
"""Alpha of ships that have left the episode."""
GROW_MARGIN = 0.25
"""When a ship leaves the view, the new view is grown by this share of its size, so that redraws stay rare."""

MAX_LABELLED = 12
"""Up to this many ships every ship is named and every CR line labelled; beyond it the frame carries no text but
the clock, and the CR lines speak by their colour (green 0 to red 1)."""

_END_TEXT = {"goal": "reached", "collision": "collided", "wandering": "wandered off", "time_limit": "out of time"}


class Renderer:
    """Draws an env's current state.  ``draw(env)`` returns the frame as an (H, W, 3) uint8 array; with
    ``human=True`` the frame is also shown in an interactive window (and paced to the env's ``render_fps``)."""

    def __init__(self, human: bool = False, *, size_in: tuple[float, float] = FIGURE_SIZE_IN,
                 dpi: int = DEFAULT_DPI, fps: float | None = None, caption: str | None = None):
        self.human = bool(human)
        self.caption = caption  # e.g. "policy los-pid  seed 3": appended to the title
        self.dpi = int(dpi)
        self.fps = fps
        if self.human:
            import matplotlib.pyplot as plt

            plt.ion()
            self.figure = plt.figure(figsize=size_in, dpi=self.dpi)
            self.canvas = self.figure.canvas
            self._plt = plt
        else:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            self.figure = Figure(figsize=size_in, dpi=self.dpi)
            self.canvas = FigureCanvasAgg(self.figure)
            self._plt = None
        self.ax = self.figure.add_subplot(1, 1, 1)
        self._instance = None
        self._view_m = None  # (x_min, x_max, y_min, y_max) shown, metres
        self._background = None
        self._shown = False

    # ---- building -------------------------------------------------------------------------------------------------

    def _build(self, env, view_m, *, episode: bool = False) -> None:
        """(Re)draw the static chart for ``env.instance`` over ``view_m`` and create the moving artists."""
        from matplotlib.lines import Line2D
        from matplotlib.patches import Circle, Polygon

        ax = self.ax
        ax.cla()
        instance = env.instance
        world = env.world
        self._instance = instance
        self._k = k = 1.0 / instance.reference_length_m
        _draw_static(ax, instance)
        legend = ax.get_legend()
        if legend is not None:
            # Outside the axes, right of the chart: inside it covered the water (the channel of narrow-channel-v1)
            # wherever it was put, and a "best" legend is judged blind to the ships drawn over it each frame.
            legend.set_bbox_to_anchor((1.01, 1.0), transform=ax.transAxes)
            legend.set_loc("upper left")
        self._view_m = view_m
        ax.set_xlim(view_m[2] * k, view_m[3] * k)
        ax.set_ylim(view_m[0] * k, view_m[1] * k)
        scenario_chart.scale_bars(ax, instance, k)  # for the current view
        if self.caption:  # the caller's words (policy and episode seed) say more than the instance's own seed
            ax.set_title(f"{instance.id}  {self.caption}", fontsize=9)
        else:
            ax.set_title(f"{instance.id}" + ("" if instance.seed is None else f"  (seed {instance.seed})"), fontsize=9)
        self.figure.tight_layout()

        blit = not self.human
        self._dynamic = []

        def add(artist):
            artist.set_animated(blit)
            self._dynamic.append(artist)
            return artist

        self._trails, self._hulls, self._labels = [], [], []
        self._colours = colours = ship_colours(world.controls)
        for i, name in enumerate(world.names):
            colour = colours[i]
            self._trails.append(add(ax.add_line(Line2D([], [], color=colour, lw=1.1, alpha=0.75, zorder=10))))
        self._links = []  # per agent: (line, label)
        for _ in env.possible_agents:
            line = add(ax.add_line(Line2D([], [], ls="--", lw=1.2, zorder=11)))
            label = add(ax.text(0, 0, "", fontsize=7, ha="center", va="center", zorder=14,
                                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8)))
            self._links.append((line, label))
        self._waypoints = add(ax.add_line(Line2D([], [], ls="none", marker="o", ms=9, mfc="none",
                                                 mec=scenario_chart.COLOURS["agent"], mew=1.6, zorder=12)))
        for i, name in enumerate(world.names):
            colour = colours[i]
            if world.is_circle[i]:
                radius = max(world.circle_radius_m[i], 0.02 * instance.reference_length_m) * k
                patch = Circle((0.0, 0.0), radius, facecolor=colour, edgecolor="black", lw=0.6, zorder=13)
            else:
                patch = Polygon(np.zeros((5, 2)), closed=True, facecolor=colour, edgecolor="black", lw=0.6,
                                zorder=13)
            self._hulls.append(add(ax.add_patch(patch)))
            label = ax.annotate(name, xy=(0.0, 0.0), xytext=(5, 5), textcoords="offset points",
                                fontsize=7, color=colour, zorder=14)
            # Text is the costly artist (~1 ms each): crowded scenes go without names.
            label.set_visible(world.n <= MAX_LABELLED)
            self._labels.append(add(label))
        self._clock = add(ax.text(0.02, 0.98, "", transform=ax.transAxes, ha="left", va="top", fontsize=7.5,
                                  family="monospace", zorder=15,
                                  bbox=dict(boxstyle="round,pad=0.3", fc="white", ec="#999999", alpha=0.85)))
        self._background = None

    def _view_for(self, env, *, episode: bool) -> tuple[float, float, float, float]:
        """The view: the chart's own extent, grown to hold every ship now (and, for ``episode``, every wake)."""
        x0, x1, y0, y1 = scenario_chart.extent_m(env.instance) if self._view_m is None or episode else self._view_m
        snap = env.snapshot()
        pts = [snap.position_m]
        if episode:
            pts += [t for t in snap.trails.values() if len(t)]
        pts = np.vstack(pts)
        margin = 2.0 * env.instance.reference_length_m
        lo = pts.min(axis=0) - margin
        hi = pts.max(axis=0) + margin
        if lo[0] >= x0 and hi[0] <= x1 and lo[1] >= y0 and hi[1] <= y1:
            return x0, x1, y0, y1
        grow = 0.0 if episode else GROW_MARGIN
        nx0, nx1 = min(x0, lo[0]), max(x1, hi[0])
        ny0, ny1 = min(y0, lo[1]), max(y1, hi[1])
        gx, gy = grow * (nx1 - nx0), grow * (ny1 - ny0)
        return (nx0 - (gx if lo[0] < x0 else 0.0), nx1 + (gx if hi[0] > x1 else 0.0),
                ny0 - (gy if lo[1] < y0 else 0.0), ny1 + (gy if hi[1] > y1 else 0.0))

    # ---- drawing --------------------------------------------------------------------------------------------------

    def draw(self, env, *, episode: bool = False, endings: dict[str, str] | None = None) -> np.ndarray:
        """Draw ``env`` now and return the frame (H, W, 3) uint8.  ``episode=True`` fits the view to every wake
        (for a chart of a whole episode) instead of keeping the running view; ``endings`` (agent -> ``infos[a]
        ["end"]``) names how finished agents ended when the env does not keep it."""
        if env.world is None:
            raise RuntimeError("call reset() before render()")
        if env.instance is not self._instance or episode:
            self._view_m = None
            self._build(env, self._view_for(env, episode=episode), episode=episode)
        else:
            view = self._view_for(env, episode=False)
            if view != self._view_m:
                self._build(env, view)
        self._update(env, endings)
        if self.human:
            return self._show(env)
        if self._background is None:
            self.canvas.draw()  # animated artists are skipped: this is the static chart alone
            self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        else:
            self.canvas.restore_region(self._background)
        for artist in self._dynamic:
            if artist.get_visible():
                self.ax.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def _update(self, env, endings) -> None:
        world = env.world  # the ships' constant particulars (names, hull sizes, kinds)
        snap = env.snapshot()
        k = self._k
        ended = _endings(snap, endings)
        for i, name in enumerate(world.names):
            x, y = snap.position_m[i]
            trail = snap.trails.get(name, ())
            if len(trail):
                t = np.asarray(trail)
                self._trails[i].set_data(t[:, 1] * k, t[:, 0] * k)
            else:
                self._trails[i].set_data([], [])
            hull = self._hulls[i]
            if world.is_circle[i]:
                hull.set_center((y * k, x * k))
            else:
                outline = geometry.hull_outline(world.length_m[i], world.beam_m[i], x, y, snap.heading_rad[i])
                hull.set_xy(np.column_stack([outline[:, 1] * k, outline[:, 0] * k]))
            active = bool(snap.active[i])
            hull.set_alpha(1.0 if active else FADED_ALPHA)
            label = self._labels[i]
            label.xy = (y * k, x * k)
            label.set_text(name if name not in ended else f"{name}: {_END_TEXT.get(ended[name], ended[name])}")
            label.set_alpha(1.0 if active else 0.6)

        overlay = _agent_overlay(snap)
        waypoints = np.array([o[3] for o in overlay]).reshape(-1, 2)
        self._waypoints.set_data(waypoints[:, 1] * k, waypoints[:, 0] * k)
        for line, label in self._links:
            line.set_visible(False)
            label.set_visible(False)
        for a, own, other, _, cr in overlay:
            if other is None:
                continue
            line, label = self._links[snap.possible_agents.index(a)]
            colour = cr_colour(cr)
            line.set_data([own[1] * k, other[1] * k], [own[0] * k, other[0] * k])
            line.set_color(colour)
            # 35 % of the way from the agent: two agents that are each other's critical obstacle share one line but
            # keep their labels apart.
            label.set_position(((0.65 * own[1] + 0.35 * other[1]) * k, (0.65 * own[0] + 0.35 * other[0]) * k))
            label.set_text(f"CR {cr:.2f}" if cr >= 0.01 or cr == 0.0 else f"CR {cr:.0e}")
            label.set_color(colour)
            line.set_visible(True)
            label.set_visible(world.n <= MAX_LABELLED)

        inst = env.instance
        t_nd = snap.t_s * inst.reference_speed_mps / inst.reference_length_m
        lines = [f"t = {snap.t_s:7.1f} s  ({t_nd:5.1f} L/U)", f"step {snap.step} / {inst.max_steps}"]
        if 0 < len(ended) <= 4:
            lines.append("  ".join(f"{a}: {_END_TEXT.get(e, e)}" for a, e in ended.items()))
        elif ended:
            counts = Counter(_END_TEXT.get(e, e) for e in ended.values())
            lines.append(f"{len(snap.agents)} sailing, " + ", ".join(f"{n} {what}" for what, n in counts.items()))
        self._clock.set_text("\n".join(lines))

    def _show(self, env):
        plt = self._plt
        if not self._shown:
            self.figure.show()
            self._shown = True
        self.canvas.draw_idle()
        self.canvas.flush_events()
        fps = self.fps or env.metadata.get("render_fps", 8)
        plt.pause(1.0 / fps)
        buffer = getattr(self.canvas, "buffer_rgba", None)
        if buffer is None:  # pragma: no cover - only non-Agg interactive backends
            return None
        self.canvas.draw()
        return np.asarray(buffer())[..., :3].copy()

    def save(self, path: str | Path, *, dpi: int | None = None, format: str | None = None) -> None:
        """Save the last drawn frame as an image file with everything drawn (PNG, SVG, PDF...)."""
        for artist in self._dynamic:
            artist.set_animated(False)
        try:
            self.figure.savefig(path, dpi=dpi or self.dpi, format=format)
        finally:
            for artist in self._dynamic:
                artist.set_animated(not self.human)
            self._background = None

    def close(self) -> None:
        if self._plt is not None:
            self._plt.close(self.figure)
        self._instance = None
        self._background = None


# ---- the static layer and the pieces borrowed from the scenario chart -----------------------------------------------

def _draw_static(ax, instance) -> None:
    """The scenario chart without its start poses: the frame draws the ships where they are now.

    ``scenario_chart.draw_instance`` draws the start poses (hulls at zorder 7, velocity arrows at zorder 6); when it takes
    ``poses=False`` we ask it not to, otherwise we remove those artists after drawing.
    """
    options = dict(unit="L", legend=True, title=False, scale_bar=False, labels=False)
    if "poses" in inspect.signature(scenario_chart.draw_instance).parameters:
        scenario_chart.draw_instance(ax, instance, poses=False, **options)
        return
    scenario_chart.draw_instance(ax, instance, **options)
    for patch in list(ax.patches):
        if patch.get_zorder() == 7:
            patch.remove()
    for text in list(ax.texts):
        if text.get_zorder() == 6:
            text.remove()


def _endings(snap, given: dict[str, str] | None) -> dict[str, str]:
    """How each agent that left the episode ended (``goal``, ``collision``...): from ``given``, else from the env's
    snapshot, else ``"done"``."""
    known = given or snap.endings
    live = set(snap.agents)
    return {a: known.get(a, "done") for a in snap.possible_agents if a not in live}


def _agent_overlay(snap) -> list[tuple]:
    """Per live agent: (name, own position, critical obstacle's position or None, current waypoint, CR).

    Read from the env's snapshot of its last ``reset``/``step`` (the world's route state and the sensing results), so
    rendering neither recomputes the risk nor touches the episode's random numbers: rendered and unrendered runs stay
    identical.
    """
    out = []
    for a in snap.agents:
        k = snap.possible_agents.index(a)
        own = snap.position_m[snap.agent_ships[k]]
        waypoint = snap.waypoint_m(k)
        if snap.critical[k] < 0:
            out.append((a, own, None, waypoint, 0.0))
            continue
        out.append((a, own, snap.critical_position_m[k], waypoint, float(snap.critical_cr[k])))
    return out


TIME_MARK_FONTSIZE = 6.0


def _time_marks(ax, env, marks: int = 4) -> None:
    """Dots at equal times along every wake, labelled in L/U on the agents' wakes: where the ships were at the same
    moment, which is what one reads an encounter by.  Wakes hold one point per step from the start (unless cut by
    the env's trail length, then no marks)."""
    world = env.world
    snap = env.snapshot()
    inst = env.instance
    k = 1.0 / inst.reference_length_m
    steps = snap.step
    if steps < 2:
        return
    step_nd = inst.dt_s * inst.reference_speed_mps / inst.reference_length_m
    every = max(1, int(round(scenario_chart.nice_number(steps * step_nd / marks) / step_nd)))  # round L/U apart
    colours = ship_colours(world.controls)
    dots, labels = [], []  # every dot (pixels); labels: (dot, text, colour), agents' first: they win a crowded spot
    to_px = ax.transData.transform
    for i, name in enumerate(world.names):
        trail = np.asarray(snap.trails.get(name, ())).reshape(-1, 2)
        if len(trail) < 2 or len(trail) >= env.trail_length:
            continue
        idx = np.arange(every, len(trail), every)
        colour = colours[i]
        ax.plot(trail[idx, 1] * k, trail[idx, 0] * k, ls="none", marker="o", ms=3.5, color=colour, mec="black",
                mew=0.4, zorder=12)
        pixels = to_px(np.column_stack([trail[idx, 1] * k, trail[idx, 0] * k]))
        dots.extend(pixels)
        if world.controls[i] == "agent" or world.n <= 4:
            first = world.controls[i] == "agent"
            for j, px in zip(idx, pixels):
                labels.append((not first, len(labels), px, f"{j * step_nd:.3g}", colour))
    labels.sort(key=lambda item: item[:2])
    dpi = ax.figure.dpi
    sizes = [labels_layout.text_box_px(text, TIME_MARK_FONTSIZE, dpi) for *_, text, _ in labels]
    corners = labels_layout.place([px for _, _, px, _, _ in labels], sizes, obstacles_px=dots)
    for (_, _, px, text, colour), corner in zip(labels, corners):
        if corner is None:
            continue  # no free spot beside this dot: leave the number out rather than cover another
        offset_pt = ((corner[0] - px[0]) * 72.0 / dpi, (corner[1] - px[1]) * 72.0 / dpi)
        ax.annotate(text, xy=tuple(ax.transData.inverted().transform(px)), xytext=offset_pt,
                    textcoords="offset points", ha="left", va="bottom", fontsize=TIME_MARK_FONTSIZE,
                    color=colour, zorder=12)
    ax.text(0.02, 0.02, f"dots every {every * step_nd:.3g} L/U", transform=ax.transAxes, fontsize=6.5,
            ha="left", va="bottom", color="#444444", zorder=15)


def episode_chart(env, path: str | Path, *, dpi: int = 120, size_in: tuple[float, float] = FIGURE_SIZE_IN,
                  endings: dict[str, str] | None = None, format: str | None = None,
                  caption: str | None = None) -> None:
    """Write one chart of the episode so far (every wake in full, view fitted to them) to ``path``; the format
    follows the suffix unless given; ``caption`` (the policy and seed) is added to the title."""
    renderer = Renderer(human=False, size_in=size_in, dpi=dpi, caption=caption)
    try:
        renderer.draw(env, episode=True, endings=endings)
        _time_marks(renderer.ax, env)
        renderer.save(path, format=format or Path(path).suffix.lstrip(".") or "png")
    finally:
        renderer.close()


__all__ = ["Renderer", "episode_chart", "FIGURE_SIZE_IN"]
