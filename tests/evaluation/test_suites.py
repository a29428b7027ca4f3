"""The held-out suite heldout-v2: the public suite's composition, every fixed scenario as salted variants and every
random one on salted seeds; ``variants`` only where it means something; heldout-v1 is gone; public-v1 keeps its
hash (its committed results stay valid)."""

from __future__ import annotations

import textwrap

import pytest

from marinetraffic import scenario
from marinetraffic.evaluation import leaderboard
from marinetraffic.evaluation.suites import SuiteError, load_suite, suite_ids

PUBLIC_V1_HASH = "5d8af77d1e9b7563c5fe19187f48ba717db11e1af48522b417d047fd633bfbe7"
"""The hash every committed public-v1 result records: adding the ``variants`` key must not move it."""


def test_heldout_v2_has_the_public_composition_on_salted_episodes():
    public, heldout = load_suite("public-v2"), load_suite("heldout-v2")
    assert heldout.split == "heldout" and heldout.thumbnails == ()
    assert public.episode_counts() == heldout.episode_counts()
    families = {s.id: s.family for s in scenario.library()}
    assert {families[i] for i in heldout.scenario_ids} == {"paper", "colregs", "imazu", "multi", "weather",
                                                            "training"}
    for entry in heldout.entries:
        random = scenario.load(entry.scenario_id).is_random
        assert (entry.count is not None) == random and (entry.variants is not None) == (not random)
    episodes = heldout.episodes("made-up-salt")
    public_seeds = {e.seed for e in public.episodes()}
    assert len(episodes) == 121 and not {e.seed for e in episodes} & public_seeds
    assert {e.scenario_id for e in episodes if e.variant} == {e.scenario_id for e in heldout.entries
                                                              if e.variants is not None}


def test_public_v1_keeps_its_hash():
    assert load_suite("public-v1").content_hash == PUBLIC_V1_HASH


def test_heldout_v1_is_retired():
    assert "heldout-v1" not in suite_ids()
    with pytest.raises(SuiteError, match="no suite 'heldout-v1'"):
        load_suite("heldout-v1")
    assert not list((leaderboard.leaderboard_folder() / "results").glob("*.heldout-v1.json"))


@pytest.mark.parametrize("body, where, message", [
    ("split: public\nentries:\n  - {scenario: head-on-v1, variants: 2}\n", ":5:",
     "salted variants are for held-out suites"),
    ("split: heldout\nentries:\n  - {scenario: paper-static-v1, variants: 2}\n", ":5:", "is random: give 'count: N'"),
    ("split: heldout\nentries:\n  - {scenario: head-on-v1, count: 2}\n", ":5:", "or use 'variants: N'"),
    ("split: heldout\nentries:\n  - {scenario: head-on-v1, variants: 0}\n", ":5:", "greater than or equal to 1"),
    ("split: heldout\nentries:\n  - {scenario: head-on-v1, variants: 2, count: 2}\n", ":5:",
     "give one of 'seeds: [...]', 'count: N' or 'variants: N'"),
    ("split: heldout\nthumbnails: [head-on-v1]\nentries:\n  - {scenario: head-on-v1, variants: 1}\n", ":4:",
     "shows no thumbnails"),
])
def test_variant_entries_are_checked(tmp_path, body, where, message):
    path = tmp_path / "bad-v1.yaml"
    path.write_text("name: bad-v1\ndescription: x\n" + textwrap.dedent(body))
    with pytest.raises(SuiteError) as info:
        load_suite(path)
    text = str(info.value)
    assert "bad-v1.yaml" + where in text and message in text, text
