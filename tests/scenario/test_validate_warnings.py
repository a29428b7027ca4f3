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


ISLAND = """format_version: 2
id: island-paths-v1
description: course-holding ships and an island
units: {{length: L, speed: U, angle: deg}}
environment:
  land: [{{name: islet, polygon: [[18, -2], [22, -2], [22, 2], [18, 2]]}}]
vessels:
  - {{name: own, type: kcs, control: agent, position: [0, -10], heading: 0, speed: 1, route: [[40, -10]]}}
  - {{name: drifter, type: kcs, control: constant, position: [0, {drifter_y}], heading: 0, speed: 1}}
  - {{name: holder, type: kcs, control: autopilot, avoid: {{model: none}}, position: [40, {holder_y}],
     heading: 180, speed: 1, route: [[0, {holder_y}]]}}
  - {{name: avoider, type: kcs, control: autopilot, avoid: true, position: [40, 1], heading: 180, speed: 1,
     route: [[0, 1]]}}
termination: {{time_limit: 60 L/U}}
"""


def test_course_holding_ships_whose_paths_cross_land_are_named(tmp_path, capsys):
    path = tmp_path / "island-paths-v1.yaml"
    path.write_text(ISLAND.format(drifter_y=0, holder_y=0))
    assert main(["scenario", "validate", str(path)]) == 0
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if line.startswith("warning")]
    assert len(warnings) == 2, err  # the avoiding ship routed across the islet plans around it: not warned
    assert any("constant ship 'drifter'" in w and "islet" in w for w in warnings)
    assert any("autopilot ship 'holder'" in w and "avoid: {model: none}" in w and "islet" in w for w in warnings)


def test_course_holding_paths_clear_of_land_give_no_warning(tmp_path, capsys):
    path = tmp_path / "island-paths-v1.yaml"
    path.write_text(ISLAND.format(drifter_y=-4, holder_y=4))
    assert main(["scenario", "validate", str(path)]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_constant_ship_is_judged_over_the_episode_only():
    # The drifter at 1 U for 60 L/U reaches x = 60 L: an islet beyond that is never reached.
    from marinetraffic.scenario import loads
    from marinetraffic.sim.traffic import land_crossings

    text = ISLAND.format(drifter_y=0, holder_y=4).replace("[[18, -2], [22, -2], [22, 2], [18, 2]]",
                                                         "[[62, -2], [66, -2], [66, 2], [62, 2]]")
    assert land_crossings(loads(text, "island-paths-v1.yaml").sample(0)) == []
    near = ISLAND.format(drifter_y=0, holder_y=4)
    assert [name for name, _, _ in land_crossings(loads(near, "island-paths-v1.yaml").sample(0))] == ["drifter"]
