"""Forged results (issue 15 item 2): ``leaderboard check`` replays every public episode from its compact records
and recomputes every row; it refuses edited rows, forged or missing records, privileges and names that are not the
package's, relabelled families, forged commits and thumbnails with absurd extents.  Every forged file is a real
result of a small suite, edited in tmp_path."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from marinetraffic import scenario
from marinetraffic.evaluation import compact, leaderboard, metrics, runner
from marinetraffic.evaluation.leaderboard import LeaderboardError, check
from marinetraffic.evaluation.results import ResultError, _finite, load_result, parse_result

sys.path.insert(0, str(Path(__file__).parent.parent / "evaluation"))
from real_board import evaluate_board  # noqa: E402


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    """Real results of random (paper actions, unprivileged), los-pid (continuous, privileged) and sbmpc (SB-MPC v2:
    rudder+speed, privileged: its compact records carry rpm commands)."""
    return evaluate_board(tmp_path_factory.mktemp("forge"), "forge-v1", ("random", "los-pid", "sbmpc"))


@pytest.fixture
def results(board, tmp_path, monkeypatch):
    folder = tmp_path / "results"
    shutil.copytree(board, folder, ignore=shutil.ignore_patterns("*.records"))
    monkeypatch.setattr("marinetraffic.evaluation.suites.suite_folder", lambda: board.parent)
    return folder


def _problems(folder, **options) -> str:
    options.setdefault("policy_replays", 0)
    _, problems = check(folder, **options)
    return "\n".join(problems)


def _edit(path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _reaggregate(data) -> None:
    """What a careful forger does after editing rows: recompute the aggregate (check's aggregate test passes)."""
    data["aggregate"] = _finite(metrics.aggregate(data["rows"], n_boot=2000, seed=0))


def _rewrite_compact(folder, name, change) -> None:
    """Replace the compact records of ``name`` by ``change(records)`` and point the result at the new file's digest
    (a forger who edits the evidence recomputes its digest too)."""
    path = folder / f"{name}.forge-v1.compact"
    _, digest = compact.save(change(compact.load(path)), path)
    _edit(folder / f"{name}.forge-v1.json", lambda d: d["compact_records"].update(sha256=digest))


def _with_episode(records, key, episode):
    return replace(records, episodes=tuple(episode if e.key == key else e for e in records.episodes))


# ---- still accepted ------------------------------------------------------------------------------------------------

def test_the_real_results_pass_with_every_episode_replayed_by_the_policy(results):
    notes = []
    count, problems = check(results, policy_replays=4, replay_seed=0, notes=notes)
    assert count == 3 and problems == []
    for policy in ("los-pid", "random", "sbmpc"):
        assert any(f"4 episode(s) played again by {policy}" in n for n in notes)


def test_evaluate_writes_small_deterministic_compact_records_named_in_the_result(board, tmp_path):
    again = tmp_path / "again.forge-v1.json"
    runner.evaluate("random", board.parent / "forge-v1.yaml", out=again, backend="serial")
    first = (board / "random.forge-v1.compact").read_bytes()
    assert (tmp_path / "again.forge-v1.compact").read_bytes() == first
    result = load_result(board / "random.forge-v1.json")
    assert result.compact_records.file == "random.forge-v1.compact"
    assert len(first) < 5000
    assert [e.key for e in compact.from_bytes(first).episodes] == [f"{e.scenario_id}@{e.seed}"
                                                                   for e in result.episodes]


@pytest.mark.parametrize("policy", ["random", "sbmpc"])
def test_a_resumed_run_writes_the_compact_records_of_an_uninterrupted_one(board, tmp_path, policy):
    out = tmp_path / f"{policy}.forge-v1.json"
    written, expected = tmp_path / f"{policy}.forge-v1.compact", (board / f"{policy}.forge-v1.compact").read_bytes()

    def stop(outcome, done, total):
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        runner.evaluate(policy, board.parent / "forge-v1.yaml", out=out, backend="serial", progress=stop)
    runner.evaluate(policy, board.parent / "forge-v1.yaml", out=out, backend="serial", resume=True)
    assert written.read_bytes() == expected  # the checkpoint kept the rudder (and rpm) commands exactly
    written.unlink()  # a finished run resumed from its records writes them again
    runner.evaluate(policy, board.parent / "forge-v1.yaml", out=out, backend="serial", resume=True)
    assert written.read_bytes() == expected


def test_evaluate_refuses_a_folder_where_the_compact_records_go_before_playing(board, tmp_path):
    (tmp_path / "r.compact").mkdir()
    with pytest.raises(runner.RunnerError, match="the compact records path .*r.compact is a folder"):
        runner.evaluate("random", board.parent / "forge-v1.yaml", out=tmp_path / "r.json", backend="serial")
    assert not (tmp_path / "r.json").exists()


# ---- edited rows ---------------------------------------------------------------------------------------------------

def test_every_row_set_to_score_100_and_success_with_end_still_collision(results):
    def forge(d):
        for row in d["rows"]:
            row.update(score=100.0, success=True)
        _reaggregate(d)

    _edit(results / "random.forge-v1.json", forge)
    text = _problems(results)
    assert "its aggregate does not follow" not in text  # the forger recomputed it
    assert "random.forge-v1.json: rows[0] (static-line-1-v1 seed 0, agent 'own') differs from its replay: field " \
           "score:" in text or "field success:" in text
    assert text.count("random.forge-v1.json: rows[") == 4


def test_consistent_forged_rows_with_a_recomputed_aggregate(results):
    def forge(d):
        for row in d["rows"]:
            row.update(end="goal", success=True, collision=False, grounding=False, score=100.0, collided_with=[])
        _reaggregate(d)

    _edit(results / "los-pid.forge-v1.json", forge)
    text = _problems(results)
    assert "los-pid.forge-v1.json: rows[" in text and "differs from its replay: field" in text


@pytest.mark.parametrize("field, value", [("min_clearance_L", 9.5), ("route_completion", 1.0),
                                          ("near_misses", 0), ("score_terms", {}), ("bonus", 1)])
def test_one_edited_metric_is_named(results, field, value):
    def forge(d):
        d["rows"][3][field] = value
        _reaggregate(d)

    _edit(results / "los-pid.forge-v1.json", forge)
    text = _problems(results)
    assert f"rows[3] (paper-static-v1 seed 1000001, agent 'own') differs from its replay: field {field}" in text \
        or f"field score_terms." in text


# ---- the compact records themselves --------------------------------------------------------------------------------

def test_missing_records_are_refused(results):
    (results / "random.forge-v1.compact").unlink()
    assert "random.forge-v1.compact: missing" in _problems(results)


def test_a_result_without_compact_records_is_refused_with_the_advice_to_re_evaluate(results):
    _edit(results / "random.forge-v1.json", lambda d: d.pop("compact_records"))
    assert "random.forge-v1.json: no compact records" in _problems(results)


@pytest.mark.parametrize("damage, reason", [
    (lambda b: b[: len(b) // 2], "truncated"),
    (lambda b: b"garbage" * 10, "not a marinetraffic compact-records file"),
    (lambda b: compact.MAGIC + b"\x78\x9c not zlib", "corrupt compressed data"),
    (lambda b: b + b"\x00extra", "trailing bytes"),
    (lambda b: compact.MAGIC + zlib.compress(b"{}\n"), "its header names another format"),
    (lambda b: compact.MAGIC + zlib.compress(b'{"format": "marinetraffic-compact-records", "format_version": 9}\n'),
     "compact-records format version 9"),
    (lambda b: compact.MAGIC + zlib.compress(b"[1, 2\n"), "the header is not JSON"),
])
def test_corrupt_records_are_refused_with_a_reason(results, damage, reason):
    path = results / "random.forge-v1.compact"
    path.write_bytes(damage(path.read_bytes()))
    assert f"random.forge-v1.json: {path}: " in _problems(results) and reason in _problems(results)


def test_a_compression_bomb_is_refused_before_it_is_inflated(results):
    path = results / "random.forge-v1.compact"
    path.write_bytes(compact.MAGIC + zlib.compress(b"\0" * (compact.MAX_INFLATED_BYTES + 1000), 9))
    assert path.stat().st_size < 1_000_000
    assert f"inflates to more than {compact.MAX_INFLATED_BYTES} bytes" in _problems(results)


def test_records_of_another_file_or_an_edited_file_are_refused(results):
    shutil.copy(results / "random.forge-v1.compact", results / "los-pid.forge-v1.compact")
    text = _problems(results)
    assert "los-pid.forge-v1.json: los-pid.forge-v1.compact is not the file the result names" in text
    _rewrite_compact(results, "los-pid", lambda r: r)  # its digest now named by the result: still another policy's
    assert "los-pid.forge-v1.json: los-pid.forge-v1.compact was written for another policy" in _problems(results)


def test_records_named_elsewhere_are_refused(results):
    _edit(results / "random.forge-v1.json", lambda d: d["compact_records"].update(file="los-pid.forge-v1.compact"))
    assert "its compact records are named 'los-pid.forge-v1.compact'; they must be random.forge-v1.compact" \
        in _problems(results)


def test_records_missing_an_episode_are_refused(results):
    _rewrite_compact(results, "random", lambda r: replace(r, episodes=r.episodes[:-1]))
    assert "does not hold exactly the result's episodes" in _problems(results)


def test_edited_commands_do_not_give_the_recorded_trajectory(results):
    def change(records):
        e = records.by_key()["static-line-1-v1@0"]
        commands = e.commands_rad.copy()
        commands[-3, 0] -= np.copysign(0.02, commands[-3, 0])  # a little less rudder late on: the same ending
        return _with_episode(records, e.key, replace(e, commands_rad=commands))

    _rewrite_compact(results, "los-pid", change)
    assert "los-pid.forge-v1.json: episode static-line-1-v1@0: the recorded commands do not give the recorded " \
           "trajectory" in _problems(results)


@pytest.mark.parametrize("name, change, reason", [
    ("random", lambda c: c.__setitem__((0, 0), np.radians(7.0)), "none of the paper action mode's five angles"),
    ("los-pid", lambda c: c.__setitem__((0, 0), np.radians(90.0)), "a rudder command beyond 35 deg"),
    ("los-pid", lambda c: c.__setitem__((0, 0), np.inf), "an infinite rudder command"),
    ("los-pid", lambda c: c.__setitem__((1, 0), np.nan), "an agent that finished is commanded again"),
    ("los-pid", lambda c: c.__setitem__((slice(-1, None), 0), np.nan), "a step in which no agent is live"),
])
def test_commands_the_action_mode_cannot_give_are_refused(results, name, change, reason):
    def forge(records):
        e = records.by_key()["static-line-1-v1@0"]
        commands = e.commands_rad.copy()
        change(commands)
        return _with_episode(records, e.key, replace(e, commands_rad=commands))

    _rewrite_compact(results, name, forge)
    text = _problems(results)
    assert f"{name}.forge-v1.json: episode static-line-1-v1@0 in {name}.forge-v1.compact: " in text and reason in text


@pytest.mark.parametrize("steps, reason", [(+3, "the episode ends after step"), (-1, "has not ended after")])
def test_commands_that_run_past_or_stop_before_the_end_are_refused(results, steps, reason):
    def forge(records):
        e = records.by_key()["static-line-1-v1@0"]
        c = e.commands_rad
        c = np.concatenate([c, np.repeat(c[-1:], steps, axis=0)]) if steps > 0 else c[:steps]
        return _with_episode(records, e.key, replace(e, commands_rad=c))

    _rewrite_compact(results, "los-pid", forge)
    assert reason in _problems(results)


def test_another_policys_episode_with_consistent_rows_is_caught_by_playing_the_policy_again(results):
    """The strongest forgery: los-pid's evidence and rows for one episode replaced by random's (a real trajectory,
    its rows recomputed, the aggregate too).  The simulator follows it; playing los-pid again does not."""
    key = "static-line-1-v1@0"
    theirs = compact.load(results / "random.forge-v1.compact").by_key()[key]
    random_rows = [r for r in json.loads((results / "random.forge-v1.json").read_text())["rows"]
                   if f"{r['scenario_id']}@{r['seed']}" == key]

    def forge(d):
        d["rows"] = [dict(r, policy="los-pid") for r in random_rows] + \
            [r for r in d["rows"] if f"{r['scenario_id']}@{r['seed']}" != key]
        d["rows"].sort(key=lambda r: [f"{e['scenario_id']}@{e['seed']}" for e in d["episodes"]].index(
            f"{r['scenario_id']}@{r['seed']}"))
        _reaggregate(d)

    _edit(results / "los-pid.forge-v1.json", forge)
    _rewrite_compact(results, "los-pid", lambda r: _with_episode(r, key, theirs))
    assert _problems(results, policy_replays=0) == ""  # the evidence is physically consistent
    text = _problems(results, policy_replays=4, replay_seed=0)
    assert f"los-pid.forge-v1.json: episode {key} played again by los-pid does not give the recorded commands" in text


# ---- speed commands (rudder+speed: sbmpc) --------------------------------------------------------------------------

def _forge_rpm(records, key, change):
    e = records.by_key()[key]
    rpm = e.rpm_command.copy()
    change(rpm)
    return _with_episode(records, key, replace(e, rpm_command=rpm))


def _slower_late_on(rpm):
    rpm[-4:, 0] *= 0.9  # the engine eased for the last few steps: the same ending, another trajectory


def test_a_speed_mode_result_carries_the_rpm_commands_the_env_applied(board):
    ours = compact.load(board / "sbmpc.forge-v1.compact")
    assert all(e.layout == ("rudder_rad", "rpm") for e in ours.episodes)
    assert all(e.layout == ("rudder_rad",) for e in compact.load(board / "los-pid.forge-v1.compact").episodes)
    header = zlib.decompress((board / "sbmpc.forge-v1.compact").read_bytes()[len(compact.MAGIC):]).split(b"\n")[0]
    assert json.loads(header)["commands"] == ["rudder_rad", "rpm"] and json.loads(header)["format_version"] == 2
    for e in ours.episodes:
        live = ~np.isnan(e.commands_rad)
        assert np.array_equal(live, ~np.isnan(e.rpm_command)) and np.isfinite(e.rpm_command[live]).all()
        assert 0.0 < e.rpm_command[live].min() and e.rpm_command[live].max() < 200.0  # rev/min of the hulls here


def test_a_record_keeps_its_rpm_commands_through_its_file(board, tmp_path):
    from marinetraffic.evaluation.record import EpisodeRecord, run_episode
    from marinetraffic.policies import load_policy

    record = run_episode("static-line-1-v1", load_policy("sbmpc"), 0)
    again = EpisodeRecord.load(record.save(tmp_path / "r.npz"))
    assert again.rpm_command is not None and np.array_equal(again.rpm_command, record.rpm_command, equal_nan=True)
    assert compact.episode_of(again).rpm_command.tobytes() == \
        compact.load(board / "sbmpc.forge-v1.compact").by_key()["static-line-1-v1@0"].rpm_command.tobytes()
    paper = run_episode("static-line-1-v1", load_policy("random"), 0)
    assert paper.rpm_command is None and EpisodeRecord.load(paper.save(tmp_path / "p.npz")).rpm_command is None


def test_a_forged_rpm_command_is_refused_and_with_its_digest_redone_the_rows_are_named(results):
    from marinetraffic.evaluation.replay import replay

    key = "static-line-1-v1@0"
    _rewrite_compact(results, "sbmpc", lambda r: _forge_rpm(r, key, _slower_late_on))
    assert f"sbmpc.forge-v1.json: episode {key}: the recorded commands do not give the recorded trajectory" in \
        _problems(results)

    def redo_digest(records):  # what a careful forger does: replay the forged commands and record their digest
        e = records.by_key()[key]
        policy = load_result(results / "sbmpc.forge-v1.json").policy.model_dump(mode="json")
        played = replay(scenario.load("static-line-1-v1"), e, policy)
        return _with_episode(records, key, replace(e, trajectory_sha256=compact.trajectory_digest(played)))

    _rewrite_compact(results, "sbmpc", redo_digest)
    text = _problems(results)
    assert "sbmpc.forge-v1.json: rows[0] (static-line-1-v1 seed 0, agent 'own') differs from its replay: field " \
        in text


def test_forged_rpm_with_consistent_rows_is_caught_by_playing_the_policy_again(results):
    """The strongest speed forgery: rpm commands changed and everything recomputed from their replay (digest, rows,
    aggregate).  The simulator follows it; sbmpc played again commands other rpm."""
    from marinetraffic.evaluation.replay import replay

    key = "static-line-1-v1@0"
    path = results / "sbmpc.forge-v1.json"
    policy = load_result(path).policy.model_dump(mode="json")
    forged = _forge_rpm(compact.load(results / "sbmpc.forge-v1.compact"), key, _slower_late_on)
    played = replay(scenario.load("static-line-1-v1"), forged.by_key()[key], policy)
    forged = _with_episode(forged, key, replace(forged.by_key()[key],
                                                trajectory_sha256=compact.trajectory_digest(played)))
    rows = {r["agent"]: r for r in (_finite(x.to_dict()) for x in metrics.evaluate_record(played))}

    def forge(d):
        d["rows"] = [rows[r["agent"]] if f"{r['scenario_id']}@{r['seed']}" == key else r for r in d["rows"]]
        _reaggregate(d)

    _edit(path, forge)
    _rewrite_compact(results, "sbmpc", lambda r: forged)
    assert _problems(results, policy_replays=0) == ""  # the evidence is physically consistent
    text = _problems(results, policy_replays=5, replay_seed=0)
    assert f"sbmpc.forge-v1.json: episode {key} played again by sbmpc does not give the recorded commands" in text


@pytest.mark.parametrize("name, forge, reason", [
    ("sbmpc", lambda r: _forge_rpm(r, "static-line-1-v1@0", lambda c: c.__setitem__((5, 0), 1000.0)),
     "agent own: an rpm command outside the range"),
    ("sbmpc", lambda r: _forge_rpm(r, "static-line-1-v1@0", lambda c: c.__setitem__((5, 0), -30.0)),
     "agent own: an rpm command outside the range"),
    ("sbmpc", lambda r: _forge_rpm(r, "static-line-1-v1@0", lambda c: c.__setitem__((5, 0), np.inf)),
     "an infinite rpm command"),
    ("sbmpc", lambda r: _forge_rpm(r, "static-line-1-v1@0", lambda c: c.__setitem__((5, 0), np.nan)),
     "an rpm command for an agent that has finished, or none for a live agent"),
    ("sbmpc", lambda r: replace(r, episodes=tuple(replace(e, rpm_command=None) for e in r.episodes)),
     "the action mode rudder+speed commands the propeller, the records hold no rpm commands"),
    ("los-pid", lambda r: replace(r, episodes=tuple(replace(e, rpm_command=np.where(np.isnan(e.commands_rad),
                                                                                      np.nan, 115.5))
                                                    for e in r.episodes)),
     "the action mode continuous commands no propeller, the records hold rpm commands"),
])
def test_rpm_commands_the_action_mode_cannot_give_are_refused(results, name, forge, reason):
    _rewrite_compact(results, name, forge)
    text = _problems(results)
    assert f"{name}.forge-v1.json: episode static-line-1-v1@0 in {name}.forge-v1.compact: " in text and reason in text


def test_a_header_naming_other_commands_or_the_old_version_is_refused(results):
    path = results / "sbmpc.forge-v1.compact"
    header, newline, blob = zlib.decompress(path.read_bytes()[len(compact.MAGIC):]).partition(b"\n")
    for change, reason in ((lambda h: h.update(commands=["rpm"]), "field 'commands' must be one of"),
                           (lambda h: h.update(format_version=1), "compact-records format version 1; this "
                                                                  "marinetraffic reads version 2 (re-evaluate")):
        data = json.loads(header)
        change(data)
        path.write_bytes(compact.MAGIC + zlib.compress(json.dumps(data).encode() + newline + blob))
        text = _problems(results)
        assert f"sbmpc.forge-v1.json: {path}: " in text and reason in text


class _Telegraphist:
    """A scripted policy of a speed mode whose rudder and speed change every few steps (sbmpc keeps its speed in
    these short episodes: this shows that replay feeds the rpm commands, not only that it keeps a constant one)."""

    name, version, privileged, observation = "telegraphist", "1", False, "paper"

    def __init__(self, action):
        self.action = action

    def reset(self, seed=None):
        self.t = 0

    def act(self, observations, infos):
        self.t += 1
        if self.action == "rudder+speed-discrete":
            action = 3 * ((self.t // 7) % 5) + (self.t // 5) % 3
        else:
            action = np.array([0.6 * np.sin(self.t / 9), np.cos(self.t / 4)], dtype=np.float32)
        return {agent: action for agent in observations}


@pytest.mark.parametrize("action", ["rudder+speed", "rudder+speed-discrete"])
def test_changing_speed_commands_replay_exactly_and_other_ones_do_not(action):
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.evaluation.replay import ReplayError, replay

    library = scenario.load("static-line-1-v1")
    record = run_episode(library, _Telegraphist(action), 0)
    e = compact.episode_of(record)
    live = ~np.isnan(e.rpm_command)
    assert len(np.unique(e.rpm_command[live])) >= 3  # the speed command changed during the episode
    assert compact.trajectory_digest(replay(library, e, record.meta["policy"])) == e.trajectory_sha256
    held = replace(e, rpm_command=np.where(live, e.rpm_command[0, 0], np.nan))  # the first rpm held throughout
    try:
        other = compact.trajectory_digest(replay(library, held, record.meta["policy"]))
    except ReplayError as exc:  # or the episode ends at another step
        other = str(exc)
    assert other != e.trajectory_sha256
    if action == "rudder+speed-discrete":
        off = e.rpm_command.copy()
        off[2, 0] += 0.5
        with pytest.raises(ReplayError, match="agent own: an rpm command that is none of the three speeds"):
            replay(library, replace(e, rpm_command=off), record.meta["policy"])
        rudder = e.commands_rad.copy()
        rudder[2, 0] = np.radians(7.0)
        with pytest.raises(ReplayError, match="none of the rudder[+]speed-discrete action mode's five angles"):
            replay(library, replace(e, commands_rad=rudder), record.meta["policy"])


# ---- thumbnails ----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("extent, reason", [
    ([-1e308, 1e308, -1e308, 1e308], "extent_m beyond"), ([1e9, 2e9, 0, 1], "extent_m beyond"),
    ([100.0, -100.0, 0.0, 10.0], "a minimum above its maximum"), ([0.0, 1.0, 0.0, 1.0], "outside extent_m"),
])
def test_thumbnails_with_absurd_extents_are_refused_by_the_schema(results, extent, reason):
    _edit(results / "random.forge-v1.json", lambda d: d["thumbnails"][0].update(extent_m=extent))
    with pytest.raises(ResultError, match=reason):
        load_result(results / "random.forge-v1.json")
    assert "random.forge-v1.json" in _problems(results)


def test_a_ship_of_absurd_size_is_refused(results):
    _edit(results / "random.forge-v1.json", lambda d: d["thumbnails"][0]["ships"][0].update(length_m=1e300))
    with pytest.raises(ResultError, match="absurd size"):
        load_result(results / "random.forge-v1.json")


def test_a_redrawn_or_missing_thumbnail_is_refused(results):
    def shift(d):
        ship = d["thumbnails"][0]["ships"][0]
        ship["xy_m"][5] = [ship["xy_m"][5][0] + 30.0, ship["xy_m"][5][1]]

    _edit(results / "random.forge-v1.json", shift)
    _edit(results / "los-pid.forge-v1.json", lambda d: d.update(thumbnails=[]))
    text = _problems(results)
    assert "random.forge-v1.json: thumbnails[0] (dynamic-2-v1@0) differs from its replay: field ships[0].xy_m[5]" \
        in text
    assert "los-pid.forge-v1.json: its thumbnails are not those of the suite's thumbnail scenarios (dynamic-2-v1@0)" \
        in text


# ---- families, privileges, names -----------------------------------------------------------------------------------

def test_a_relabelled_family_is_refused(results):
    def relabel(d):
        d["scenarios"]["static-line-1-v1"]["family"] = "colregs"
        for row in d["rows"]:
            if row["scenario_id"] == "static-line-1-v1":
                row["family"] = "colregs"
        _reaggregate(d)

    _edit(results / "random.forge-v1.json", relabel)
    assert "random.forge-v1.json: scenarios.static-line-1-v1.family is 'colregs'; the scenario is in family " \
           "'paper'" in _problems(results)


@pytest.mark.parametrize("field, value, shown", [("privileged", False, "False"), ("version", "9", "'9'"),
                                                 ("observation", "paper-dynamic", "'paper-dynamic'"),
                                                 ("action", "paper", "'paper'")])
def test_the_package_policys_flags_are_its_own(results, field, value, shown):
    _edit(results / "los-pid.forge-v1.json", lambda d: d["policy"].update({field: value}))
    assert f"los-pid.forge-v1.json: policy.{field} is {shown}, but the package's policy los-pid has" \
        in _problems(results)


@pytest.mark.parametrize("name", ["los-pid", "LOS_PID", "los pid", "ｌｏｓ－ｐｉｄ"])
def test_a_submitted_policy_may_not_take_a_package_policys_name(results, name):
    """Another module's result named like the baseline (the 0.1 board took such a file for Delta-LOS-PID)."""
    path = results / f"{name}.forge-v1.json"
    if name != "los-pid":
        shutil.copy(results / "random.forge-v1.compact", results / f"{name}.forge-v1.compact")
    else:
        (results / "los-pid.forge-v1.json").unlink()
        shutil.copy(results / "random.forge-v1.compact", results / "los-pid.forge-v1.compact")
    data = json.loads((results / "random.forge-v1.json").read_text())
    data["policy"].update(spec="my_module:make", name=name)
    data["compact_records"]["file"] = f"{name}.forge-v1.compact"
    path.write_text(json.dumps(data))
    text = _problems(results)
    assert f"{name}.forge-v1.json: policy name '{name}' is that of the package's policy los-pid, but the result " \
           "was computed with 'my_module:make'" in text


def test_one_policy_one_spelling_and_one_version(results):
    data = json.loads((results / "los-pid.forge-v1.json").read_text())
    data["policy"]["name"] = "Los-Pid"
    (results / "Los-Pid.forge-v1.json").write_text(json.dumps(data))
    data = json.loads((results / "random.forge-v1.json").read_text())
    data["policy"]["version"] = "7"
    data["suite"]["name"] = "other-v1"
    (results / "random.other-v1.json").write_text(json.dumps(data))
    text = _problems(results)
    assert "los-pid.forge-v1.json: policy name 'los-pid' reads as 'Los-Pid' of Los-Pid.forge-v1.json" in text
    assert "Los-Pid.forge-v1.json: policy.name is 'Los-Pid', but the package's policy los-pid has 'los-pid'" in text
    assert "random.other-v1.json: policy 'random' version '7', but random.forge-v1.json shows version '1'" in text


def test_a_submitted_policys_privilege_is_noted_as_unverified(results):
    for name in ("random",):
        _edit(results / f"{name}.forge-v1.json", lambda d: d["policy"].update(spec="my_module:make", name="mine"))
        (results / f"{name}.forge-v1.json").rename(results / "mine.forge-v1.json")
        (results / f"{name}.forge-v1.compact").rename(results / "mine.forge-v1.compact")
    _edit(results / "mine.forge-v1.json", lambda d: d["compact_records"].update(file="mine.forge-v1.compact"))

    def rename_rows(d):
        for row in d["rows"]:
            row["policy"] = "mine"
        _reaggregate(d)

    _edit(results / "mine.forge-v1.json", rename_rows)
    _rewrite_compact(results, "mine", lambda r: replace(r, policy={"name": "mine", "version": "1"}))
    notes = []
    _, problems = check(results, policy_replays=2, notes=notes)
    assert problems == []
    assert any("policy 'mine' is not one of the package's: privileged = false is declared, not verified" in n
               for n in notes)
    assert any("the policy itself was not run" in n for n in notes)


# ---- commits -------------------------------------------------------------------------------------------------------

def _git(folder, *args):
    return subprocess.run(["git", "-C", str(folder), *args], capture_output=True, text=True, check=True).stdout.strip()


@pytest.fixture
def checkout(results, tmp_path):
    """The board inside a git checkout of its own with one commit (version 0.1.0) and a side branch."""
    repo = results.parent
    _git(repo, "init", "-q")
    for key, value in (("user.email", "t@example.invalid"), ("user.name", "t")):
        _git(repo, "config", key, value)
    (repo / "pyproject.toml").write_text('[project]\nname = "x"\nversion = "0.1.0"\n')
    _git(repo, "add", "pyproject.toml")
    _git(repo, "commit", "-qm", "one")
    main = _git(repo, "rev-parse", "HEAD")
    _git(repo, "checkout", "-qb", "side")
    (repo / "pyproject.toml").write_text('[project]\nname = "x"\nversion = "0.9.0"\n')
    _git(repo, "commit", "-qam", "side")
    side = _git(repo, "rev-parse", "HEAD")
    _git(repo, "checkout", "-q", "-")
    for name in ("random", "los-pid", "sbmpc"):
        _edit(results / f"{name}.forge-v1.json", lambda d: d.update(git_commit=main, git_dirty=False,
                                                                    package_version="0.1.0"))
    return {"main": main, "side": side}


def test_a_real_commit_passes_and_forged_ones_are_refused(results, checkout):
    assert _problems(results) == ""
    for change, reason in [({"git_commit": "1234567890" * 4}, "is not a commit of this repository"),
                           ({"git_commit": checkout["side"]}, "is not in the history of HEAD"),
                           ({"git_dirty": True}, "uncommitted changes"),
                           ({"git_commit": None}, "names no git commit"),
                           ({"package_version": "9.9.9"}, "but commit")]:
        _edit(results / "random.forge-v1.json", lambda d: d.update(change))
        assert f"random.forge-v1.json: " in _problems(results) and reason in _problems(results), change
        _edit(results / "random.forge-v1.json", lambda d: d.update(git_commit=checkout["main"], git_dirty=False,
                                                                   package_version="0.1.0"))


# ---- held-out results and the commands ------------------------------------------------------------------------------

def test_a_heldout_result_may_not_carry_compact_records(results):
    data = json.loads((results / "random.forge-v1.json").read_text())
    data["suite"].update(split="heldout", salt_sha256="0" * 64)
    for key in ("episodes", "rows", "thumbnails"):
        data.pop(key)
    with pytest.raises(ResultError, match="a held-out result carries aggregates only: remove compact_records"):
        parse_result(json.dumps(data))


def test_build_refuses_a_forged_board_and_the_cli_names_the_row(results, tmp_path, capsys):
    from marinetraffic.cli import main

    _edit(results / "random.forge-v1.json", lambda d: d["rows"][0].update(score=100.0))
    with pytest.raises(LeaderboardError, match=r"rows\[0\]"):
        leaderboard.build(results, tmp_path / "out", policy_replays=0)
    assert not (tmp_path / "out").exists()
    assert main(["leaderboard", "check", "--results", str(results), "--replay", "0"]) == 1
    err = capsys.readouterr().err
    assert "random.forge-v1.json: rows[0] (static-line-1-v1 seed 0, agent 'own') differs from its replay: field " \
           "score: 100.0 in the file" in err and "Traceback" not in err


@pytest.mark.parametrize("bad", ["-1", "two", "1.5"])
def test_replay_counts_are_usage_errors(bad, capsys):
    from marinetraffic.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["leaderboard", "check", "--replay", bad])
    assert exit_.value.code == 2 and "non-negative integer" in capsys.readouterr().err
