"""The env's renderer: frames of the right shape whose pixels follow the ships, a whole-episode chart that holds
every wake, rendering that leaves the episode untouched, and a human-mode renderer that builds headless."""

from __future__ import annotations

import math
import warnings

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from marinetraffic.envs.parallel import MarineTrafficEnv  # noqa: E402
from marinetraffic.viz.episode import DEFAULT_DPI, FIGURE_SIZE_IN, Renderer, episode_chart  # noqa: E402
from marinetraffic.viz import scenario_chart  # noqa: E402
from marinetraffic.scenario.compiled import (CircleObstacle, ScenarioInstance, Termination,  # noqa: E402
                                             VesselSpec)
from marinetraffic.sim.vessels import KCS  # noqa: E402

L = KCS.length_m
U = KCS.design_speed_mps


class _Fixed:
    """The smallest scenario object the env accepts: one fixed instance for every seed."""

    def __init__(self, instance: ScenarioInstance):
        self.instance = instance
        self.id = instance.id
        self.eval_seeds = (0,)

    def sample(self, seed=None):
        return self.instance


def _scenario(with_traffic: bool = True) -> _Fixed:
    vessels = [VesselSpec("own", "kcs", "agent", 0.0, 0.0, 0.0, U, np.array([[12 * L, 0.0]]))]
    if with_traffic:
        vessels.append(VesselSpec("buoy-runner", "kcs", "constant", 6 * L, 4 * L, -math.pi / 2, 0.5 * U,
                                  np.zeros((0, 2)), radius_m=0.3 * L))
    instance = ScenarioInstance(
        id="render-test-v1", family="test", description="", content_hash="0" * 64, seed=None,
        dt_s=0.3 * L / U, max_substep_nd=0.1, reference_length_m=L, reference_speed_mps=U, current_mps=(0.0, 0.0),
        vessels=tuple(vessels), circles=(CircleObstacle(6 * L, -2 * L, 0.8 * L),),
        termination=Termination(0.5 * L, 0.5 * L, max_steps=60))
    return _Fixed(instance)


def _pixel(renderer: Renderer, frame: np.ndarray, x_m: float, y_m: float) -> np.ndarray:
    """The frame's RGB at the chart point (x north, y east) in metres."""
    k = 1.0 / L
    px, py = renderer.ax.transData.transform((y_m * k, x_m * k))
    return frame[frame.shape[0] - int(round(py)), int(round(px))].astype(int)


def _rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])


