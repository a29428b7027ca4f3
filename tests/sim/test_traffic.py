"""Scripted traffic (issue 11): the avoid models in the world, and contacts between scripted ships."""

import math

import numpy as np
import pytest

from marinetraffic import parallel_env
from marinetraffic.geometry import ssa
from marinetraffic.evaluation.metrics import aggregate, evaluate_record
from marinetraffic.evaluation.record import run_episode
from marinetraffic.policies import load_policy
from marinetraffic.scenario import load, loads
from marinetraffic.sim import dynamics, telegraph, traffic, vessels
from marinetraffic.sim.world import World

L = vessels.KCS.length_m

HEAD_ON = """format_version: {version}
id: traffic-test-v1
description: traffic test
units: {{length: L, speed: U, angle: deg}}
vessels:
  - {{name: own, type: kcs, control: agent, position: [0, 0], heading: 0, speed: 1, route: [[60, 0]]}}
  - {{name: other, type: {hull}, control: autopilot, position: [30, 0.2], heading: 180, speed: 1,
     route: [[-30, 0.2]]{avoid}}}
termination: {{max_steps: 400}}
"""


def _world(avoid="", version=2, hull="kcs"):
    return World(loads(HEAD_ON.format(version=version, avoid=avoid, hull=hull), "traffic-test-v1.yaml").sample(0))


def _run(world, steps):
    """Poses of every ship after each of ``steps`` steps, the agent holding its rudder amidships."""
    xy, psi = [], []
    for _ in range(steps):
        world.step(np.zeros(len(world.agent_ids)))
        xy.append(world.position_m.copy())
        psi.append(world.heading_rad.copy())
    return np.array(xy), np.array(psi)


def test_sbmpc_v1_model_is_the_planner_of_format_1():
    old, _ = _run(_world(", avoid: true", version=1), 120)
    named, _ = _run(_world(", avoid: {model: sbmpc-v1}", version=2), 120)
    assert np.array_equal(old, named)
    assert np.abs(old[:, 1, 1]).max() > 2 * L  # it did avoid: the test compares something that moved


def test_model_none_holds_course_and_speed_as_avoid_false():
    none, psi = _run(_world(", avoid: {model: none}"), 120)
    false, _ = _run(_world(", avoid: false"), 120)
    assert np.array_equal(none, false)
    assert np.abs(none[:, 1, 1] - 0.2 * L).max() < 1e-6 * L  # straight through the agent's track
    assert np.abs(ssa(psi[:, 1] - math.pi)).max() < 1e-9


def test_port_turn_steers_thirty_degrees_to_port_of_its_leg_while_the_encounter_lasts():
    w = _world(", avoid: {model: port-turn}")
    xy, psi = _run(w, 260)
    other = xy[:, 1]
    # Heading south, port is east (+y): it swings east and holds pi_p - 30 deg = 150 deg while the agent comes.
    assert other[:60, 1].max() > 3 * L
    turned = ssa(psi[25:50, 1] - math.radians(150.0))
    assert np.abs(np.degrees(turned)).max() < 3.0
    # Passed (TCPA <= 0): the encounter closes and the guidance brings it back to its route.
    passed = np.flatnonzero(other[:, 0] < xy[:, 0, 0])[0]
    assert np.abs(other[-1, 1] - 0.2 * L) < 0.5 * L and passed < 200
    assert not w._port_turn.open.any()


def test_port_turn_does_nothing_without_a_risky_encounter():
    text = HEAD_ON.format(version=2, hull="kcs", avoid=", avoid: {model: port-turn}").replace(
        "position: [30, 0.2], heading: 180", "position: [30, 30], heading: 0").replace("[[-30, 0.2]]", "[[90, 30]]")
    w = World(loads(text, "traffic-test-v1.yaml").sample(0))
    xy, _ = _run(w, 60)
    assert np.abs(xy[:, 1, 1] - 30 * L).max() < 1e-6 * L


