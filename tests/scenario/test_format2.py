"""Scenario format 2: only defaults change (waypoint acceptance, what ``avoid: true`` means); format 1 files keep
their meaning exactly, and explicit values mean the same in both formats."""

import pytest

from marinetraffic.scenario import ScenarioError, loads

TEXT = """format_version: {version}
id: format-test-v1
description: format test
{termination}vessels:
  - {{name: own, type: kcs, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U, route: [[40 L, 0 L]]}}
  - {{name: other, type: kcs, control: autopilot, position: [40 L, 0 L], heading: 180 deg, speed: 1 U,
     route: [[0 L, 0 L]]{avoid}}}
"""


def _sample(version=2, avoid="", termination=""):
    return loads(TEXT.format(version=version, avoid=avoid, termination=termination), "format-test-v1.yaml").sample(0)


@pytest.mark.parametrize("version, avoid, model", [
    (1, ", avoid: true", "sbmpc-v1"), (1, ", avoid: false", "none"), (1, "", "none"),
    (2, ", avoid: true", "sbmpc"), (2, ", avoid: false", "none"), (2, "", "none"),
    (1, ", avoid: {model: port-turn}", "port-turn"), (2, ", avoid: {model: sbmpc-v1}", "sbmpc-v1"),
    (2, ", avoid: {model: none}", "none"),
])
def test_avoid_names_a_model_and_true_means_the_planner_of_the_files_format(version, avoid, model):
    other = _sample(version, avoid).vessels[1]
    assert other.avoid_model == model
    assert other.avoid is (model != "none")


@pytest.mark.parametrize("version, termination, rule", [
    (1, "", "paper"), (2, "", "along-track"),
    (1, "termination: {waypoint_acceptance: along-track}\n", "along-track"),
    (2, "termination: {waypoint_acceptance: paper}\n", "paper"),
])
def test_waypoint_acceptance_defaults_by_format(version, termination, rule):
    assert _sample(version, termination=termination).termination.waypoint_acceptance == rule


def test_an_unknown_avoid_model_names_the_field_and_the_choices():
    with pytest.raises(ScenarioError) as info:
        _sample(2, ", avoid: {model: sbmcp}")
    text = str(info.value)
    assert "vessels[1].avoid" in text and "port-turn" in text and "format-test-v1.yaml" in text


@pytest.mark.parametrize("version", [0, 3, '"2"', 2.5, "true"])
def test_an_unknown_format_is_refused_with_the_supported_ones(version):
    with pytest.raises(ScenarioError, match="this marinetraffic reads 1 and 2"):
        _sample(version)
