"""``scenario validate`` warns (exit 0) about integrated ships starting outside their hull's service speeds."""

from marinetraffic.cli import main

TEXT = """format_version: 1
id: slow-start-v1
description: speed warnings
units: {length: L, speed: U, angle: deg}
vessels:
  - {name: own, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 0.5, route: [[40, 0]]}
  - {name: fine, type: kcs-mmg-standard, control: autopilot, position: [0, 20], heading: 0, speed: 0.5,
     route: [[40, 20]]}
  - {name: buoy, type: kcs, control: constant, position: [20, -20], heading: 0, speed: 0.2}
"""


def test_a_slow_agent_warns_naming_ship_speed_and_range(tmp_path, capsys):
    path = tmp_path / "slow-start-v1.yaml"
    path.write_text(TEXT)
    assert main(["scenario", "validate", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "ok  " in out
    warnings = [line for line in err.splitlines() if line.startswith("warning")]
    assert len(warnings) == 1  # kcs-mmg-standard is valid at 0.5 U0; the constant ship is kinematic
    assert "'own'" in warnings[0] and "12.0 kn (0.50 U0)" in warnings[0] and "0.9-1.3 U0" in warnings[0]


def test_library_autopilot_traffic_off_its_design_speed_is_flagged(capsys):
    assert main(["scenario", "validate", "overtaking-v1", "head-on-v1", "imazu-01-v1"]) == 0
    err = capsys.readouterr().err
    assert err.count("warning") == 1
    assert "overtaking-v1" in err and "autopilot ship 'target'" in err


def test_only_the_superseded_v1_files_of_the_library_warn():
    # Issue 12: the v2 of every flagged file sails its off-24-kn ships on kcs-mmg-standard (valid 0-1.3 U0).
    from marinetraffic import scenario
    from marinetraffic.cli.scenario import service_speed_warnings

    flagged = {s.id for s in scenario.library() if service_speed_warnings(s)}
    renewed = {"being-overtaken", "overtaking", "narrow-channel", "crossing-random", "multi-crossing"}
    assert flagged == {f"{name}-v1" for name in renewed}
    for name in renewed:
        assert not service_speed_warnings(scenario.load(f"{name}-v2"))
