"""Result files: the committed JSON schema is current, a valid result round-trips byte for byte, malformed or
inconsistent files are refused with the reason, writes are atomic, thumbnails are small and end where the ships
ended."""

from __future__ import annotations

import json
import math
import os
import re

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
    assert {"suite", "policy", "aggregate", "scenarios", "score_version", "package_version",
            "behaviour_fingerprint"} <= set(schema["required"])
    assert not {"rows", "episodes"} & set(schema["required"])  # held-out results carry neither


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
    (lambda d: d.pop("rows"), "a public result lists its episodes and rows"),
    (lambda d: d.pop("episodes"), "a public result lists its episodes and rows"),
    (lambda d: d.pop("behaviour_fingerprint"), "behaviour_fingerprint: Field required"),
    (lambda d: d.update(behaviour_fingerprint="b785cc"), "behaviour_fingerprint"),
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
    (lambda d: d.update(format_version=3), "result format version 3"),
    (lambda d: d.update(format_version=1), "result format version 1 (no behaviour fingerprint; held-out results "
                                           "published their seeds); this marinetraffic reads version 2: re-evaluate"),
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


# ---- format 2: the behaviour fingerprint; held-out results carry aggregates only -------------------------------

HELDOUT_MINI = """\
name: mini-held-v1
split: heldout
description: two salted variants and one salted random episode
entries:
  - {scenario: static-line-1-v1, variants: 2}
  - {scenario: paper-static-v1, count: 1}
"""
TEST_SALT = "not-the-real-salt-just-for-tests"


@pytest.fixture(scope="module")
def heldout_made(tmp_path_factory):
    folder = tmp_path_factory.mktemp("heldout")
    (folder / "mini-held-v1.yaml").write_text(HELDOUT_MINI)
    out = folder / "out" / "los-pid.mini-held-v1.json"
    result = runner.evaluate("los-pid", folder / "mini-held-v1.yaml", out=out, backend="serial", salt=TEST_SALT)
    return result, out, folder


def test_every_result_records_the_fingerprint_of_the_running_code(made, heldout_made):
    from marinetraffic.evaluation import golden

    stored = json.loads((leaderboard_folder().parent / "tests" / "golden" / "rollouts.json").read_text())
    assert made[0].behaviour_fingerprint == heldout_made[0].behaviour_fingerprint == stored["fingerprint"]
    assert golden.behaviour_fingerprint() == stored["fingerprint"]


def test_a_heldout_result_carries_aggregates_only(heldout_made):
    from marinetraffic.evaluation.suites import load_suite, salt_digest

    result, out, folder = heldout_made
    text = out.read_text(encoding="utf-8")
    assert result.rows is None and result.episodes is None and result.thumbnails == []
    data = json.loads(text)
    assert "rows" not in data or data["rows"] is None
    assert data["aggregate"]["counts"] == {"rows": 3, "episodes": 3, "scenarios": 2, "families": 2}
    assert result.episode_count == 3 and data["suite"]["salt_sha256"] == salt_digest(TEST_SALT)
    seeds = [e.seed for e in load_suite(folder / "mini-held-v1.yaml").episodes(TEST_SALT)]
    assert all(str(seed) not in text for seed in seeds) and TEST_SALT not in text
    # nothing else was written: no records, no checkpoint, next to the output or anywhere in its folder
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]
    assert parse_result(text).aggregate == result.aggregate


@pytest.mark.parametrize("change, reason", [
    (lambda d: d.update(rows=[{"agent": "own", "scenario_id": "static-line-1-v1", "family": "paper", "seed": 1,
                               "end": "goal", "success": True, "collision": False, "score": 90.0}]),
     "a held-out result carries aggregates only: remove rows"),
    (lambda d: d.update(episodes=[{"scenario_id": "static-line-1-v1", "seed": 1}]), "remove episodes"),
    (lambda d: d["suite"].update(salt_sha256=None), "salt_sha256 is required"),
])
def test_a_heldout_result_that_publishes_episodes_is_refused(heldout_made, change, reason):
    _, out, _ = heldout_made
    with pytest.raises(ResultError, match=re.escape(reason)):
        parse_result(_mutated(out, change), "bad.json")


def test_heldout_records_go_only_outside_the_checkout(heldout_made, tmp_path):
    _, _, folder = heldout_made
    suite = folder / "mini-held-v1.yaml"
    inside = leaderboard_folder() / "results" / "secret.records"
    with pytest.raises(runner.RunnerError, match="outside the source checkout"):
        runner.evaluate("los-pid", suite, out=tmp_path / "a.json", backend="serial", salt=TEST_SALT,
                        records_dir=inside)
    assert not inside.exists()
    with pytest.raises(runner.RunnerError, match="give --records DIR to resume"):
        runner.evaluate("los-pid", suite, out=tmp_path / "a.json", backend="serial", salt=TEST_SALT, resume=True)
    outside = tmp_path / "records"
    result = runner.evaluate("los-pid", suite, out=tmp_path / "b.json", backend="serial", salt=TEST_SALT,
                             records_dir=outside)
    assert len(list(outside.rglob("*.npz"))) == 3 and not (outside / runner.HELDOUT_CHECKPOINT).exists()
    assert result.aggregate == heldout_made[0].aggregate


def test_a_thumbnail_of_land_holds_the_banks_beyond_the_ships_tracks(tmp_path):
    # channel-bend-v1's banks run 12 L beyond where its ships sail; the extent once left them out, and the result
    # of `evaluate --scenario channel-bend-v1` failed its own validation
    (tmp_path / "land-v1.yaml").write_text("name: land-v1\nsplit: public\ndescription: one channel episode\n"
                                           "thumbnails: [channel-bend-v1]\n"
                                           "entries:\n  - {scenario: channel-bend-v1, seeds: [5000]}\n")
    result = runner.evaluate("los-pid", tmp_path / "land-v1.yaml", out=tmp_path / "r.json", backend="serial")
    (thumb,) = result.thumbnails
    x0, x1, y0, y1 = thumb.extent_m
    banks = np.concatenate([np.array(p) for p in thumb.polygons_m])
    assert len(thumb.polygons_m) == 2 and banks[:, 0].min() == pytest.approx(x0, abs=0.1)
    assert min(p[0] for ship in thumb.ships for p in ship.xy_m) > x0 + 500.0  # the banks set the extent
    assert load_result(tmp_path / "r.json").thumbnails[0].extent_m == thumb.extent_m


def test_thumbnail_headings_are_wrapped_and_a_wound_up_one_is_refused(made):
    # the dynamics integrate the heading: a ship that circled five times ends near 10 pi; the thumbnail draws a hull
    result, _ = made
    for thumb in result.thumbnails:
        assert all(-math.pi <= ship.heading_rad <= math.pi for ship in thumb.ships)
    data = result.model_dump(mode="json")
    data["thumbnails"][0]["ships"][0]["heading_rad"] = 10 * math.pi + 0.3
    with pytest.raises(results.ResultError, match="absurd size or heading"):
        results.parse_result(json.dumps(data), "x.json")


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
