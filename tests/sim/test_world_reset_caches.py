"""What a World keeps between episodes (packed hull rows, padded routes) gives exactly what building them anew
gives, and never a shared buffer."""

import numpy as np

from marinetraffic.gnc import route
from marinetraffic.scenario import loads
from marinetraffic.sim import dynamics, vessels
from marinetraffic.sim import world as world_module
from marinetraffic.sim.dynamics import envelope
from marinetraffic.sim.world import World

MIXED = """
format_version: 1
id: caches-test-v1
description: two hulls, two agents, three autopilot ships
units: {length: L, speed: U, angle: deg}
vessels:
  - {name: a0, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 1, route: [[30, 0], [60, 10]]}
  - {name: t0, type: kvlcc2, control: autopilot, avoid: false, position: [0, 20], heading: 0, speed: 1,
     route: [[60, 20]]}
  - {name: a1, type: kcs, control: agent, position: [0, -20], heading: 0, speed: 1, route: [[60, -20]]}
  - {name: t1, type: kcs, control: autopilot, avoid: false, position: [60, 40], heading: 180, speed: 1,
     route: [[30, 40], [0, 45]]}
  - {name: t2, type: kvlcc2, control: autopilot, avoid: false, position: [60, -40], heading: 180, speed: 1,
     route: [[0, -40]]}
termination: {time_limit: 50 L/U}
"""


def _instance():
    return loads(MIXED, "caches-test-v1.yaml").sample(0)


def test_packed_rows_equal_packing_each_hull():
    hulls = [vessels.get_vessel(t) for t in ("kcs", "kvlcc2", "kcs", "kcs-mmg-standard", "kvlcc2")]
    for max_substep in (0.1, 0.05):
        expected = dynamics.pack(hulls, max_substep)
        rows, index = world_module.packed_hull_params(hulls, max_substep)
        assert rows.shape[0] == 3 and index.tolist() == [0, 1, 0, 2, 1]  # one row per distinct hull
        got = rows[index]
        assert np.array_equal(got, expected)
        again, index_again = world_module.packed_hull_params(hulls, max_substep)
        assert np.array_equal(again[index_again], expected)
        assert rows.flags.writeable and not np.shares_memory(rows, again)
    assert np.array_equal(world_module.packed_envelopes(hulls), envelope.pack_envelopes(hulls))
    assert world_module.packed_hull_params([], 0.1)[0].shape == dynamics.pack([], 0.1).shape


def test_packed_rows_follow_the_sub_step():
    hull = [vessels.get_vessel("kcs")]
    coarse, fine = world_module.packed_hull_params(hull, 0.1)[0], world_module.packed_hull_params(hull, 0.05)[0]
    assert not np.array_equal(coarse, fine)  # the key holds the sub-step: no row of another sub-step comes back


def test_routes_equal_padding_them_and_are_copies():
    inst = _instance()
    w1 = World(inst)
    specs = inst.vessels
    for ids, routes in ((w1.agent_ids, w1.routes), (w1.autopilot_ids, w1._ap_routes)):
        expected = route.Routes.from_lists([specs[i].route_m for i in ids],
                                           starts_m=np.array([(specs[i].x_m, specs[i].y_m) for i in ids]))
        assert np.array_equal(routes.waypoints_m, expected.waypoints_m)
        assert np.array_equal(routes.count, expected.count)
    w2 = World(inst)  # the same instance again: the kept routes, in buffers of its own
    assert np.array_equal(w2.routes.waypoints_m, w1.routes.waypoints_m)
    assert not np.shares_memory(w2.routes.waypoints_m, w1.routes.waypoints_m)
    assert not np.shares_memory(w2._ap_routes.waypoints_m, w1._ap_routes.waypoints_m)
    assert not w2.routes.waypoints_m.flags.writeable  # the agents' routes stay read-only


def test_a_second_world_of_the_same_instance_runs_the_same_episode():
    inst = _instance()
    # The same instance twice (the second from the kept rows and routes), and a freshly compiled one.
    worlds = [World(inst), World(inst), World(_instance())]
    rudder = np.array([0.0, 0.05])
    for _ in range(120):
        for w in worlds:
            w.step(rudder)
    first = worlds[0]
    assert first.route_leg.max() > 0  # a leg switched on the way: the routes were read
    for w in worlds[1:]:
        assert w.state.tobytes() == first.state.tobytes()
        assert np.array_equal(w.route_leg, first.route_leg)
        assert np.array_equal(w._ap_guidance.leg, first._ap_guidance.leg)
