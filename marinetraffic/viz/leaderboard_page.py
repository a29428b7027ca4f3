"""The leaderboard page, ``leaderboard/index.html``: one self-contained file drawn from the board's entries.

:func:`render_html` lays out the sortable table (each entry linking to its description page), an SVG bar chart of
per-family scores, an episode replay viewer, and per entry SVG trajectory thumbnails (north up, with a scale bar)
and a per-scenario table, from the entries of :mod:`marinetraffic.evaluation.leaderboard`, which collects them from
the result files and writes the page.  The replay moves the ships (hulls to scale) along the thumbnails' stored
trajectories, at their stored time stamps, with play/pause and a time slider; its data is a JSON block of the page.
The style sheet and the scripts are template files shipped with the package (``viz/page/leaderboard.css``,
``leaderboard.js`` to sort, ``replay.js`` to replay) and inlined, so that a Content-Security-Policy (:data:`CSP`)
can forbid loading anything from elsewhere.  Every text taken from a result is escaped; colours come from
:mod:`.colours`; the output is deterministic (sorted inputs, fixed number formatting).
"""

from __future__ import annotations

import html
import json
import math
from functools import lru_cache
from importlib import resources

from ..evaluation import metrics
from ..evaluation.leaderboard import (LEGEND, SITUATION_ABBREVIATIONS, SITUATIONS, Entry, card_file_name, fmt,
                                      fmt_interval, fmt_percent, per_scenario, shown_families)
from .colours import (CONTROL_COLOURS, GRID_COLOUR, INK_COLOUR, LAND_COLOUR, OBSTACLE_COLOUR, SERIES_COLOURS,
                      THUMB_COLLISION_COLOUR, THUMB_GOAL_COLOUR, UNKNOWN_CONTROL_COLOUR)

__all__ = ["CSP", "render_html", "page_asset", "scale_length_m", "scale_label"]

CSP = ("default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:; "
       "base-uri 'none'; form-action 'none'")
"""Nothing is loaded from elsewhere: the page and the description pages carry their style and script inline."""

ROUTE_COLOUR = CONTROL_COLOURS["agent"]
"""The thumbnails draw every planned route in the agent ships' colour."""


@lru_cache(maxsize=None)
def page_asset(name: str) -> str:
    """The text of a template file of ``viz/page/`` (``leaderboard.css``, ``leaderboard.js``, ``replay.js``),
    surrounding blank lines removed."""
    return resources.files(__package__).joinpath("page").joinpath(name).read_text(encoding="utf-8").strip()


def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _sortval(value) -> str:
    return "" if value is None else f"{value:.6f}"


def _ci_cell(triple, signed: bool = False) -> tuple[str, str]:
    """A mean with its interval on a second, smaller line (so that the table stays narrow)."""
    if triple is None or triple[0] is None:
        return ("–", "")
    text = _e(fmt_interval((triple[0], None, None), signed=signed))
    if triple[1] is not None and triple[2] is not None:
        text += f"<br><small>[{_e(fmt_interval((triple[1], None, None), signed=signed))}, " \
                f"{_e(fmt_interval((triple[2], None, None), signed=signed))}]</small>"
    return (text, _sortval(triple[0]))


# (heading, tooltip, value of a public column); the held-out score and Δ LOS-PID are placed by _table_html
_METRIC_COLUMNS = (
    ("Success", "share of agent ships that reached their destination", lambda c: c.success, "percent"),
    ("Clear. med (L)", "median over agent ships of the achieved minimum hull clearance, in own ship lengths",
     lambda c: c.clearance_median_L, "L"),
    ("Clear. p5 (L)", "5th percentile of the achieved minimum hull clearance, in own ship lengths",
     lambda c: c.clearance_p05_L, "L"),
    ("Near miss", "share of agent ships with a near miss (hull clearance in the near-miss band)",
     lambda c: c.near_miss, "percent"),
    ("Collision", "share of agent ships that collided or grounded", lambda c: c.collision, "percent"),
    ("Grounding", "share of agent ships that grounded", lambda c: c.grounding, "percent"),
    ("COLREG", "share of judged encounters that were compliant", lambda c: c.compliance, "percent"),
    *((SITUATION_ABBREVIATIONS[s], f"COLREG compliance in {s} encounters", (lambda c, s=s: c.by_situation.get(s)),
       "percent") for s in SITUATIONS),
    ("Safe COLREG", "compliance among encounters that ended with no near miss or collision",
     lambda c: c.safe_compliance, "percent"),
    ("Undecided", "share of risky encounters the rules do not settle (counted, not judged)",
     lambda c: c.undecided, "percent"),
)


