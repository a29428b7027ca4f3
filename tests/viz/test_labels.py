"""Label placement: no two placed labels overlap, none covers another dot, crowded labels are left out, and the
charts use it (the time labels of close wakes stay apart)."""

import itertools

import numpy as np
import pytest

from marinetraffic.viz import labels


def _boxes(points, sizes, corners):
    return [(c[0], c[1], c[0] + s[0], c[1] + s[1]) for p, s, c in zip(points, sizes, corners) if c is not None]


def _overlap(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


@pytest.mark.parametrize("seed", range(5))
def test_placed_labels_never_overlap_each_other_or_other_dots(seed):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0, 200, size=(40, 2))
    sizes = np.tile([18.0, 9.0], (40, 1))
    corners = labels.place(points, sizes)
    boxes = _boxes(points, sizes, corners)
    assert len(boxes) >= 10  # most find a place in a 200 px square
    for a, b in itertools.combinations(boxes, 2):
        assert not _overlap(a, b)
    r = labels.POINT_RADIUS_PX
    for i, c in enumerate(corners):
        if c is None:
            continue
        box = (c[0], c[1], c[0] + sizes[i][0], c[1] + sizes[i][1])
        for j, p in enumerate(points):
            if j != i:
                assert not _overlap(box, (p[0] - r, p[1] - r, p[0] + r, p[1] + r))


def test_a_lone_label_takes_the_first_candidate_and_a_buried_one_is_left_out():
    [corner] = labels.place([[100.0, 100.0]], [[20.0, 10.0]])
    assert corner == (100.0 - 20.0 - labels.GAP_PX, 100.0 + labels.GAP_PX)  # upper left, as the charts had it
    crowd = np.array([[100.0, 100.0]] + [[100.0 + dx, 100.0 + dy] for dx in range(-30, 31, 6)
                                         for dy in range(-30, 31, 6) if (dx, dy) != (0, 0)])
    corners = labels.place(crowd[:1], [[20.0, 10.0]], obstacles_px=crowd[1:])
    assert corners == [None]


@pytest.mark.parametrize("scenario_id", ["overtaking-v2", "being-overtaken-v2"])
def test_close_parallel_wakes_get_time_labels_that_do_not_overlap(scenario_id):
    # measured: with the labels at one fixed offset, 7 of 16 overlapped on overtaking-v2 and 2 of 8 on
    # being-overtaken-v2; placed, 13 and 8 are drawn and none overlaps
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    from marinetraffic.envs import MarineTrafficEnv
    from marinetraffic.viz import episode

    env = MarineTrafficEnv(scenario_id, render_mode="rgb_array")
    env.reset(seed=0)
    while env.agents:
        env.step({a: 2 for a in env.agents})
    renderer = episode.Renderer(human=False)
    try:
        renderer.draw(env, episode=True)
        episode._time_marks(renderer.ax, env)
        renderer.figure.canvas.draw()
        texts = [t for t in renderer.ax.texts if t.get_text().replace(".", "").isdigit()]
        assert len(texts) >= 8
        extents = [t.get_window_extent() for t in texts]
        for a, b in itertools.combinations(extents, 2):
            assert not a.overlaps(b), (a, b)
    finally:
        renderer.close()
