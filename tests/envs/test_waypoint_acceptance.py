"""Waypoint acceptance for agent ships (issue 11): a ship that misses a corner of a square by 2.5 L ends
"wandering" under the paper's rule and sails on to its goal under the along-track rule; the env's leg, rewards and
observations follow the world's leg in both."""

import math

import numpy as np
import pytest

from marinetraffic.envs.parallel import MarineTrafficEnv
from marinetraffic.scenario import loads

SQUARE = """format_version: {version}
id: square-miss-v1
description: a square route whose corners the ship misses
units: {{length: L}}
vessels:
  - {{name: own, type: kcs, control: agent, position: [0, 0], heading: 0 deg, speed: 1 U,
     route: [[20, 0], [20, 20], [0, 20]]}}
termination:
  {acceptance}time_limit: 150 L/U
"""

MISS_L = 2.5


def _env(version, acceptance=""):
    text = SQUARE.format(version=version, acceptance=f"waypoint_acceptance: {acceptance}\n  " if acceptance else "")
    return MarineTrafficEnv(loads(text, "square-miss-v1.yaml"), action="continuous")


def _offset_tracker(nav) -> np.ndarray:
    """Rudder (deg) of a LOS tracker that follows every intermediate leg 2.5 L to port of it (so it passes each
    corner 2.5 L away, as an avoider might) and heads straight for the destination on the last leg."""
    L = nav.length_m
    start, end = np.asarray(nav.leg_start_m), np.asarray(nav.leg_end_m)
    tangent = (end - start) / np.linalg.norm(end - start)
    port = np.array([tangent[1], -tangent[0]])  # x north, y east: port of a leg is its tangent turned left
    pos = np.asarray(nav.position_m)
    if len(nav.route_m) > 1:  # an intermediate leg
        offset_start = start + MISS_L * L * port
        along = float(np.dot(pos - offset_start, tangent))
        aim = offset_start + (along + 5.0 * L) * tangent
    else:
        aim = end
    psi_d = math.atan2(aim[1] - pos[1], aim[0] - pos[0])
    error = (psi_d - nav.heading_rad + math.pi) % (2.0 * math.pi) - math.pi
    rudder = math.degrees(2.0 * error - 2.0 * nav.r_radps * L / nav.design_speed_mps)
    return np.array([min(max(rudder, -35.0), 35.0)], dtype=np.float32)


def _episode(env):
    observations, infos = env.reset(seed=0)
    legs, closest, ending, rewards = [], [], None, []
    corner = np.array([20.0, 0.0]) * env.world.length_m[0]
    while env.agents:
        nav = infos["own"]["nav"]
        observations, r, _, _, infos = env.step({"own": _offset_tracker(nav)})
        legs.append(int(env.world.route_leg[0]))
        closest.append(float(np.linalg.norm(env.world.position_m[0] - corner)) / env.world.length_m[0])
        rewards.append(r["own"])
        ending = infos["own"]["end"]
    return ending, legs, min(closest), infos["own"]


@pytest.mark.parametrize("version, acceptance", [(1, ""), (2, "paper"), (1, "paper")])
def test_the_paper_rule_ends_wandering_at_a_missed_corner(version, acceptance):
    ending, legs, closest, _ = _episode(_env(version, acceptance))
    assert ending == "wandering"
    assert set(legs) == {0}  # never accepted the corner it missed
    assert closest > 2.0  # it missed it by about 2.5 L, outside the 0.5 L circle


@pytest.mark.parametrize("version, acceptance", [(2, ""), (2, "along-track"), (1, "along-track")])
def test_the_along_track_rule_switches_past_the_perpendicular_and_reaches_the_goal(version, acceptance):
    env = _env(version, acceptance)
    ending, legs, closest, info = _episode(env)
    assert ending == "goal"
    assert legs[0] == 0 and legs[-1] == 2 and sorted(set(legs)) == [0, 1, 2]
    assert np.all(np.diff(legs) >= 0)
    assert closest > 2.0  # the first corner was missed by more than 2 L and still accepted
    assert info["nav"].leg_index == 2


def test_rewards_and_observations_follow_the_new_leg():
    env = _env(2)
    observations, infos = env.reset(seed=0)
    L = env.world.length_m[0]
    while env.world.route_leg[0] == 0:
        observations, _, _, _, infos = env.step({"own": _offset_tracker(infos["own"]["nav"])})
    # Right after the switch the ship is about 2.5 L to port of leg 0's end, which starts leg 1 (heading east):
    # its cross-track error d_c (observation 0) and distance to the waypoint (observation 2) are leg 1's.
    nav = infos["own"]["nav"]
    np.testing.assert_allclose(nav.leg_end_m, [20.0 * L, 20.0 * L])
    pos = env.world.position_m[0] / L
    assert observations["own"][2] == pytest.approx(math.hypot(20.0 - pos[0], 20.0 - pos[1]), rel=1e-5)
    assert observations["own"][0] == pytest.approx(-(pos[0] - 20.0), abs=1e-5)  # north of an eastward leg: port
    terms = infos["own"]["reward_terms"]
    assert terms["r3"] == pytest.approx(-observations["own"][2] / 4.0, rel=1e-5)
