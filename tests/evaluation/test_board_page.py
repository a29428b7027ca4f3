"""The leaderboard's columns, description pages, per-scenario tables and replay data, on synthetic results
(:mod:`synthetic_board`: hand-made score-v2 aggregates through the real validator and writer; thumbnails from the
real thumbnail code).  The page in a browser: test_browser.py."""

from __future__ import annotations

import html
import json
import re

import pytest
import synthetic_board
from synthetic_board import result_dict, write_board, write_result

from marinetraffic.evaluation import leaderboard, results
from marinetraffic.evaluation.leaderboard import SITUATIONS, build, build_files, card_file_name, per_scenario
from marinetraffic.viz import leaderboard_page, policy_cards


@pytest.fixture
def board(tmp_path):
    return write_board(tmp_path / "results")


def _entries(folder):
    made, suites = leaderboard.entries(leaderboard.load_results(folder)[0])
    return {e.policy: e for e in made}, suites


def test_columns_come_from_the_v2_aggregate_keys(board):
    by_name, suites = _entries(board)
    assert suites == {"public": "public-v2", "heldout": "heldout-v2"}
    sbmpc = by_name["sbmpc"]
    agg = json.loads((board / "sbmpc.public-v2.json").read_text())["aggregate"]
    c = sbmpc.public
    assert (c.clearance_median_L, c.clearance_p05_L) == (agg["clearance"]["median_L"], agg["clearance"]["p05_L"])
    assert (c.near_miss, c.collision, c.grounding) == (agg["near_miss_rate"], agg["collision_rate"],
                                                       agg["grounding_rate"])
    assert c.compliance == agg["colreg"]["compliance_rate"]
    assert c.safe_compliance == agg["colreg"]["safe_compliance_rate"]
    assert c.undecided == agg["colreg"]["undecided_rate"]
    assert c.by_situation == {s: agg["colreg"]["by_situation"][s]["compliance_rate"] for s in SITUATIONS}
    assert sbmpc.heldout.score[0] == pytest.approx(72.0) and sbmpc.heldout.delta is None
    assert by_name["dqn-static"].heldout is None
    readme = build_files(board)["README.md"]
    row = next(line for line in readme.splitlines() if "[sbmpc]" in line)
    # score, held-out beside it, Δ, success, clearance median and p5, near miss, collision, grounding, COLREG,
    # the five situations, safe COLREG, undecided
    assert row.endswith("| 80.0 [77.0, 83.0] | 72.0 [69.0, 75.0] | +30.0 [+30.0, +30.0] | 80 % | 3.20 | 1.20 | 5 % "
                        "| 10 % | 2 % | 80 % | 16 % | 32 % | 48 % | 64 % | 80 % | 85 % | 10 % |")
    assert "Min CPA" not in readme and "Min CPA" not in build_files(board)["index.html"]


def test_an_older_aggregate_shows_dashes_not_other_numbers(tmp_path):
    folder = tmp_path / "results"
    write_result(folder, result_dict("old", 0.5, score_v2=False))
    (entry,) = _entries(folder)[0].values()
    c = entry.public
    assert c.clearance_median_L is None and c.near_miss is None and c.safe_compliance is None
    assert set(c.by_situation.values()) == {None} and c.compliance == 0.5
    readme = build_files(folder)["README.md"]
    row = next(line for line in readme.splitlines() if "[old]" in line)
    assert row.endswith("| 50 % | – | – | – | 25 % | 6 % | 50 % | – | – | – | – | – | – | – |")


def test_held_out_results_without_rows_show_their_aggregate(board):
    """Results format 2: held-out results carry aggregates only, and a behaviour fingerprint."""
    loaded = leaderboard.load_results(board)[0]
    stripped = [(p, r.model_copy(update={"rows": [], "episodes": [], "thumbnails": [],
                                         "behaviour_fingerprint": "ab" * 32})
                 if r.suite.split == "heldout" else r) for p, r in loaded]
    made, _ = leaderboard.entries(stripped)
    sbmpc = next(e for e in made if e.policy == "sbmpc")
    assert sbmpc.heldout.score[0] == pytest.approx(72.0) and sbmpc.heldout.fingerprint == "ab" * 32
    assert per_scenario(sbmpc.heldout_result) == []
    readme = leaderboard.render_readme(stripped, made, _)
    assert "`abababababababab`" in readme  # the sources table shows the fingerprint
    page = leaderboard_page.render_html(stripped, made, _)
    assert "heldout-v2</summary>" not in page  # no per-scenario table of a held-out result


def test_per_scenario_lines_follow_the_rows(board):
    result = results.load_result(board / "los-pid.public-v2.json")
    lines = {s.scenario_id: s for s in per_scenario(result)}
    assert sorted(lines) == sorted(synthetic_board.SCENARIOS)
    rows = [r for r in result.row_dicts() if r["scenario_id"] == "crossing-give-way-v1"]
    crossing = lines["crossing-give-way-v1"]
    assert crossing.agents == 2 and crossing.score == pytest.approx(sum(r["score"] for r in rows) / 2)
    assert crossing.min_clearance_L == min(r["min_clearance_L"] for r in rows)
    assert crossing.ends == (("goal", 2),) and lines["static-line-1-v1"].ends == (("collision", 1),)
    # rows 1 and 2: (compliant, compliant) and (violation, compliant); not-judged encounters are counted, not judged
    assert crossing.encounters == 6 and crossing.compliance == pytest.approx(3 / 4)
    page = build_files(board)["index.html"]
    assert "<td>crossing-give-way-v1</td><td>colregs</td><td>2</td>" in page