class _FixedPlanner:
    """A planner with SB-MPC v2's interface that always answers the same course offset and speed factor."""

    def __init__(self, offset_rad, factor):
        self.offset_rad, self.factor = offset_rad, factor

    def initial_state(self, n, m=0):
        return None

    def plan(self, state, own_pos_m, own_vel_mps, psi_path_rad, own_length_m, own_speed_ref_mps, targets, *, path,
             own_radius_m, target_mask, chart=None, nominal_speed_mps=None, min_speed_mps=None):
        n = len(psi_path_rad)
        self.speeds = (list(nominal_speed_mps), list(min_speed_mps))
        assert targets.m == 2 and target_mask.shape == (n, 2) and not target_mask[0, 1]  # never itself
        return np.full(n, self.offset_rad), np.full(n, self.factor), state


def test_sbmpc_offsets_are_relative_to_the_path_angle_and_its_speed_factor_scales_the_rpm(monkeypatch):
    monkeypatch.setattr(traffic, "land_aware_planner", lambda instance: (_FixedPlanner(0.3, 0.6), object()))
    w = _world(", avoid: true", hull="kcs-mmg-standard")
    _, psi = _run(w, 150)
    assert abs(math.degrees(ssa(psi[-1, 1] - (math.pi + 0.3)))) < 1.0
    hull = vessels.get_vessel("kcs-mmg-standard")
    assert w.instance.vessels[1].speed_mps == hull.design_speed_mps
    row = w.mmg_index(1)
    start = w.instance.vessels[1].speed_mps
    assert w.command[row, dynamics.C_N] == pytest.approx(0.6 * hull.design_rps)  # speed is proportional to rpm
    assert np.hypot(*w.velocity_mps[1]) < 0.75 * start  # it slowed down
    # Version 2's speed references: "keep" is the start speed, "stop" the hull's lowest validated speed (rest).
    assert w._v2_planner.speeds == ([start], [0.0])


def test_speed_factors_stay_inside_the_hulls_validated_speeds():
    kcs = vessels.get_vessel("kcs")  # validated at 0.9-1.3 U0: "stop" is 0.9 U0; the engine tops out at 1.1 U0
    tg = telegraph.for_vessel(kcs)
    u0 = kcs.design_speed_mps
    assert traffic.rpm_for_speed_factor(kcs, u0, 0.3, 1.23) == pytest.approx(tg.rps(-1.0))
    assert traffic.rpm_for_speed_factor(kcs, u0, 1.5, 1.23) == pytest.approx(tg.rps(1.0))
    assert traffic.rpm_for_speed_factor(kcs, u0, 1.0, 1.23) == 1.23  # keep: the start rpm itself
    std = vessels.get_vessel("kcs-mmg-standard")  # valid down to rest: half speed is half the design rpm
    assert traffic.rpm_for_speed_factor(std, u0, 0.5, 1.0) == pytest.approx(0.5 * std.design_rps)
    assert traffic.rpm_for_speed_factor(std, u0, 0.5, 1.0) == pytest.approx(telegraph.for_vessel(std).rps(-0.5))


def test_an_sbmpc_ship_alone_follows_its_route():
    w = _world(", avoid: true")
    w.retire(0)  # nobody else in the water
    xy, _ = _run(w, 120)
    assert np.abs(xy[:, 1, 1] - 0.2 * L).max() < 0.05 * L


# ---- contacts between scripted ships ---------------------------------------------------------------------------

CONTACT = """format_version: 2
id: contact-test-v1
description: traffic contacts
units: {{length: L, speed: U, angle: deg}}
vessels:
  - {{name: own, type: kcs, control: agent, position: [-20, -20], heading: 0, speed: 1, route: [[-20, 40]]}}
  - {{name: east, type: kcs, control: constant, position: [0, -10], heading: 90, speed: 1}}
  - {{name: north, type: kcs, control: {second}, position: [-10, 0], heading: 0, speed: 1{extra}}}
termination: {{max_steps: 60}}
"""


