"""``marinetraffic run`` without --out: the outcome per agent (a table, or --json), the policy options it was run
with, the trajectory log (.csv) and what the pictures show (policy and seed, a colour per agent, the legend)."""

from __future__ import annotations

import json

import pytest

from marinetraffic.cli import main

AGENT_KEYS = {"end", "success", "collision", "grounding", "min_clearance_L", "steps", "time_s", "score"}


def _json(capsys, *args) -> dict:
    assert main(["run", *args, "--json", "--no-progress"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_outcome_is_the_recorded_episode(capsys):
    from marinetraffic.evaluation.record import run_episode
    from marinetraffic.policies import load_policy
    from marinetraffic.scenario import load

    result = _json(capsys, "head-on-v1", "--policy", "los-pid", "--seed", "0")
    assert set(result) == {"scenario", "seed", "policy", "agents", "traffic_contacts"}
    assert result["scenario"] == "head-on-v1" and result["seed"] == 0 and result["traffic_contacts"] == []
    assert result["policy"]["spec"] == "los-pid" and result["policy"]["options"] == {}
    own = result["agents"]["own"]
    assert set(own) == AGENT_KEYS
    # the same episode played by the evaluation's own loop
    record = run_episode(load("head-on-v1"), load_policy("los-pid"), 0)
    ending = record.ending("own")
    assert own["end"] == ending["end"] and own["steps"] == ending["step"]
    assert own["success"] == (ending["end"] == "goal") and own["collision"] is False
    assert own["time_s"] == pytest.approx(record.t_s[ending["step"]] - record.t_s[0])
    assert own["min_clearance_L"] > 0


def test_policy_options_change_the_episode_and_are_recorded(capsys):
    straight = _json(capsys, "head-on-v1", "--policy", "hold-rudder", "--max-steps", "40")
    turning = _json(capsys, "head-on-v1", "--policy", "hold-rudder", "--policy-option", "rudder_deg=20",
                    "--max-steps", "40")
    assert straight["policy"]["options"] == {} and turning["policy"]["options"] == {"rudder_deg": 20}
    assert straight["agents"]["own"]["steps"] == turning["agents"]["own"]["steps"] == 40
    assert straight["agents"]["own"]["end"] == "unfinished"
    assert straight["agents"]["own"]["min_clearance_L"] != turning["agents"]["own"]["min_clearance_L"]


def test_table_without_out_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "narrow-channel-v1", "--policy", "los-pid", "--max-steps", "5", "--no-progress"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].startswith("narrow-channel-v1  seed 0  policy los-pid")
    header = next(i for i, line in enumerate(lines) if line.startswith("agent"))
    assert len(lines) - header - 1 == 4  # one row per agent ship of the scenario
    assert "wrote" not in out and list(tmp_path.iterdir()) == []


def test_csv_trajectory_log(tmp_path, capsys):
    pytest.importorskip("marinetraffic.evaluation.tracklog",
                        reason="marinetraffic.evaluation.tracklog (helper judge's trajectory log) is not merged")
    out = tmp_path / "tracks.csv"
    assert main(["run", "head-on-v1", "--policy", "los-pid", "--max-steps", "10", "--out", str(out),
                 "--no-progress"]) == 0
    from marinetraffic.evaluation.tracklog import read_tracklog

    header = next(line for line in out.read_text().splitlines() if not line.startswith("#"))
    assert header.split(",")[:6] == ["t_s", "ship", "x_m", "y_m", "heading_deg", "speed_mps"]
    tracks = {t.name: t for t in read_tracklog(out)}
    assert set(tracks) == {"own", "target"}
    own, target = tracks["own"], tracks["target"]
    assert len(own.t_s) == 11  # the start and 10 steps
    assert own.pos_m[0] == pytest.approx([0.0, 0.0], abs=1e-6)
    assert target.pos_m[0] == pytest.approx([40 * own.length_m, 0.0], abs=1e-3)  # head-on-v1 puts it 40 L ahead


def test_csv_without_the_tracklog_module_is_a_usage_error(tmp_path, capsys, monkeypatch):
    import sys

    import marinetraffic.evaluation

    monkeypatch.setitem(sys.modules, "marinetraffic.evaluation.tracklog", None)
    monkeypatch.delattr(marinetraffic.evaluation, "tracklog", raising=False)
    out = tmp_path / "tracks.csv"
    assert main(["run", "head-on-v1", "--policy", "los-pid", "--out", str(out), "--no-progress"]) == 2
    assert "marinetraffic.evaluation.tracklog" in capsys.readouterr().err and not out.exists()


def test_chart_title_colours_and_legend(tmp_path):
    from marinetraffic.envs.parallel import MarineTrafficEnv
    from marinetraffic.viz.colours import AGENT_COLOURS, ship_colours
    from marinetraffic.viz.episode import Renderer

    env = MarineTrafficEnv("narrow-channel-v1", render_mode="rgb_array")
    env.reset(seed=0)
    renderer = Renderer(dpi=50, caption="policy sbmpc  seed 0")
    try:
        renderer.draw(env, episode=True)
        ax = renderer.ax
        assert ax.get_title() == "narrow-channel-v1  policy sbmpc  seed 0"
        agents = [i for i, c in enumerate(env.world.controls) if c == "agent"]
        colours = [renderer._trails[i].get_color() for i in agents]
        assert len(agents) == 4 and len(set(colours)) == 4 and set(colours) <= set(AGENT_COLOURS)
        renderer.canvas.draw()
        legend = ax.get_legend().get_window_extent()
        water = ax.get_window_extent()
        assert legend.x0 >= water.x1  # right of the chart, over no water
    finally:
        renderer.close()
        env.close()
    assert ship_colours(["agent", "autopilot"])[0] == "#1f5fbf"  # a single agent keeps the agent blue


def test_png_run_prints_wrote(tmp_path, capsys):
    out = tmp_path / "run.png"
    assert main(["run", "head-on-v1", "--policy", "los-pid", "--max-steps", "5", "--out", str(out),
                 "--no-progress"]) == 0
    assert f"wrote {out}" in capsys.readouterr().out and out.stat().st_size > 1000


def test_maneuver_plot_prints_wrote(tmp_path, capsys):
    out = tmp_path / "turn.png"
    assert main(["maneuver", "turning", "--vessel", "kcs", "--plot", str(out)]) == 0
    assert f"wrote {out}" in capsys.readouterr().out and out.stat().st_size > 1000
    with pytest.raises(SystemExit):
        main(["maneuver", "turning", "--vessel", "kcs", "--plot", str(tmp_path / "turn.txt")])
    assert "--plot must end in one of .png" in capsys.readouterr().err
