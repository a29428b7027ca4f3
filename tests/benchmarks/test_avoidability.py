"""benchmarks/avoidability.py and its plan search (marinetraffic.baselines.plan_search): the search wins what holding
course loses, and never wins the unwinnable."""

from __future__ import annotations

import runpy
from pathlib import Path

import numpy as np
import pytest

from marinetraffic.baselines import plan_search as ps

AV = runpy.run_path(str(Path(__file__).resolve().parents[2] / "benchmarks" / "avoidability.py"))

HEADER = """format_version: 2
id: {id}
description: "avoidability test scenario"
vessels:
  - name: own
    type: kcs
    control: agent
    position: [0 L, 0 L]
    heading: 0 deg
    speed: 1 U
    route: [[{dest} L, 0 L]]
"""
FOOTER = """termination:
  waypoint_acceptance: paper
  max_steps: 160
"""

# A 1 L circle on the line half way to a destination 12 L ahead: holding course (and steering straight for the
# destination) hits it; turning away for a while and coming back does not.
BLOCKED = HEADER.format(id="blocked-v1", dest=12) + """obstacles:
  - circle: {centre: [6 L, 0 L], radius: 1 L}
""" + FOOTER

# A 1 L circle 3 L ahead coming straight at the ship at 1.67 U: 1.5 L of water between bow and circle closes in
# about 0.6 L/U (two decisions), far too soon for any rudder to move the ship aside.
RAMMED = HEADER.format(id="rammed-v1", dest=12) + """  - name: ram
    type: kcs
    control: constant
    position: [3 L, 0 L]
    heading: 180 deg
    speed: 1.67 U
    radius: 1 L
""" + FOOTER

# Free water, but the destination is 60 L away and the time limit is 48 L/U.
FAR = HEADER.format(id="far-v1", dest=60) + FOOTER


def _scenario(tmp_path, text, name):
    path = tmp_path / f"{name}-v1.yaml"  # the loader wants the file named by the id
    path.write_text(text)
    return str(path)


def test_steering_turns_towards_the_waypoint():
    # chi_e > 0: the course is to starboard of the waypoint's bearing, so the rudder goes to port (negative).
    obs = np.zeros((3, 9), dtype=np.float32)
    obs[:, 1] = [0.4, -0.4, 0.0]
    kind = np.full(3, ps.STEER, dtype=np.int8)
    frac = ps.rudder_fractions(obs, kind, np.zeros(3))
    assert frac[0] < 0 < frac[1] and frac[2] == 0.0
    assert list(ps.actions_for(np.array([-1.0, -0.5, 0.1, 0.6, 1.0]), "paper")) == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("action", [None, "continuous-normalised"])
def test_search_wins_an_episode_that_holding_course_loses(tmp_path, action):
    scenario = _scenario(tmp_path, BLOCKED, "blocked")
    search = ps.Search(scenario, batch=160, rounds=2, cpu_budget_s=1e9, action_mode=action)
    assert search.action_mode == (action or "paper")
    hold = ps.structured_plans(search.horizon).take([0, 1])  # hold course, steer for the destination
    assert hold.label == ["hold course", "steer for the destination"]
    from marinetraffic.envs import rewards as rw
    from marinetraffic.envs.vector import MarineTrafficVectorEnv

    env = MarineTrafficVectorEnv(scenario, 2, pool_size=1, **({"action": action} if action else {}))
    out = ps.fly(env, 0, hold, search.action_mode)
    assert list(out.end) == [rw.CODE_COLLISION, rw.CODE_COLLISION]
    result = search.run(0)
    assert result.won and result.plan not in hold.label
    assert result.ends["goal"] >= 1
    assert AV["verify"](scenario, result, search.action_mode)  # the standard env agrees


def test_an_inevitable_collision_is_not_won(tmp_path):
    scenario = _scenario(tmp_path, RAMMED, "rammed")
    search = ps.Search(scenario, batch=160, rounds=2, cpu_budget_s=1e9)
    result = search.run(0)
    assert not result.won and result.plan is None
    assert result.ends["collision"] == result.candidates == 2 * 160
    assert AV["classify"](result) == "collision-at-start"
    assert "hit ram (1.67 U, radius 1.00 L" in AV["describe_lost"](scenario, result, search.action_mode)
    again = search.run(0)  # seeded: the same candidates, the same endings
    assert again.ends == result.ends and again.best_closest_L == result.best_closest_L


def test_a_destination_beyond_the_time_limit_is_out_of_reach(tmp_path):
    scenario = _scenario(tmp_path, FAR, "far")
    result = ps.Search(scenario, batch=160, rounds=1, cpu_budget_s=1e9).run(0)
    assert not result.won and result.ends["collision"] == 0 and result.ends["time_limit"] == 160
    assert AV["classify"](result) == "out-of-reach"


def test_the_table_counts_seeds():
    row = {"scenario": "x-v1", "seeds": "1..4", "n": 4, "won": 3, "union": 3, "policies": {"los-pid": 1},
           "lost_classes": {"collision": 1}}
    text = AV["table"]([row])
    assert "| `x-v1` | 1..4 (4) | **75.0%** (3) | 75.0% (3) | 25.0% (1) | collision 1 |" in text


def test_other_action_modes_are_refused():
    with pytest.raises(ValueError, match="paper"):
        ps.actions_for(np.zeros(2), "rudder+speed")


def test_a_policy_s_losses_are_split_by_what_winning_them_needed():
    def res(seed, won, plan):
        return ps.SeedResult(seed=seed, won=won, plan=plan, candidates=1, rounds=1, cpu_s=0.0, cut=False,
                                ends={}, latest_collision_step=None, best_closest_L=0.0)

    results = [res(1, True, "steer for the destination"), res(2, True, "offset +30 deg for 8 steps"),
               res(3, True, "refined"), res(4, False, None), res(5, True, "steer for the destination")]
    assert AV["_losses"]({5}, results) == {"steer for the destination": 1, "a manoeuvre": 2, "no plan": 1}