def _contact_scenario(second="constant", extra=""):
    return loads(CONTACT.format(second=second, extra=extra), "contact-test-v1.yaml")


def test_two_course_holding_ships_meeting_give_one_event_and_no_fault():
    rec = run_episode(_contact_scenario(), load_policy("hold-rudder"), 0)
    events = rec.traffic_contacts
    assert len(events) == 1  # one per contact, not one per step in contact
    e = events[0]
    assert e["ships"] == ["east", "north"] and e["scenario_fault"] is False
    assert np.hypot(*e["at_m"]) < 0.6 * L and 28 <= e["step"] <= 34  # they meet at the origin at 10 L/U
    assert not rec.scenario_fault
    row = evaluate_record(rec)[0].to_dict()
    assert row["traffic_contacts"] == 1 and row["scenario_fault"] is False
    assert rec.ending("own")["end"] != "collision"  # the agent is not touched by it


def test_a_ship_meant_to_avoid_in_a_contact_flags_the_episode():
    # An avoiding ship rammed from astern by a faster ship that holds its course: the scenario's fault.
    text = """format_version: 2
id: contact-test-v1
description: traffic contacts
units: {length: L, speed: U, angle: deg}
vessels:
  - {name: own, type: kcs, control: agent, position: [-20, -20], heading: 0, speed: 1, route: [[-20, 40]]}
  - {name: slow, type: kcs-mmg-standard, control: autopilot, avoid: true, position: [0, 10], heading: 0,
     speed: 0.5, route: [[40, 10]]}
  - {name: ram, type: kcs, control: constant, position: [-3, 10], heading: 0, speed: 1.3}
termination: {max_steps: 60}
"""
    env = parallel_env(loads(text, "contact-test-v1.yaml"))
    observations, infos = env.reset(seed=0)
    seen = []
    while env.agents:
        observations, rewards, terminations, truncations, infos = env.step({a: 2 for a in env.agents})
        for info in infos.values():
            seen += [e for e in info["events"] if e["type"] == "traffic-contact"]
    assert len(seen) == 1 and seen[0]["ships"] == ["slow", "ram"] and seen[0]["scenario_fault"] is True
    rec = run_episode(loads(text, "contact-test-v1.yaml"), load_policy("hold-rudder"), 0)
    assert rec.scenario_fault and rec.meta["scenario_fault"] is True
    row = evaluate_record(rec)[0].to_dict()
    assert row["scenario_fault"] is True and row["traffic_contacts"] == 1
    summary = aggregate([row, dict(row, seed=1, traffic_contacts=0, scenario_fault=False)], n_boot=10)
    assert summary["traffic_contacts"] == 1 and summary["scenario_faults"] == 1


def test_circular_ships_meeting_are_a_traffic_contact():
    text = CONTACT.format(second="constant", extra=", radius: 0.4 L").replace(
        "heading: 90, speed: 1}", "heading: 90, speed: 1, radius: 0.4 L}")
    w = World(loads(text, "contact-test-v1.yaml").sample(0))
    for _ in range(60):
        w.step(np.zeros(1))
    assert [(e.names, e.scenario_fault) for e in w.traffic_contacts] == [(("east", "north"), False)]


def test_the_agents_contacts_are_unchanged_by_traffic_safety_radii():
    # The safety radius belongs to the agents: traffic meets traffic hull to hull, an agent keeps its radius.
    text = CONTACT.format(second="constant", extra="").replace("termination: {max_steps: 60}",
                                                               "termination: {max_steps: 60, safety_radius: 2 L}")
    w = World(loads(text, "contact-test-v1.yaml").sample(0))
    assert w._safety_m.tolist() == [2 * L, 0.0, 0.0]
    for _ in range(60):
        w.step(np.zeros(1))
    assert len(w.traffic_contacts) == 1  # hull contact at the origin, not 2 L before it


