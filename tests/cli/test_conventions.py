"""CLI conventions: usage errors exit 2 with the "marinetraffic <cmd>: error:" prefix, did-you-mean for every name a
user types, --out extensions checked, an example in every subcommand's --help, --policy-option parsing."""

from __future__ import annotations

import argparse

import pytest

from marinetraffic.cli import build_parser, main
from marinetraffic.cli._common import parse_policy_options


def _err(capsys) -> str:
    return capsys.readouterr().err


def test_unknown_policy_gets_a_suggestion(capsys):
    assert main(["run", "head-on-v1", "--policy", "sbmcp", "--no-progress"]) == 2
    err = _err(capsys)
    assert err.startswith("marinetraffic run: error: unknown policy 'sbmcp'; did you mean 'sbmpc', 'sbmpc-v1'?")


def test_unknown_vessel_gets_a_suggestion(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["maneuver", "turning", "--vessel", "kvlc2"])
    assert exit_.value.code == 2
    err = _err(capsys)
    assert "marinetraffic maneuver turning: error:" in err and "did you mean 'kvlcc2'?" in err


def test_unknown_family_is_an_error_with_a_suggestion(capsys):
    assert main(["scenario", "list", "--family", "imazuu"]) == 2
    err = _err(capsys)
    assert err.startswith("marinetraffic scenario list: error: unknown family 'imazuu'; did you mean 'imazu'?")
    assert capsys.readouterr().out == ""


def test_scenario_show_of_an_unknown_id_exits_2_with_the_prefix(tmp_path, capsys):
    assert main(["scenario", "show", "imazu-99-v1", "--out", str(tmp_path / "x.png")]) == 2
    err = _err(capsys)
    assert err.startswith("marinetraffic scenario show: error: no scenario 'imazu-99-v1' in the library")
    assert "did you mean" in err and not (tmp_path / "x.png").exists()


def test_scenario_show_checks_the_extension(tmp_path, capsys):
    assert main(["scenario", "show", "head-on-v1", "--out", str(tmp_path / "x.jpg")]) == 2
    assert "--out must end in one of .png, .svg, .pdf" in _err(capsys)


def test_evaluate_out_must_be_json(tmp_path, capsys):
    out = tmp_path / "a.csv"
    assert main(["evaluate", "--policy", "random", "--suite", "public-v1", "--out", str(out), "--no-progress"]) == 2
    assert _err(capsys).startswith("marinetraffic evaluate: error: --out must end in .json, got 'a.csv'")
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_evaluate_rejects_a_bad_policy_option(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["evaluate", "--policy", "random", "--suite", "public-v1", "--out", str(out),
                 "--policy-option", "noequals", "--no-progress"]) == 2
    assert "KEY=VALUE" in _err(capsys)


def test_unknown_dqn_config_gets_a_suggestion(capsys):
    pytest.importorskip("torch")
    with pytest.raises(SystemExit) as exit_:
        main(["train", "dqn", "--config", "statc"])
    assert exit_.value.code == 2
    assert "unknown DQN config 'statc'; did you mean 'static'" in _err(capsys)


def test_unknown_trainer_gets_a_suggestion(capsys):
    assert main(["train", "dqm"]) == 2
    assert _err(capsys).startswith("marinetraffic train: error: unknown trainer 'dqm'; did you mean 'dqn'?")


def _leaf_parsers(parser: argparse.ArgumentParser, path=()):
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for name, child in subs[0].choices.items():
        yield from _leaf_parsers(child, (*path, name))


LEFT_TO_OTHERS = {("leaderboard",)}  # leaderboard build/check belong to another piece of work


def test_every_subcommand_help_has_an_example():
    leaves = list(_leaf_parsers(build_parser()))
    assert len(leaves) >= 10
    for path, parser in leaves:
        if path[:1] in LEFT_TO_OTHERS:
            continue
        epilog = parser.epilog or ""
        assert "examples:" in epilog and "marinetraffic " + path[0] in epilog, path


def test_train_dqn_help_maps_configs_to_the_shipped_policies():
    pytest.importorskip("torch")
    from marinetraffic.baselines.dqn.checkpoint import load_checkpoint
    from marinetraffic.baselines.dqn.config import CONFIGS, SHIPPED_POLICIES
    from marinetraffic.baselines.dqn.train import build_parser as dqn_parser

    text = dqn_parser().format_help()
    assert "examples:" in text
    for config, policy in SHIPPED_POLICIES.items():
        assert load_checkpoint(policy).config.name == CONFIGS[config].name  # the checkpoint says what trained it
        line = next(x for x in text.splitlines() if x.strip().startswith(config + " "))
        assert f"shipped as --policy {policy}" in line
    dynamic_improved = next(x for x in text.splitlines() if x.strip().startswith("dynamic-improved "))
    assert "not the shipped dqn-dynamic" in dynamic_improved


def test_policy_options_are_yaml_scalars():
    assert parse_policy_options(["rudder_deg=10", "gain=1.5", "flag=true", "name=alos", "none=null", "empty="]) == \
        {"rudder_deg": 10, "gain": 1.5, "flag": True, "name": "alos", "none": None, "empty": ""}
    for bad, reason in ((["x"], "KEY=VALUE"), (["1x=2"], "KEY=VALUE"), (["a=1", "a=2"], "twice"),
                        (["a=[1, 2]"], "scalar"), (["a={b: 1}"], "scalar")):
        with pytest.raises(ValueError, match=reason):
            parse_policy_options(bad)


def test_an_option_the_policy_does_not_take_gets_a_suggestion(capsys):
    assert main(["run", "head-on-v1", "--policy", "hold-rudder", "--policy-option", "rudder=5",
                 "--no-progress"]) == 2
    err = _err(capsys)
    assert "unknown option 'rudder' (did you mean 'rudder_deg'?); it takes: rudder_deg" in err


def test_sbmpc_takes_its_planner_settings_as_options():
    from marinetraffic.policies import load_policy

    policy = load_policy("sbmpc", safety_distance_L=3.5)
    assert policy.planner.params.safety_distance_L == 3.5
    assert load_policy("sbmpc-v1").planner.params.safety_distance_L == 2.0
    assert load_policy("sbmpc-v1", safety_distance_L=3.5).planner.params.safety_distance_L == 3.5
