"""The land family (issue 11): format 2 files whose scripted traffic avoids with the chart, drawable on their
evaluation seeds and 40 more, with paths and starts clear of land."""

import numpy as np
import pytest
import shapely

from marinetraffic import scenario
from marinetraffic.cli.scenario import land_path_warnings, sample_seeds
from marinetraffic.scenario.sampling import failing_seeds
from marinetraffic.sim import traffic

LAND = ["channel-bend-v1", "harbour-entrance-v1"]


@pytest.mark.parametrize("sid", LAND)
def test_land_scenarios_draw_on_their_seeds_and_forty_more(sid):
    s = scenario.load(sid)
    assert s.family == "land" and s.is_random and len(s.eval_seeds) == 5
    extra = [x for x in sample_seeds(40) if x not in s.eval_seeds]
    assert len(extra) == 40 and failing_seeds(s, list(s.eval_seeds) + extra) == []
    assert land_path_warnings(s) == []


@pytest.mark.parametrize("sid", LAND)
def test_land_scenarios_avoid_with_sbmpc_and_route_every_ship_through_water(sid):
    s = scenario.load(sid)
    for seed in s.eval_seeds:
        inst = s.sample(seed)
        land = [shapely.Polygon(p.vertices_m) for p in inst.land]
        avoiding = [v for v in inst.vessels if v.control == "autopilot" and v.avoid]
        assert len(avoiding) >= 2 and {v.avoid_model for v in avoiding} == {traffic.MODEL_SBMPC}
        for v in inst.vessels:
            path = shapely.LineString(np.vstack([[v.x_m, v.y_m], v.route_m]))
            assert not any(path.intersects(p) for p in land), (sid, seed, v.name)