def test_every_entry_links_to_a_description_page_that_exists(board, tmp_path):
    write_result(board, result_dict("my policy <x>", 0.3))
    out = tmp_path / "out"
    written = build(board, out, verify=False)
    assert {p.relative_to(out).as_posix() for p in written} == {
        "README.md", "index.html", *(card_file_name(n, "1") for n in
                                     ("sbmpc", "los-pid", "random", "dqn-static", "my policy <x>"))}
    page = (out / "index.html").read_text()
    links = re.findall(r'class="card-link" href="([^"]+)"', page)
    assert len(links) == 5 and all((out / html.unescape(h)).is_file() for h in links)
    readme_links = re.findall(r"\]\((cards/[^)]+)\)", (out / "README.md").read_text())
    assert sorted(readme_links) == sorted(links)
    assert card_file_name("my policy <x>", "1").startswith("cards/my-policy-x-")  # file-system safe
    los = (out / card_file_name("los-pid", "1")).read_text()
    assert "path-following baseline" in los and "marinetraffic.baselines.los_pid" in los  # its module docstring
    dqn = (out / card_file_name("dqn-static", "1")).read_text()
    assert "Model card" in dqn and "<th>hyper-parameter</th>" in dqn  # the checkpoint's model card as a table
    mine = (out / card_file_name("my policy <x>", "1")).read_text()
    assert "ships no description" in mine and "<x>" not in mine and "&lt;x&gt;" in mine
    (board / "random.public-v2.json").unlink()
    (board / "random.heldout-v2.json").unlink()
    build(board, out, verify=False)  # an entry that left the board leaves no description page behind
    assert sorted(p.name for p in (out / "cards").iterdir()) == sorted(
        card_file_name(n, "1").removeprefix("cards/") for n in ("sbmpc", "los-pid", "dqn-static", "my policy <x>"))
    for text in (los, dqn, mine):
        assert f'content="{leaderboard_page.CSP}"' in text and "<script" not in text
        assert not re.search(r"(src|href)=\"https?:", text)


def test_builds_are_byte_identical(board, tmp_path):
    first = build(board, tmp_path / "a", verify=False)
    second = build(board, tmp_path / "b", verify=False)
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in second]
    for path in first:  # nothing to fetch from elsewhere, in the page or the description pages
        text = path.read_text().replace('xmlns="http://www.w3.org/2000/svg"', "")
        assert not any(banned in text for banned in ("http://", "https://", "src=", "<link")), path.name


def test_replay_data_carries_the_time_stamps_and_cannot_close_its_element(tmp_path):
    data = result_dict("random", 0.2)
    data["thumbnails"][0]["ships"][1]["name"] = "</script><script>alert(1)</script>"
    folder = tmp_path / "results"
    write_result(folder, data)
    page = build_files(folder)["index.html"]
    assert "<script>alert" not in page
    block = re.search(r'<script type="application/json" id="replay-data">(.*?)</script>', page, re.S).group(1)
    (episode,) = json.loads(block)["episodes"]
    ships = {s["name"]: s for s in episode["ships"]}
    thumb = data["thumbnails"][0]["ships"]
    assert ships["</script><script>alert(1)</script>"]["t"] == thumb[1]["t_s"]
    assert ships["own"]["xy"] == [list(p) for p in thumb[0]["xy_m"]] and ships["own"]["L"] == thumb[0]["length_m"]
    assert episode["scale_m"] == leaderboard_page.scale_length_m(episode["viewBox"][2])


def test_scale_bars_are_round_lengths_of_about_a_quarter_of_the_view():
    assert leaderboard_page.scale_length_m(4000) == 1000
    assert leaderboard_page.scale_length_m(3000) == 500
    assert leaderboard_page.scale_length_m(9000) == 2000
    assert leaderboard_page.scale_length_m(250) == 50
    assert leaderboard_page.scale_label(2000) == "2 km" and leaderboard_page.scale_label(500) == "500 m"
    record = synthetic_board.crossing_record("crossing-give-way-v1", 0, 0.5)
    thumb = results.Thumbnail.model_validate(json.loads(json.dumps(results.thumbnail(record))))
    svg = leaderboard_page._thumb_svg(thumb)
    assert '<g class="scale">' in svg and re.search(r">\d+ (m|km)</text></g></svg>$", svg)


def test_markdown_is_escaped_and_keeps_tables_lists_and_headings():
    text = ("# Title <b>\n\nSome `code` and [a link](http://x.invalid).\n\n- one\n- two\n\n"
            "| a | b |\n|---|---|\n| 1 | 2 |\n")
    out = policy_cards.markdown_html(text)
    assert "<h2>Title &lt;b&gt;</h2>" in out and "<code>code</code>" in out
    assert "<ul><li>one</li><li>two</li></ul>" in out and "<td>1</td><td>2</td>" in out
    assert "href" not in out and "a link (http://x.invalid)" in out
