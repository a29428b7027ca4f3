"""marinetraffic.files.replace_marked_block: how scripts regenerate a block inside a hand-written page."""

import pytest

from marinetraffic.files import replace_marked_block


def test_only_the_block_changes(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("intro\n<!-- t:begin -->\nold\n<!-- t:end -->\noutro\n")
    replace_marked_block(page, "t", "\nnew | table\n")
    assert page.read_text() == "intro\n<!-- t:begin -->\nnew | table\n<!-- t:end -->\noutro\n"
    replace_marked_block(page, "t", "inline")
    assert page.read_text() == "intro\n<!-- t:begin -->inline<!-- t:end -->\noutro\n"


@pytest.mark.parametrize("text", ["no markers", "<!-- t:end --> x <!-- t:begin -->",
                                  "<!-- t:begin --><!-- t:end --><!-- t:begin --><!-- t:end -->"])
def test_a_page_without_exactly_one_ordered_pair_is_refused_and_kept(tmp_path, text):
    page = tmp_path / "page.md"
    page.write_text(text)
    with pytest.raises(ValueError, match="needs exactly one"):
        replace_marked_block(page, "t", "new")
    assert page.read_text() == text