def test_frame_shape_dtype_and_ship_drawn_where_it_is():
    env = MarineTrafficEnv(_scenario(), render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    width, height = (round(s * DEFAULT_DPI) for s in FIGURE_SIZE_IN)
    assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    renderer = Renderer(human=False)  # a renderer of our own: the same frame, and its pixel mapping
    assert np.array_equal(renderer.draw(env), frame)
    w = env.world
    ship = w.index["own"]
    # The hull's interior has the agent colour at the ship's centre, and water 3 L abeam of it.
    centre = _pixel(renderer, frame, *w.position_m[ship])
    assert np.abs(centre - _rgb(scenario_chart.COLOURS["agent"])).max() <= 40
    water = _pixel(renderer, frame, w.position_m[ship, 0], w.position_m[ship, 1] + 3 * L)
    assert np.abs(water - _rgb(scenario_chart.WATER_COLOUR)).max() <= 20
    # The circular constant-velocity ship is drawn in its own colour at its own position.
    runner = w.index["buoy-runner"]
    assert np.abs(_pixel(renderer, frame, *w.position_m[runner]) - _rgb(scenario_chart.COLOURS["constant"])).max() <= 40
    env.close()


def test_pixels_follow_the_ships_and_frames_repeat_for_equal_states():
    env = MarineTrafficEnv(_scenario(), render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    again = env.render()
    assert np.array_equal(first, again)  # the same state gives the same frame (background restored, not stacked)
    start = env.world.position_m[env.world.index["own"]].copy()
    renderer = Renderer(human=False)
    assert np.array_equal(renderer.draw(env), first)
    for _ in range(8):
        env.step({"own": 2})
    moved = env.render()
    assert np.array_equal(renderer.draw(env), moved)
    changed = np.any(moved != first, axis=2)
    assert changed.mean() > 0.0005
    # The ship left its start: that spot is no longer painted with the agent colour.
    assert np.abs(_pixel(renderer, moved, *start) - _rgb(scenario_chart.COLOURS["agent"])).max() > 40
    env.close()


def test_rendering_does_not_change_the_episode():
    plain = MarineTrafficEnv(_scenario(), render_mode=None)
    drawn = MarineTrafficEnv(_scenario(), render_mode="rgb_array")
    obs_a, _ = plain.reset(seed=3)
    obs_b, _ = drawn.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(20):
        action = int(rng.integers(5))
        obs_a, *_ = plain.step({"own": action})
        drawn.render()
        obs_b, *_ = drawn.step({"own": action})
        np.testing.assert_array_equal(obs_a["own"], obs_b["own"])
    drawn.close()


def test_episode_chart_fits_every_wake(tmp_path):
    env = MarineTrafficEnv(_scenario(with_traffic=False), render_mode="rgb_array", trail_length=100)
    env.reset(seed=0)
    for _ in range(40):  # hard to starboard: the ship turns circles well east of the chart's own extent
        if not env.agents:
            break
        env.step({"own": 4})
    renderer = Renderer(human=False)
    renderer.draw(env, episode=True)
    wake = env.snapshot().trails["own"] / L
    xlim, ylim = renderer.ax.get_xlim(), renderer.ax.get_ylim()
    assert xlim[0] < wake[:, 1].min() and wake[:, 1].max() < xlim[1]
    assert ylim[0] < wake[:, 0].min() and wake[:, 0].max() < ylim[1]
    out = tmp_path / "episode.png"
    episode_chart(env, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    renderer.close()


def test_running_view_grows_when_a_ship_leaves_it():
    env = MarineTrafficEnv(_scenario(with_traffic=False), render_mode="rgb_array")
    env.reset(seed=0)
    renderer = Renderer(human=False)
    renderer.draw(env)
    view = renderer._view_m
    env.world.position_m[env.world.index["own"]] = (view[1] + 5 * L, 0.0)  # teleport north of the view
    renderer.draw(env)
    assert renderer._view_m[1] > view[1] + 5 * L
    renderer.close()
    env.close()


def test_render_before_reset_is_an_error():
    env = MarineTrafficEnv(_scenario(), render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="reset"):
        env.render()


def test_human_renderer_builds_and_draws_headless():
    renderer = Renderer(human=True, fps=1000)
    env = MarineTrafficEnv(_scenario(), render_mode=None)
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Agg cannot show a window and says so
        frame = renderer.draw(env)
    assert frame is None or (frame.ndim == 3 and frame.dtype == np.uint8)
    renderer.close()


def test_a_traffic_contact_is_marked_where_it_began(tmp_path):
    from marinetraffic.scenario import loads

    text = """format_version: 2
id: contact-picture-v1
description: two course-holding ships meet
units: {length: L, speed: U, angle: deg}
vessels:
  - {name: own, type: kcs, control: agent, position: [-20, -20], heading: 0, speed: 1, route: [[-20, 40]]}
  - {name: east, type: kcs, control: constant, position: [0, -10], heading: 90, speed: 1}
  - {name: north, type: kcs, control: constant, position: [-10, 0], heading: 0, speed: 1}
termination: {max_steps: 40}
"""
    env = MarineTrafficEnv(loads(text, "contact-picture-v1.yaml"))
    env.reset(seed=0)
    renderer = Renderer()
    try:
        renderer.draw(env)
        assert all(len(m.get_xdata()) == 0 for m in renderer._contact_marks)
        while env.agents:
            env.step({a: 2 for a in env.agents})
        renderer.draw(env)
        grey, red = renderer._contact_marks
        (at,) = [c.at_m for c in env.world.traffic_contacts]
        k = 1.0 / env.instance.reference_length_m
        assert list(grey.get_xdata()) == [at[1] * k] and list(grey.get_ydata()) == [at[0] * k]
        assert len(red.get_xdata()) == 0  # both hold their course by design: no fault
        assert "traffic contacts 1" in renderer._clock.get_text()
    finally:
        renderer.close()
    episode_chart(env, tmp_path / "chart.png")
    assert (tmp_path / "chart.png").stat().st_size > 0
