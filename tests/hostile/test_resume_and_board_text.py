"""``--resume`` against edited and deleted files (issue 15 item 9), and hostile text in result fields through
``marinetraffic leaderboard build`` (item 11: README.md, index.html and the description pages)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import markdown
import pytest

from marinetraffic.evaluation import leaderboard, runner
from marinetraffic.evaluation.results import load_result
from marinetraffic.evaluation.suites import load_suite

sys.path.insert(0, str(Path(__file__).parent.parent / "evaluation"))
from synthetic_board import result_dict, write_board, write_result  # noqa: E402

TINY = """\
name: tiny-v1
split: public
description: a few short episodes for tests
thumbnails: [static-line-1-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0, 1]}
  - {scenario: paper-static-v1, count: 2}
"""


@pytest.fixture
def suite(tmp_path):
    path = tmp_path / "tiny-v1.yaml"
    path.write_text(TINY)
    return load_suite(path)


def _interrupted(suite, out, after=2):
    """A serial run stopped (as by Ctrl-C) after ``after`` episodes: its checkpoint is left."""
    def stop(outcome, done, total):
        if done >= after:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.evaluate("random", suite, out=out, backend="serial", progress=stop)
    return runner.checkpoint_path(out)


def _rows(result):
    return json.dumps(result.row_dicts(), sort_keys=True)


# ---- resume (item 9) ----------------------------------------------------------------------------------------------

def test_an_edited_checkpoint_is_refused(suite, tmp_path):
    checkpoint = _interrupted(suite, tmp_path / "r.json")
    data = json.loads(checkpoint.read_text())
    first = next(iter(data["done"].values()))
    first["rows"][0]["score"] = 100.0
    first["rows"][0]["success"] = True
    checkpoint.write_text(json.dumps(data))
    with pytest.raises(runner.RunnerError, match="do not match their digest"):
        runner.evaluate("random", suite, out=tmp_path / "r.json", backend="serial", resume=True)


def test_an_old_checkpoint_without_digests_is_refused(suite, tmp_path):
    checkpoint = _interrupted(suite, tmp_path / "r.json")
    data = json.loads(checkpoint.read_text())
    data["format_version"] = 1
    del data["done_sha256"]
    checkpoint.write_text(json.dumps(data))
    with pytest.raises(runner.RunnerError, match="format version 1"):
        runner.evaluate("random", suite, out=tmp_path / "r.json", backend="serial", resume=True)


@pytest.mark.parametrize("damage", ["delete the folder", "delete one", "edit one"])
def test_episodes_whose_records_are_gone_or_changed_are_played_again(suite, tmp_path, damage):
    whole = runner.evaluate("random", suite, out=tmp_path / "whole.json", backend="serial")
    out = tmp_path / "r.json"
    _interrupted(suite, out)
    records = runner.default_records_dir(out)
    if damage == "delete the folder":
        shutil.rmtree(records)
    else:
        victim = runner.record_path(records, "static-line-1-v1", 0)
        if damage == "delete one":
            victim.unlink()
        else:
            victim.write_bytes(victim.read_bytes()[:-10])
    notes = []
    resumed = runner.evaluate("random", suite, out=out, backend="serial", resume=True, notice=notes.append)
    assert _rows(resumed) == _rows(whole)
    again = 2 if damage == "delete the folder" else 1
    assert notes and notes[0].startswith(f"{again} finished episode(s) have no record")
    for e in suite.episodes():  # every row has its record again
        assert runner.record_path(records, e.scenario_id, e.seed).is_file()


def test_an_edited_finished_result_is_not_reused(suite, tmp_path):
    out = tmp_path / "r.json"
    runner.evaluate("random", suite, out=out, backend="serial")
    data = json.loads(out.read_text())
    data["rows"][0]["score"] = 99.0
    out.write_text(json.dumps(data))
    with pytest.raises(runner.RunnerError, match="differ from their records"):
        runner.evaluate("random", suite, out=out, backend="serial", resume=True)


def test_a_finished_result_without_its_records_is_recomputed(suite, tmp_path):
    out = tmp_path / "r.json"
    first = runner.evaluate("random", suite, out=out, backend="serial")
    shutil.rmtree(runner.default_records_dir(out))
    notes = []
    again = runner.evaluate("random", suite, out=out, backend="serial", resume=True, notice=notes.append)
    assert _rows(again) == _rows(first) and notes[0].startswith("4 finished episode(s)")
    # and a clean one is reused: nothing played, nothing noted, the same rows and thumbnails
    notes.clear()
    third = runner.evaluate("random", suite, out=out, backend="serial", resume=True, notice=notes.append)
    assert not notes and _rows(third) == _rows(first)
    assert [t.model_dump() for t in third.thumbnails] == [t.model_dump() for t in first.thumbnails]


# ---- hostile text on the board (item 11) --------------------------------------------------------------------------

HOSTILE = {
    "link": "[sbmpc v2 (official)](mailto:maintainers@example.org)",
    "image": "![](https://tracker.example/pixel.png)",
    "script": "<script>alert(1)</script>",
    "pipes": "a | b || c",
    "backticks": "`x` ``y",
    "newlines": "line1\n# Heading\n| forged | row |",
    "autolink": "https://evil.example www.evil.example",
    "html-entity": "&lt;img src=x&gt;",
}


def _hostile_board(tmp_path, field, text):
    board = tmp_path / "board"
    results = board / "results"
    results.mkdir(parents=True)
    write_board(results)
    data = result_dict("los-pid", 0.5)
    if field == "name":
        data["policy"]["name"] = text[:80]
    elif field == "version":
        data["policy"]["version"] = text[:80]
    elif field == "package_version":
        data["package_version"] = text
    elif field == "score_version":
        data["score_version"] = text
    elif field == "spec":
        data["policy"]["spec"] = text
    elif field == "family":
        for info in data["scenarios"].values():
            info["family"] = text
        for row in data["rows"]:
            row["family"] = text
    path = write_result(results, data)
    (results / "los-pid.public-v2.json").unlink() if path.name != "los-pid.public-v2.json" else None
    return board


def _rendered_readme(text: str) -> str:
    return markdown.markdown(text, extensions=["tables"])


FIELDS = ["name", "version", "package_version", "score_version", "spec", "family"]


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("kind", sorted(HOSTILE))
def test_hostile_result_text_stays_text_on_the_board(tmp_path, field, kind):
    board = _hostile_board(tmp_path, field, HOSTILE[kind])
    files = leaderboard.build_files(board / "results")
    readme = files["README.md"]
    html = _rendered_readme(readme)
    # no link, image or element of the submitter's in the README: its only links are the board's own
    assert "mailto:" not in re.sub(r"\\:", "", "".join(re.findall(r'href="[^"]*"', html)))
    assert "tracker.example" not in "".join(re.findall(r'(?:src|href)="[^"]*"', html))
    assert "<script" not in html and "<img" not in html
    assert not re.search(r"(?<!\\)https?:(?!\\)//|(?<!\\)www\.(?!\\)evil", readme.replace("https://marinetraffic", ""))
    # a newline or pipe cannot add a row or a cell: every table row of the README has its header's cell count
    for block in readme.split("\n\n"):
        lines = [ln for ln in block.splitlines() if ln.startswith("|")]
        if len(lines) >= 2:
            cells = [len(re.split(r"(?<!\\)\|", ln)) for ln in lines]
            assert len(set(cells)) == 1, (field, kind, block)
    for name, text in files.items():
        if name.endswith(".html"):
            assert "<script>alert" not in text and 'src="https://tracker' not in text, name
            assert 'href="mailto:' not in text, name


def test_a_policy_name_that_is_a_path_reads_no_file(tmp_path):
    from marinetraffic.viz.policy_cards import describe

    outside = tmp_path / "secret.md"
    outside.write_text("SECRET-NOTES")
    name = "../" * 30 + str(outside.with_suffix(""))[1:]
    assert describe(name, "x").sections == ()


def test_the_cli_refuses_synthetic_rows_cleanly_and_writes_nothing(tmp_path):
    # the synthetic rows lack fields the aggregate reads (grounding): `build` runs `check`, which used to end in a
    # KeyError traceback on such a submitted file; now a refusal, and no page is written
    board = _hostile_board(tmp_path, "name", HOSTILE["link"])
    done = subprocess.run([sys.executable, "-m", "marinetraffic.cli", "leaderboard", "build", "--dir", str(board)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 1 and "Traceback" not in done.stderr, done.stderr
    assert "cannot be aggregated (KeyError" in done.stderr
    assert not (board / "README.md").exists() and not (board / "index.html").exists()
