"""Every picture of the README and the docs is made by one entry of docs/figures.py, and is shown somewhere."""

import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
IMAGE_LINK = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")


def _figures():
    spec = importlib.util.spec_from_file_location("docs_figures", ROOT / "docs" / "figures.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def _shown_images() -> dict[str, list[str]]:
    """docs/images file name -> the pages that show it (README.md and docs/*.md)."""
    shown: dict[str, list[str]] = {}
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in IMAGE_LINK.findall(page.read_text(encoding="utf-8")):
            path = (page.parent / target).resolve()
            if path.parent == (ROOT / "docs" / "images"):
                shown.setdefault(path.name, []).append(page.name)
    return shown


def test_every_committed_picture_has_a_maker_and_a_page():
    figures = _figures().by_name()
    committed = {p.name for p in (ROOT / "docs" / "images").iterdir() if p.is_file()}
    shown = _shown_images()
    assert committed - set(figures) == set(), "pictures no entry of docs/figures.py makes"
    assert committed - set(shown) == set(), "pictures no page shows"


def test_every_shown_picture_exists_and_every_maker_is_used():
    figures = _figures().by_name()
    shown = _shown_images()
    missing = {name: pages for name, pages in shown.items() if not (ROOT / "docs" / "images" / name).is_file()}
    assert missing == {}
    assert set(figures) - set(shown) == set(), "entries of docs/figures.py whose picture no page shows"


def test_figures_cli_refuses_an_unknown_name_with_a_suggestion(capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        _figures().main(["turning_kc.png"])
    assert exc.value.code == 2
    assert "did you mean turning_kcs.png" in capsys.readouterr().err
