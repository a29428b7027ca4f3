"""The docs site's generated reference pages (docs/build_site.py) come from the code: scenario pages, envs, CLI."""

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def site():
    spec = importlib.util.spec_from_file_location("docs_build_site", ROOT / "docs" / "build_site.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_scenario_pages_show_picture_ships_and_situations(site, tmp_path):
    from marinetraffic.scenario import load

    site.scenario_pages(tmp_path, ["imazu-14-v1", "paper-static-v1"])
    page = (tmp_path / "scenarios" / "imazu-14-v1.md").read_text()
    assert (tmp_path / "scenarios" / "imazu-14-v1.png").stat().st_size > 10_000
    assert "![imazu-14-v1](imazu-14-v1.png)" in page
    ships = load("imazu-14-v1").sample(0).vessels
    ship_rows = [line for line in page.splitlines() if re.match(r"^\| (own|target\d) \| kcs \|", line)]
    assert len(ship_rows) == len(ships) == 4
    # the Imazu reference labels case 14 as three starboard crossings (own ship gives way: Rule 15)
    situation_rows = [line for line in page.splitlines() if line.startswith("| own | target")]
    assert len(situation_rows) == 3 and all(line.endswith("| 15 |") for line in situation_rows)
    static = (tmp_path / "scenarios" / "paper-static-v1.md").read_text()
    assert "random: a new draw per seed" in static and "rules of the road do not apply" in static
    index = (tmp_path / "scenarios" / "index.md").read_text()
    assert "[imazu-14-v1](imazu-14-v1.md)" in index and "[paper-static-v1](paper-static-v1.md)" in index


def test_env_page_lists_every_registered_id(site, tmp_path):
    import gymnasium

    site.env_page(tmp_path)
    page = (tmp_path / "envs.md").read_text()
    ids = [k for k in gymnasium.envs.registration.registry if k.startswith("marinetraffic/")]
    assert ids and all(f"`{i}`" in page for i in ids)
    assert "Discrete(5)" in page and "\n  " not in page.split("## Observations")[0]  # one line per table row


def test_version_history_lists_every_version_with_its_own_note(site, tmp_path):
    from marinetraffic.scenario import library

    site.env_page(tmp_path)
    history = (tmp_path / "envs.md").read_text().split("## Version history")[1]
    groups = site.versions_by_name(library())
    several = {name: g for name, g in groups.items() if len(g) > 1}
    assert "overtaking" in several  # overtaking-v1 and -v2 at least
    for group in several.values():
        for s in group:
            assert f"[{s.id}](scenarios/{s.id}.md)" in history
    row = next(line for line in history.splitlines() if line.startswith("| [overtaking-v2]"))
    assert "(0.2, issue 12)" in row and "kcs-mmg-standard" in row  # the note from the file's own header
    note = tmp_path / "x-v2.yaml"
    note.write_text("# about\n#\n# v2 (0.3, issue 99): the target | is faster.\n#   More.\n#\n# Not the note.\n"
                    "format_version: 2\n")
    assert site.version_note(note) == "(0.3, issue 99) the target | is faster. More."
    site.scenario_pages(tmp_path, ["overtaking-v1"])
    assert "| **overtaking-v1** | first version |" in (tmp_path / "scenarios" / "overtaking-v1.md").read_text()


def test_cli_page_has_every_subcommand(site, tmp_path):
    from marinetraffic.cli import build_parser

    site.cli_page(tmp_path)
    page = (tmp_path / "cli.md").read_text()
    commands = [a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction"][0].choices
    assert all(f"`marinetraffic {name}`" in page for name in commands)
    assert "`marinetraffic scenario validate`" in page


def test_changelog_links_point_into_the_site(site, tmp_path):
    site.changelog_page(tmp_path)
    text = (tmp_path / "changelog.md").read_text()
    assert "](docs/" not in text
