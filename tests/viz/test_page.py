"""The leaderboard page's template files and the one colour module (marinetraffic.viz.leaderboard_page, .colours)."""

from __future__ import annotations

import re

from marinetraffic.viz import colours, leaderboard_page, scenario_chart


def test_the_page_inlines_its_template_files(tmp_path):
    from marinetraffic.evaluation import leaderboard

    css, js = leaderboard_page.page_asset("leaderboard.css"), leaderboard_page.page_asset("leaderboard.js")
    assert "thead th" in css and "addEventListener" in js
    page = leaderboard.build_files(tmp_path)["index.html"]  # no results: the page still carries its style and script
    replay = leaderboard_page.page_asset("replay.js")
    assert f"<style>{css}</style>" in page and f"<script>{js}\n{replay}</script>" in page


def test_ships_have_one_colour_everywhere():
    assert scenario_chart.COLOURS is colours.CONTROL_COLOURS
    hex_colour = re.compile(r"^#[0-9a-f]{6}$")
    palettes = [*colours.CONTROL_COLOURS.values(), *colours.COMPARE_COLOURS, *colours.SERIES_COLOURS,
                *colours.END_COLOURS.values()]
    assert all(hex_colour.match(c) for c in palettes)


def test_cr_colour_runs_green_to_red_and_clips():
    assert colours.cr_colour(0.0) == (0.0, 0.6, 0.1)
    assert colours.cr_colour(1.0) == (0.85, 0.0, 0.1)
    assert colours.cr_colour(-3.0) == colours.cr_colour(0.0) and colours.cr_colour(7.0) == colours.cr_colour(1.0)
