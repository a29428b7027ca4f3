"""Every colour marinetraffic draws with: scenario charts, episode frames, the paper's figures, manoeuvre plots and
the leaderboard page.  One module, so that a ship of one kind has one colour wherever it is drawn.

Colours are hex strings (matplotlib and SVG both read them), except :func:`cr_colour`, which returns an RGB tuple.
The leaderboard's CSS keeps its own greys for text and rules (``viz/page/leaderboard.css``); its thumbnail water is
:data:`WATER_COLOUR`.
"""

from __future__ import annotations

from ..scenario import compiled as _c

# ---- ships, by how they are controlled ------------------------------------------------------------------------------

CONTROL_COLOURS = {
    _c.CONTROL_AGENT: "#1f5fbf",
    _c.CONTROL_AUTOPILOT: "#e07b00",
    _c.CONTROL_CONSTANT: "#c0262d",
    _c.CONTROL_REPLAY: "#7b3fa0",
}
"""Ship colour by control (agent blue, autopilot orange, constant-velocity red, replay purple)."""
AGENT_COLOURS = ("#1f5fbf", "#2a9d4b", "#d62f9c", "#17a2b8", "#8c564b", "#b5a600", "#3b3b98", "#5f6f7f")
"""Agent ships of a multi-agent scene, one each (cycled): blues, greens and pinks that stay clear of the autopilot
orange, constant red and replay purple, so that one agent's wake can be told from another's."""


def ship_colours(controls) -> list[str]:
    """One colour per ship, in order: by control kind, except that several agent ships take one
    :data:`AGENT_COLOURS` entry each (a single agent keeps the agent blue)."""
    agents = sum(1 for control in controls if control == _c.CONTROL_AGENT)
    out, k = [], 0
    for control in controls:
        if control == _c.CONTROL_AGENT and agents > 1:
            out.append(AGENT_COLOURS[k % len(AGENT_COLOURS)])
            k += 1
        else:
            out.append(CONTROL_COLOURS.get(control, UNKNOWN_CONTROL_COLOUR))
    return out
UNKNOWN_CONTROL_COLOUR = "#5f6f7f"
"""A ship whose control has no colour of its own (the leaderboard thumbnails)."""
OTHER_SHIP_COLOUR = CONTROL_COLOURS[_c.CONTROL_CONSTANT]
"""Other ships in the paper figures when their control has no colour."""

# ---- the chart ------------------------------------------------------------------------------------------------------

WATER_COLOUR = "#eef5fb"
LAND_COLOUR = "#d9c9a3"
LAND_EDGE_COLOUR = "#8c7a4f"
OBSTACLE_COLOUR = "#6d6d6d"
BOUNDARY_COLOUR = "#34495e"
CURRENT_COLOUR = "#0b7a75"
WIND_COLOUR = "#7d3c98"
WAVE_COLOUR = "#1f5fa8"
ROUTE_LEGEND_COLOUR = "#555555"
"""The route entry of a chart legend (routes themselves take their ship's colour)."""
NOTE_COLOUR = "#444444"
"""Small annotations (the episode chart's time-mark note) and endings without a colour of their own."""

# ---- the paper's figures --------------------------------------------------------------------------------------------

AGENT_TRACK_COLOUR = CONTROL_COLOURS[_c.CONTROL_AGENT]
"""The main policy's trajectory."""
COMPARE_COLOURS = ("#8e44ad", "#d4a017", "#17becf", "#8c564b")
"""The comparison policies' faint tracks, in turn."""
END_COLOURS = {"goal": "#2a9d3f", "collision": "#d62728", "wandering": NOTE_COLOUR, "time_limit": NOTE_COLOUR}
"""The marker at the end of a track in the paper's figures, by ending."""

# ---- the leaderboard page -------------------------------------------------------------------------------------------

SERIES_COLOURS = ("#1f5fbf", "#e07b00", "#2a9d4b", "#c0262d", "#7b3fa0", "#8c564b", "#d62f9c", "#5f6f7f", "#b5a600",
                  "#17a2b8")
"""One per leaderboard entry in the per-family bar chart, in rank order (cycled)."""
INK_COLOUR = "#1d2733"
"""The page's text colour (its style sheet's ``color``), also the bar chart's interval whiskers."""
GRID_COLOUR = "#dde3ea"
"""The page's rules (table borders in the style sheet) and the bar chart's grid lines."""
THUMB_GOAL_COLOUR = "#2a9d4b"
THUMB_COLLISION_COLOUR = "#c0262d"
"""The thumbnails' goal dot and collision cross (a shade off :data:`END_COLOURS`; kept so the page stays the same)."""

# ---- manoeuvre plots -------------------------------------------------------------------------------------------------

MANOEUVRE_TRACK_COLOUR = "#1f4e79"
MANOEUVRE_MARK_COLOUR = "#c0392b"
MANOEUVRE_HULL_COLOUR = "#5d6d7e"


# ---- collision risk -------------------------------------------------------------------------------------------------

def cr_colour(cr: float) -> tuple[float, float, float]:
    """Green at CR 0 through yellow to red at CR 1 (RGB in [0, 1]); CR outside [0, 1] is clipped."""
    cr = min(max(float(cr), 0.0), 1.0)
    if cr < 0.5:
        return (2.0 * cr * 0.85, 0.6, 0.1)
    return (0.85, 0.6 * (2.0 - 2.0 * cr), 0.1)
