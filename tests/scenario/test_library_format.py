"""The library in scenario format 2 (issue 11): the paper's files state the paper's waypoint rule, every other file
is format 2 unless a format-2 successor replaces it, and a successor differs from its predecessor only where
format 2 changes episodes (avoiding traffic, agent routes with intermediate waypoints)."""

from pathlib import Path

import pytest

from marinetraffic import scenario
from marinetraffic.scenario.compiled import CONTROL_AGENT
from marinetraffic.scenario.yamlio import parse_yaml

LIBRARY = {s.id: s for s in scenario.library()}
DQN_SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "baselines" / "dqn" / "scenarios").glob("*.yaml"))
SUCCESSORS = {"head-on-v1": "head-on-v2", "crossing-stand-on-v1": "crossing-stand-on-v2",
              "being-overtaken-v2": "being-overtaken-v3", "being-overtaken-v1": "being-overtaken-v3",
              "head-on-head-seas-v1": "head-on-head-seas-v2", "narrow-channel-v2": "narrow-channel-v3",
              "narrow-channel-v1": "narrow-channel-v3", "square-wind-current-v1": "square-wind-current-v2"}
PAPER = [i for i, s in LIBRARY.items() if s.family == "paper"] + ["paper-static-v1", "paper-dynamic-v1"]


def _raw(path):
    return parse_yaml(Path(path).read_text(encoding="utf-8"), Path(path))[0]


@pytest.mark.parametrize("path", [LIBRARY[i].path for i in PAPER] + DQN_SCENARIOS, ids=lambda p: Path(p).stem)
def test_the_papers_files_state_the_papers_waypoint_rule(path):
    raw = _raw(path)
    assert raw["format_version"] == 2
    assert raw["termination"]["waypoint_acceptance"] == "paper"
    assert scenario.load(path).sample(0).termination.waypoint_acceptance == "paper"


def test_every_file_is_format_2_or_has_a_format_2_successor():
    for scenario_id, s in LIBRARY.items():
        version = _raw(s.path)["format_version"]
        if scenario_id in SUCCESSORS:
            assert version == 1, scenario_id  # kept exactly as it was
            assert _raw(LIBRARY[SUCCESSORS[scenario_id]].path)["format_version"] == 2
        else:
            assert version == 2, scenario_id


@pytest.mark.parametrize("old, new", sorted(SUCCESSORS.items()))
def test_a_successor_is_needed_where_format_2_changes_episodes(old, new):
    before = LIBRARY[old].sample(0)
    after = LIBRARY[new].sample(0)
    avoiding = any(v.avoid_model == "sbmpc-v1" for v in before.vessels)
    waypoints = any(len(v.route_m) > 1 for v in before.vessels if v.control == CONTROL_AGENT)
    assert avoiding or waypoints
    if avoiding:
        assert {v.avoid_model for v in after.vessels if v.avoid} == {"sbmpc"}
    if waypoints:
        assert after.termination.waypoint_acceptance == "along-track"


@pytest.mark.parametrize("old", ["head-on-v1", "crossing-stand-on-v1", "being-overtaken-v2", "head-on-head-seas-v1",
                                 "narrow-channel-v2", "square-wind-current-v1"])
def test_a_successor_is_its_predecessor_in_format_2(old):
    before, after = _raw(LIBRARY[old].path), _raw(LIBRARY[SUCCESSORS[old]].path)
    assert (before.pop("format_version"), after.pop("format_version")) == (1, 2)
    assert (before.pop("id"), after.pop("id")) == (old, SUCCESSORS[old])
    assert before == after
