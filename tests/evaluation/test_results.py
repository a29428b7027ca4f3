"""Result files: the committed JSON schema is current, a valid result round-trips byte for byte, malformed or
inconsistent files are refused with the reason, writes are atomic, thumbnails are small and end where the ships
ended."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from marinetraffic.evaluation import results, runner
from marinetraffic.evaluation.leaderboard import leaderboard_folder
from marinetraffic.evaluation.record import EpisodeRecord
from marinetraffic.evaluation.results import ResultError, load_result, parse_result, save_result

MINI = """\
name: mini-v1
split: public
description: three short episodes
thumbnails: [dynamic-2-v1]
entries:
  - {scenario: static-line-1-v1, seeds: [0]}
  - {scenario: dynamic-2-v1, seeds: [0]}
  - {scenario: paper-static-v1, count: 1}
"""


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("results")
    (folder / "mini-v1.yaml").write_text(MINI)
    out = folder / "los-pid.mini-v1.json"
    result = runner.evaluate("los-pid", folder / "mini-v1.yaml", out=out, backend="serial")
    return result, out


def test_committed_schema_is_current():
    committed = (leaderboard_folder() / "result.schema.json").read_text(encoding="utf-8")
    assert committed == results.json_schema_text(), "run `marinetraffic leaderboard schema`"
    schema = json.loads(committed)
    assert {"suite", "policy", "rows", "aggregate", "scenarios", "episodes", "score_version",
            "package_version"} <= set(schema["required"])


def test_a_result_round_trips_byte_for_byte(made):
    result, out = made
    text = out.read_text(encoding="utf-8")
    again = parse_result(text)
    assert results.dumps(again) == text
    assert again.policy.name == "los-pid" and again.policy.privileged is True
    assert again.scenarios["static-line-1-v1"].content_hash == again.row_dicts()[0]["scenario_hash"]
    assert oct(out.stat().st_mode & 0o777) != oct(0o600)  # readable by others, unlike the temporary file


def test_the_result_validates_against_the_exported_schema(made):
    jsonschema = pytest.importorskip("jsonschema")
    _, out = made
    jsonschema.validate(json.loads(out.read_text()), results.json_schema())


def _mutated(out, change):
    data = json.loads(out.read_text())
    change(data)
    return json.dumps(data)


@pytest.mark.parametrize("change, reason", [
    (lambda d: d.pop("rows"), "rows: Field required"),
    (lambda d: d.update(surprise=1), "surprise: Extra inputs are not permitted"),
    (lambda d: d["rows"][0].update(score=101.0), "rows[0].score"),
    (lambda d: d["rows"][0].update(success="maybe"), "rows[0].success"),
    (lambda d: d["rows"].pop(), "no rows for 1 episode(s): paper-static-v1@1000000"),
    (lambda d: d["rows"].append(dict(d["rows"][0])), "appears twice"),
    (lambda d: d["rows"][0].update(family="imazu"), "family 'imazu' but scenario static-line-1-v1"),
    (lambda d: d["rows"][0].update(scenario_hash="0" * 64), "scenario_hash differs"),
    (lambda d: d["rows"][0].update(seed=7), "is not one of the episodes"),
    (lambda d: d["suite"].update(split="heldout"), "salt_sha256 is required"),
    (lambda d: d["policy"].update(privileged="no"), "policy.privileged"),
    (lambda d: d["scenarios"].pop("dynamic-2-v1"), "missing from scenarios"),
    (lambda d: d["suite"].update(content_hash="abc"), "suite.content_hash"),
    (lambda d: d.update(git_commit="not-a-commit"), "git_commit"),
    (lambda d: d.update(format_version=2), "result format version 2"),
    (lambda d: d.update(format="something-else"), "not a marinetraffic result"),
])
def test_malformed_results_are_refused_with_the_reason(made, change, reason):
    _, out = made
    with pytest.raises(ResultError) as info:
        parse_result(_mutated(out, change), "bad.json")
    assert reason in str(info.value) and str(info.value).startswith("bad.json")


def test_not_json_and_nan_are_refused(made, tmp_path):
    _, out = made
    text = out.read_text()
    with pytest.raises(ResultError, match=r"bad.json:\d+:\d+: invalid JSON"):
        parse_result(text[: len(text) // 2], "bad.json")
    nan = text.replace('"score": ', '"score": NaN, "x": ', 1)
    with pytest.raises(ResultError, match="NaN is not valid JSON"):
        parse_result(nan, "bad.json")
    with pytest.raises(ResultError, match="expected a JSON object"):
        parse_result("[1, 2]", "bad.json")
    with pytest.raises(ResultError, match="cannot read"):
        load_result(tmp_path / "missing.json")


def test_a_failed_write_leaves_the_old_file(made, tmp_path, monkeypatch):
    result, out = made
    target = tmp_path / "r.json"
    target.write_text("old content")

    def broken_fsync(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="No space"):
        save_result(result, target)
    assert target.read_text() == "old content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]  # no temporary file left behind
    monkeypatch.undo()
    save_result(result, target)
    assert target.read_text() == out.read_text()


def test_thumbnails_are_small_and_end_where_the_ships_ended(made):
    result, out = made
    records = runner.default_records_dir(out)
    (thumb,) = result.thumbnails
    record = EpisodeRecord.load(runner.record_path(records, thumb.scenario_id, thumb.seed))
    assert thumb.scenario_id == "dynamic-2-v1"
    for i, ship in enumerate(thumb.ships):
        assert ship.name == record.names[i]
        assert 2 <= len(ship.xy_m) <= results.THUMBNAIL_POINTS
        last = np.flatnonzero(record.active[:, i])[-1]
        np.testing.assert_allclose(ship.xy_m[-1], record.position_m[last, i], atol=0.05)
        np.testing.assert_allclose(ship.xy_m[0], record.position_m[0, i], atol=0.05)
        # one time stamp per sample, for the page's replay: from the start to the ship's last active sample
        assert len(ship.t_s) == len(ship.xy_m)
        assert ship.t_s[0] == pytest.approx(record.t_s[0], abs=0.05)
        assert ship.t_s[-1] == pytest.approx(record.t_s[last], abs=0.05)
        assert all(b > a for a, b in zip(ship.t_s, ship.t_s[1:]))
    own = next(s for s in thumb.ships if s.control == "agent")
    assert own.end == record.ending("own")["end"]
    x0, x1, y0, y1 = thumb.extent_m
    pts = np.array([p for s in thumb.ships for p in s.xy_m])
    assert x0 <= pts[:, 0].min() and pts[:, 0].max() <= x1 and y0 <= pts[:, 1].min() and pts[:, 1].max() <= y1
    assert len(out.read_bytes()) < 200_000


def test_thumbnail_time_stamps_must_match_the_samples(made):
    result, _ = made
    data = result.model_dump(mode="json")
    ship = data["thumbnails"][0]["ships"][0]
    ship["t_s"] = ship["t_s"][:-1]
    with pytest.raises(results.ResultError, match=r"thumbnails\[0\]\.ships\[0\].*t_s has"):
        results.parse_result(json.dumps(data), "x.json")
    ship["t_s"] = list(reversed(ship["t_s"] + [0.0]))
    with pytest.raises(results.ResultError, match="back in time"):
        results.parse_result(json.dumps(data), "x.json")
    del ship["t_s"]  # results written before the time stamps were kept still load
    assert results.parse_result(json.dumps(data), "x.json").thumbnails[0].ships[0].t_s is None