# ---- the library -----------------------------------------------------------------------------------------------

def _avoiding_library():
    """Library scenarios where a fault can happen: an avoiding ship and at least one other scripted ship."""
    from marinetraffic import scenario

    out = []
    for s in scenario.library():
        inst = s.sample(s.eval_seeds[0] if s.is_random else 0)
        scripted = [v for v in inst.vessels if v.control != "agent"]
        if len(scripted) > 1 and any(v.control == "autopilot" and v.avoid for v in scripted):
            out.append(s)
    return out


def test_the_library_has_no_scenario_fault_episode():
    scenarios = _avoiding_library()
    assert {"channel-bend-v1", "harbour-entrance-v1"} <= {s.id for s in scenarios}
    policy = load_policy("los-pid")
    for s in scenarios:
        for seed in (s.eval_seeds[:2] if s.is_random else (0,)):
            rec = run_episode(s, policy, seed)
            assert not rec.scenario_fault, (s.id, seed, rec.traffic_contacts)


def test_a_follower_in_the_channel_bend_stays_off_land():
    """Issue 11: the follower of a channel bend had its hull on land in 79 of 238 samples.  Needs SB-MPC v2 with
    the chart (``avoid: true`` in format 2)."""
    pytest.importorskip("marinetraffic.gnc.sbmpc")
    from marinetraffic.sim import collision

    s = load("channel-bend-v1")
    for seed in s.eval_seeds[:2]:
        inst = s.sample(seed)
        assert traffic.land_aware_planner(inst)[1] is not None, "the sbmpc model plans with the chart"
        rec = run_episode(s, load_policy("los-pid"), seed)
        world = collision.CollisionWorld.from_scenario(inst)
        scripted = np.array([c == "autopilot" for c in rec.meta["vessels"]["controls"]])
        length = np.array(rec.meta["vessels"]["length_m"])
        beam = np.array(rec.meta["vessels"]["beam_m"])
        for t in range(rec.t_s.shape[0]):
            found = world.check(rec.position_m[t, :, 0], rec.position_m[t, :, 1], rec.heading_rad[t], length, beam,
                                active=rec.active[t] & scripted)
            assert not [c for c in found if c[2] in ("land", "boundary")], (seed, t)


def test_a_chart_is_built_once_per_static_world(monkeypatch):
    monkeypatch.setattr(traffic, "_CHARTS", {})  # other tests' worlds may have built these charts already
    built = []
    bend = load("channel-bend-v1")
    first, second = bend.sample(5000), bend.sample(5001)  # other traffic, the same banks
    harbour = load("harbour-entrance-v1").sample(5100)
    chart = traffic.chart_of(first, lambda inst: built.append(inst.seed) or object())
    assert traffic.chart_of(second, lambda inst: built.append(inst.seed) or object()) is chart
    other = traffic.chart_of(harbour, lambda inst: built.append(inst.seed) or object())
    assert other is not chart and built == [5000, 5100]
    assert traffic.static_world_key(first) == traffic.static_world_key(second) != traffic.static_world_key(harbour)


def test_a_pickled_world_with_every_model_continues_identically():
    import pickle

    text = HEAD_ON.format(version=2, hull="kcs", avoid=", avoid: {model: port-turn}") + """  - {name: v2, type: kcs,
     control: autopilot, avoid: true, position: [30, -3], heading: 180, speed: 1, route: [[-30, -3]]}
"""
    text = text.replace("termination: {max_steps: 400}\n", "") + "termination: {max_steps: 400}\n"
    w = World(loads(text, "traffic-test-v1.yaml").sample(0))
    _run(w, 30)
    clone = pickle.loads(pickle.dumps(w))
    a, _ = _run(w, 40)
    b, _ = _run(clone, 40)
    assert np.array_equal(a, b) and w._port_turn.open.any()