def _metric_cell(value, kind: str) -> tuple[str, str]:
    return ((fmt_percent(value) if kind == "percent" else fmt(value, 2)), _sortval(value))


def _table_html(entries_: list[Entry]) -> str:
    heads = [("#", "rank", "number"), ("Policy", "policy name and version; links to its description", "text"),
             ("Public", "mean public score [95 % bootstrap interval]", "number"),
             ("Held-out", "mean held-out score [95 % bootstrap interval]", "number"),
             ("Δ LOS-PID", "paired difference in public score to LOS-PID on the same (scenario, seed) pairs",
              "number")]
    heads += [(h, tip, "number") for h, tip, _, _ in _METRIC_COLUMNS]
    out = ['<table id="board"><thead><tr>']
    out += [f'<th data-type="{t}" scope="col" title="{_e(tip)}">{_e(h)}</th>' for h, tip, t in heads]
    out.append("</tr></thead><tbody>")
    for rank, e in enumerate(entries_, 1):
        p = e.public
        name = (f'<a class="card-link" href="{_e(card_file_name(e.policy, e.version))}">{_e(e.policy)}</a> '
                f"<small>v{_e(e.version)}</small>")
        if e.privileged:
            name += '<br><span class="priv" title="reads ground truth beyond its observation">privileged</span>'
        cells = [(str(rank), _sortval(rank)), (name, _e(e.policy.lower()))]
        cells.append(_ci_cell(p.score) if p is not None else ("–", ""))
        cells.append(_ci_cell(e.heldout.score) if e.heldout is not None else ("–", ""))
        cells.append(_ci_cell(p.delta, signed=True) if p is not None else ("–", ""))
        for _, _, value, kind in _METRIC_COLUMNS:
            cells.append(_metric_cell(value(p), kind) if p is not None else ("–", ""))
        out.append(f'<tr data-policy="{_e(e.policy)}">' + "".join(
            f'<td data-sort="{s}">{t}</td>' for t, s in cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def _bar_chart(entries_: list[Entry], families: list[str]) -> str:
    shown = [e for e in entries_ if e.public is not None]
    if not shown or not families:
        return "<p>No public results yet.</p>"
    group_w, bar_gap, left, top, height = 150.0, 2.0, 40.0, 10.0, 200.0
    bar_w = max(4.0, (group_w - 30.0) / len(shown) - bar_gap)
    width = left + group_w * len(families) + 10.0
    parts = [f'<svg id="family-chart" xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" '
             f'height="{top + height + 40:.0f}" viewBox="0 0 {width:.0f} {top + height + 40:.0f}" role="img" '
             'aria-label="public score per scenario family">']
    for tick in (0, 25, 50, 75, 100):
        y = top + height * (1 - tick / 100)
        parts.append(f'<line x1="{left:.0f}" x2="{width - 10:.0f}" y1="{y:.1f}" y2="{y:.1f}" stroke="{GRID_COLOUR}"/>'
                     f'<text x="{left - 5:.0f}" y="{y + 4:.1f}" font-size="10" text-anchor="end">{tick}</text>')
    for g, family in enumerate(families):
        x0 = left + g * group_w + 15.0
        for k, e in enumerate(shown):
            mean, lo, hi = e.public.families.get(family, (None, None, None))
            if mean is None:
                continue
            x = x0 + k * (bar_w + bar_gap)
            h = height * max(0.0, min(mean, 100.0)) / 100.0
            colour = SERIES_COLOURS[k % len(SERIES_COLOURS)]
            parts.append(f'<rect x="{x:.1f}" y="{top + height - h:.1f}" width="{bar_w:.1f}" height="{h:.1f}" '
                         f'fill="{colour}"><title>{_e(e.policy)} on {_e(family)}: {mean:.1f}</title></rect>')
            if lo is not None and hi is not None:
                cx = x + bar_w / 2
                y_lo, y_hi = top + height * (1 - lo / 100), top + height * (1 - hi / 100)
                parts.append(f'<line x1="{cx:.1f}" x2="{cx:.1f}" y1="{y_lo:.1f}" y2="{y_hi:.1f}" stroke="{INK_COLOUR}" '
                             'stroke-width="1"/>')
        parts.append(f'<text x="{x0 + (group_w - 30) / 2:.1f}" y="{top + height + 16:.0f}" font-size="12" '
                     f'text-anchor="middle">{_e(family)}</text>')
    parts.append("</svg>")
    legend = ['<p class="legend">'] + [f'<span><i style="background:{SERIES_COLOURS[k % len(SERIES_COLOURS)]}"></i>'
                                       f'{_e(e.policy)}</span>' for k, e in enumerate(shown)] + ["</p>"]
    return "".join(parts) + "".join(legend)


def scale_length_m(span_m: float) -> float:
    """A round length (1, 2 or 5 times a power of ten metres) of about a quarter of ``span_m``, for a scale bar."""
    target = max(span_m / 4.0, 1.0)
    power = 10.0 ** math.floor(math.log10(target))
    return max(m * power for m in (1.0, 2.0, 5.0) if m * power <= target)


def scale_label(length_m: float) -> str:
    return f"{length_m / 1000:g} km" if length_m >= 1000 else f"{length_m:g} m"


def _scale_bar(vb, sw: float) -> str:
    """A scale bar in the lower left corner of a north-up drawing whose view box is ``vb`` (metres)."""
    length = scale_length_m(vb[2])
    x = vb[0] + 6 * sw
    y = vb[1] + vb[3] - 6 * sw
    tick = 3 * sw
    return (f'<g class="scale"><path d="M{x:.0f},{y - tick:.0f}V{y:.0f}H{x + length:.0f}V{y - tick:.0f}" '
            f'fill="none" stroke="{INK_COLOUR}" stroke-width="{1.2 * sw:.1f}"/>'
            f'<text x="{x + length / 2:.0f}" y="{y - 3 * sw:.0f}" font-size="{9 * sw:.0f}" text-anchor="middle" '
            f'fill="{INK_COLOUR}">{_e(scale_label(length))}</text></g>')


def _view_box(extent_m) -> tuple[tuple[float, float, float, float], float]:
    """North up, east right: screen x = y_m, screen y = -x_m; the extent padded by 8 % and made square."""
    x0, x1, y0, y1 = extent_m
    span = max(x1 - x0, y1 - y0, 1.0) * 1.16
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return (cy - span / 2, -cx - span / 2, span, span), span


def _thumb_svg(t, size: int = 120) -> str:
    vb, span = _view_box(t.extent_m)
    sw = span / size  # one screen pixel in metres

    def pts(points):
        return " ".join(f"{y:.0f},{-x:.0f}" for x, y in points)

    parts = [f'<svg class="thumb" xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}" '
             f'viewBox="{vb[0]:.0f} {vb[1]:.0f} {vb[2]:.0f} {vb[3]:.0f}">']
    for poly in t.polygons_m:
        parts.append(f'<polygon points="{pts(poly)}" fill="{LAND_COLOUR}" stroke="none"/>')
    for x, y, r in t.circles_m:
        parts.append(f'<circle cx="{y:.0f}" cy="{-x:.0f}" r="{r:.0f}" fill="{OBSTACLE_COLOUR}"/>')
    for route in t.routes_m.values():
        parts.append(f'<polyline points="{pts(route)}" fill="none" stroke="{ROUTE_COLOUR}" stroke-opacity=".45" '
                     f'stroke-width="{sw:.1f}" stroke-dasharray="{4 * sw:.0f} {3 * sw:.0f}"/>')
    for ship in t.ships:
        colour = CONTROL_COLOURS.get(ship.control, UNKNOWN_CONTROL_COLOUR)
        parts.append(f'<polyline points="{pts(ship.xy_m)}" fill="none" stroke="{colour}" '
                     f'stroke-width="{1.6 * sw:.1f}"><title>{_e(ship.name)}</title></polyline>')
        x, y = ship.xy_m[-1]
        if ship.radius_m is not None:
            parts.append(f'<circle cx="{y:.0f}" cy="{-x:.0f}" r="{ship.radius_m:.0f}" fill="{colour}" '
                         'fill-opacity=".5"/>')
        if ship.end == "collision":
            d = 4 * sw
            parts.append(f'<path d="M{y - d:.0f},{-x - d:.0f}L{y + d:.0f},{-x + d:.0f}M{y - d:.0f},{-x + d:.0f}'
                         f'L{y + d:.0f},{-x - d:.0f}" stroke="{THUMB_COLLISION_COLOUR}" '
                         f'stroke-width="{1.5 * sw:.1f}"/>')
        elif ship.end == "goal":
            parts.append(f'<circle cx="{y:.0f}" cy="{-x:.0f}" r="{3 * sw:.0f}" fill="{THUMB_GOAL_COLOUR}"/>')
    parts.append(_scale_bar(vb, sw))
    parts.append("</svg>")
    return "".join(parts)


def _ends_text(ends) -> str:
    return ", ".join(f"{end} ×{n}" if n > 1 else end for end, n in ends)


def _scenario_table(e: Entry) -> str:
    lines = per_scenario(e.public_result)
    if not lines:
        return ""
    head = ("Scenario", "Family", "Agents", "Score", "End", "Min clear. (L)", "Encounters", "COLREG")
    rows = "".join(
        f"<tr><td>{_e(s.scenario_id)}</td><td>{_e(s.family)}</td><td>{s.agents}</td><td>{fmt(s.score)}</td>"
        f"<td>{_e(_ends_text(s.ends))}</td><td>{fmt(s.min_clearance_L, 2)}</td><td>{s.encounters}</td>"
        f"<td>{fmt_percent(s.compliance)}</td></tr>" for s in lines)
    return (f'<details class="scenarios"><summary>Per scenario ({len(lines)} scenarios of '
            f'{_e(e.public_result.suite.name)})</summary><table class="per-scenario"><thead><tr>'
            + "".join(f'<th scope="col">{h}</th>' for h in head) + f"</tr></thead><tbody>{rows}</tbody></table>"
            "</details>")


def _replays(entries_: list[Entry]) -> list[tuple[Entry, object]]:
    """(entry, thumbnail) of every public thumbnail, in the board's order: the episodes the viewer can replay."""
    return [(e, t) for e in entries_ if e.public_result is not None for t in e.public_result.thumbnails]


def _cards_html(entries_: list[Entry], replays: list) -> str:
    index = {id(t): k for k, (_, t) in enumerate(replays)}
    cards = []
    for e in entries_:
        r = e.public_result
        if r is None:
            continue
        ends = {}
        for row in r.rows:
            ends.setdefault((row.scenario_id, row.seed), []).append(row.end)
        figs = []
        for t in r.thumbnails:
            caption = f"{t.scenario_id}: {', '.join(ends.get((t.scenario_id, t.seed), []))}"
            figs.append(f'<figure data-replay="{index[id(t)]}" title="replay this episode">{_thumb_svg(t)}'
                        f"<figcaption>{_e(caption)}</figcaption></figure>")
        thumbs = f'<div class="thumbs">{"".join(figs)}</div>' if figs else ""
        cards.append(f'<div class="card" data-policy="{_e(e.policy)}"><h3><a href="'
                     f'{_e(card_file_name(e.policy, e.version))}">{_e(e.policy)}</a> '
                     f'<small>v{_e(e.version)} on {_e(r.suite.name)}</small></h3>{thumbs}{_scenario_table(e)}</div>')
    return '<div class="cards">' + "".join(cards) + "</div>" if cards else "<p>No public results yet.</p>"


def _replay_data(replays: list) -> str:
    """The viewer's episodes as JSON (a data block: not executed, so the CSP is not involved); "<" escaped so that
    no text of a result can close the element."""
    episodes = []
    for e, t in replays:
        ships = []
        for ship in t.ships:
            ships.append({"name": ship.name, "control": ship.control,
                          "colour": CONTROL_COLOURS.get(ship.control, UNKNOWN_CONTROL_COLOUR),
                          "L": ship.length_m, "B": ship.beam_m, "r": ship.radius_m, "end": ship.end,
                          "psi": ship.heading_rad, "xy": [list(p) for p in ship.xy_m],
                          "t": list(ship.t_s) if ship.t_s is not None else None})
        vb, span = _view_box(t.extent_m)
        episodes.append({"label": f"{e.policy} v{e.version}: {t.scenario_id} seed {t.seed}",
                         "viewBox": [round(v, 1) for v in vb], "scale_m": scale_length_m(span),
                         "scale_label": scale_label(scale_length_m(span)), "ships": ships,
                         "routes": [[list(p) for p in r] for _, r in sorted(t.routes_m.items())],
                         "circles": [list(c) for c in t.circles_m], "polygons": [[list(p) for p in poly]
                                                                               for poly in t.polygons_m]})
    text = json.dumps({"episodes": episodes, "colours": {"land": LAND_COLOUR, "obstacle": OBSTACLE_COLOUR,
                                                         "route": ROUTE_COLOUR, "ink": INK_COLOUR}},
                      sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _viewer_html(replays: list) -> str:
    if not replays:
        return "<p>No trajectories to replay yet.</p>"
    options = "".join(f'<option value="{k}">{_e(e.policy)} v{_e(e.version)}: {_e(t.scenario_id)} seed {t.seed}'
                      "</option>" for k, (e, t) in enumerate(replays))
    return ('<div id="replay"><div class="controls"><select id="replay-episode" aria-label="episode">'
            f'{options}</select> <button type="button" id="replay-play">Play</button> '
            '<input type="range" id="replay-time" min="0" max="1000" step="1" value="0" aria-label="time"> '
            '<output id="replay-clock">0 s</output></div>'
            '<svg id="replay-view" xmlns="http://www.w3.org/2000/svg" width="560" height="560" role="img" '
            'aria-label="episode replay, north up"></svg>'
            '<p class="note" id="replay-note"></p></div>'
            f'<script type="application/json" id="replay-data">{_replay_data(replays)}</script>')


def render_html(loaded, entries_, suites) -> str:
    families = shown_families(entries_)
    replays = _replays(entries_)
    return "".join([
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">",
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        "<title>marinetraffic leaderboard</title><style>", page_asset("leaderboard.css"), "</style></head><body>",
        "<h1>marinetraffic leaderboard</h1>",
        f'<p class="lead">Policies for autonomous ship navigation, scored (score version '
        f'{_e(metrics.SCORE_VERSION)}, 0-100) on the public suite <code>{_e(suites.get("public") or "–")}</code> '
        f'and the held-out suite <code>{_e(suites.get("heldout") or "–")}</code>, whose seeds only the maintainers '
        "know. Mean over episodes with a 95 % bootstrap interval; Δ LOS-PID is the paired difference to LOS-PID "
        "on the same seeds. Click a column to sort, a policy for its description.</p>",
        _table_html(entries_) if entries_ else "<p>No results yet.</p>",
        f"<p><small>{_e(LEGEND)}</small></p>",
        "<h2>Public score per scenario family</h2>", _bar_chart(entries_, families),
        "<h2>Replay</h2><p class=\"lead\">An episode from the result files, north up, hulls to scale (with a dot to "
        "find small ones); click a trajectory below to load it.</p>", _viewer_html(replays),
        "<h2>Trajectories and scenarios</h2><p class=\"lead\">A few public scenarios per entry, north up: agent "
        "ships blue, autopilot ships orange, constant-velocity ships red; the planned route dashed; a green dot where "
        "a ship reached its destination, a red cross where it collided. Below them, the entry's result per public "
        "scenario (mean score over seeds, how its agent ships ended, the smallest hull clearance, COLREG "
        "compliance of its judged encounters).</p>",
        _cards_html(entries_, replays),
        "<footer>Generated by <code>marinetraffic leaderboard build</code> from "
        f"{len(loaded)} result file(s). Submit a policy: see leaderboard/README.md.</footer>",
        f"<script>{page_asset('leaderboard.js')}\n{page_asset('replay.js')}</script></body></html>\n"])
