"""The PPO trainer's course-alteration terms (baselines/ppo/colreg_shaping.py).  The port-alteration term
(``PortAlterationCharge``, ``PPOConfig.port_alteration_weight``): the course read from the observation follows the
ship's course in the world, only a port alteration beyond 5 deg from an encounter's onset course is charged, the
encounter is held while a neighbour closes and ends with the episode or the leg; the ppo-v5 config and mixture; the
compliance check.  The readily-apparent term (``ApparentAlterationCharge``): below, with config ppo-v11."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

import marinetraffic  # noqa: E402
from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.colreg_shaping import (APPARENT_ALTERATION_DEG, FREE_ALTERATION_RAD,  # noqa: E402
                                                        ApparentAlterationCharge, PortAlterationCharge,
                                                        closing_neighbour, course_to_leg)
from marinetraffic.baselines.ppo.compliance_check import summary  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402
from marinetraffic.evaluation.compliance import ComplianceParams  # noqa: E402
from marinetraffic.scenario import load  # noqa: E402

K = 2
W = len(NEIGHBOUR_NAMES)
FROM_STARBOARD = (15.0, 15.0, -1.0, -1.0, 0.5)  # crossing from starboard, heading to port: own ship gives way
FROM_PORT = (15.0, -15.0, -1.0, 1.0, 0.5)     # crossing from port: own ship stands on
OPENING = (15.0, 15.0, 1.0, 1.0, 0.5)         # moving away: not closing


def _obs(chi_e=0.0, d_c=0.0, d_wp=30.0, rows=()):
    o = np.zeros(len(OWN_NAMES) + K * W)
    for name, value in (("chi_e", chi_e), ("d_c", d_c), ("d_wp", d_wp), ("u", 1.0)):
        o[OWN_NAMES.index(name)] = value
    for slot, row in enumerate(rows):
        base = len(OWN_NAMES) + slot * W
        for name, value in zip(("x_rel", "y_rel", "vx_rel", "vy_rel", "size"), row):
            o[base + NEIGHBOUR_NAMES.index(name)] = value
        o[base + NEIGHBOUR_NAMES.index("present")] = 1.0
    return o[None]


class _Rudder:
    """A constant normalised rudder, as a Policy for the standard env."""
    name, version, privileged, observation, action = "rudder", "0", False, "neighbours", "continuous-normalised"

    def __init__(self, value):
        self.value = value

    def reset(self, seed=None):
        pass

    def act(self, observations, infos=None):
        return {a: np.array([self.value], dtype=np.float32) for a in observations}


@pytest.mark.parametrize("rudder", [-0.4, 0.3])
def test_the_observed_course_to_the_leg_follows_the_world_course(rudder):
    """crossing-give-way-v1's leg runs along +x from the origin: the course over ground relative to it is
    atan2(vy, vx) of the own ship; course_to_leg reads it from chi_e, d_c and d_wp within a tenth of a degree."""
    env = marinetraffic.parallel_env("crossing-give-way-v1", observation="neighbours",
                                     action="continuous-normalised")
    obs, _ = env.reset(seed=0)
    policy = _Rudder(rudder)
    worst, turned = 0.0, 0.0
    for _ in range(25):
        obs, *_ = env.step(policy.act(obs))
        vx, vy = env.world.velocity_mps[0]
        world = math.atan2(vy, vx)
        seen = float(course_to_leg(np.asarray(obs["own"])[None])[0])
        worst = max(worst, abs(seen - world))
        turned = max(turned, abs(world))
    assert turned > math.radians(10.0)  # the rudder turned the ship well off the leg
    assert worst < math.radians(0.1)


def test_only_a_port_alteration_beyond_five_degrees_from_the_onset_course_is_charged():
    term = PortAlterationCharge(1, 10.0)
    no_end = np.zeros(1, bool)
    assert term.step(_obs(chi_e=0.0, rows=[FROM_STARBOARD]), no_end)[0] == 0.0  # onset: course 0
    assert term.held[0]
    assert term.step(_obs(chi_e=math.radians(-4.0), rows=[FROM_STARBOARD]), no_end)[0] == 0.0  # within 5 deg
    assert term.step(_obs(chi_e=math.radians(30.0), rows=[FROM_STARBOARD]), no_end)[0] == 0.0  # starboard
    c = term.step(_obs(chi_e=math.radians(-15.0), rows=[FROM_STARBOARD]), no_end)[0]
    assert c == pytest.approx(10.0 * (math.radians(15.0) - FREE_ALTERATION_RAD))


def test_a_crossing_stand_on_ship_is_charged_too_and_an_encounter_is_held_while_a_neighbour_closes():
    term = PortAlterationCharge(2, 1.0)
    no_end = np.zeros(2, bool)
    # copy 0 stands on to a ship from port; copy 1 has only a ship moving away: no encounter
    term.step(np.concatenate([_obs(rows=[FROM_PORT]), _obs(rows=[OPENING])]), no_end)
    assert term.held.tolist() == [True, False]
    # the risk no longer persists (the give-way ship will pass 9.5 L off) but it still closes: held, charged
    passing = (15.0, -15.0, -1.5, 0.5, 0.5)  # DCPA 9.5 L: no risk, but closing
    assert closing_neighbour(_obs(rows=[passing]))[0]
    c = term.step(np.concatenate([_obs(chi_e=-0.5, rows=[passing]), _obs(chi_e=-0.5, rows=[OPENING])]), no_end)
    assert c[0] > 0.0 and c[1] == 0.0
    # nothing closes any more: the encounter is over, the same port course costs nothing
    c = term.step(np.concatenate([_obs(chi_e=-0.5, rows=[OPENING]), _obs(chi_e=-0.5)]), no_end)
    assert c.tolist() == [0.0, 0.0] and not term.held.any()


def test_a_held_encounter_ends_with_the_episode_and_with_the_leg():
    term = PortAlterationCharge(2, 1.0)
    term.step(np.concatenate([_obs(rows=[FROM_STARBOARD])] * 2), np.array([True, False]))
    assert term.held.tolist() == [False, True]  # copy 0's episode ended on that step
    # copy 1 reaches a waypoint: d_wp jumps up to the next leg's length, the course is now against that leg
    c = term.step(np.concatenate([_obs(d_wp=29.0), _obs(chi_e=-0.8, d_wp=40.0, rows=[OPENING])]),
                  np.zeros(2, bool))
    assert c.tolist() == [0.0, 0.0] and not term.held.any()


def test_a_bad_weight_is_refused_by_the_term_and_the_cli(tmp_path, capsys):
    with pytest.raises(ValueError, match="weight"):
        PortAlterationCharge(1, -1.0)
    assert cli_main(["--port-alteration-weight", "-2", "--out", str(tmp_path / "x")]) == 2
    assert "--port-alteration-weight" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


TINY = PPOConfig(name="ppo-alteration-test",
                 families=(fam.Family("crossing-give-way", "crossing-give-way-random-v1", 3),),
                 hidden=(8,), num_steps=8, total_steps=48, num_minibatches=2, update_epochs=1, checkpoint_every=100)


def _paired_steps(field: str, reference, rudder: float, steps: int = 40):
    """Step TINY's trainer without and with the term ``field`` (at ``reference``'s weight) on the same constant
    rudder; each step, the difference of their rewards is ``reference``'s charge on the live copies and the
    observations are the same.  Returns both trainers and the (steps, copies) charges."""
    plain = Trainer(TINY, seed=2)
    shaped = Trainer(dataclasses.replace(TINY, **{field: reference.weight}), seed=2)
    charges = []
    for _ in range(steps):
        actions = np.full((3, 1), rudder)
        o0, r0, te0, tr0, _, _ = plain._step_envs(actions)
        o1, r1, _, _, _, _ = shaped._step_envs(actions)
        np.testing.assert_array_equal(o0, o1)  # the term changes rewards only
        expected = reference.step(o0, te0 | tr0)
        live = ~(te0 | tr0)
        np.testing.assert_allclose((r0 - r1)[live], expected[live], atol=1e-9)
        charges.append(expected)
    return plain, shaped, np.array(charges)


def test_the_trainer_subtracts_the_term_and_logs_its_share():
    # a steady turn to port into the crossing
    plain, shaped, charges = _paired_steps("port_alteration_weight", PortAlterationCharge(3, 4.0), -0.6)
    charged = int((charges > 0).sum())
    assert charged > 0 and shaped.stats.alteration_steps == charged
    assert math.isnan(plain._row({}, 0, 0, 1)["port_alteration_share"])
    assert shaped._row({}, 0, 0, 120)["port_alteration_share"] == charged / 120


def test_ppo_v5_is_ppo_v4_with_the_mirrored_islands_and_the_term_which_is_off_by_default():
    assert PPOConfig().port_alteration_weight == 0.0
    assert all(c.port_alteration_weight == 0.0 for k, c in CONFIGS.items() if k not in ("ppo-v5", "ppo-v6", "ppo-v7",
                                                                                  "ppo-v8"))
    v5 = CONFIGS["ppo-v5"]
    assert v5.port_alteration_weight > 0.0
    assert dataclasses.replace(v5, name="ppo-v4", families=fam.MIXTURE_V4, port_alteration_weight=0.0) == \
        CONFIGS["ppo-v4"]
    assert PPOConfig.from_dict(v5.to_dict()) == v5
    assert fam.MIXTURE_V5[:-2] == fam.MIXTURE_V4[:-1]  # every other family keeps its index and so its seeds
    assert sum(f.num_envs for f in fam.MIXTURE_V5) == sum(f.num_envs for f in fam.MIXTURE_V4)


def test_the_mirrored_islands_are_islands_v1_reflected_across_the_route_axis():
    a, b = load(fam.Family("i", "islands-v1", 1).resolved()), load(fam.Family("m", "islands-mirrored-v1", 1).resolved())
    for seed in (0, 7, 123):
        ia, ib = a.sample(seed), b.sample(seed)
        assert len(ia.land) == len(ib.land) == 2
        for pa, pb in zip(ia.land, ib.land):
            va, vb = np.asarray(pa.vertices_m), np.asarray(pb.vertices_m)
            # the same x ranges; each vertex's y drawn in the negated range (the draws themselves differ)
            assert np.all(np.abs(va[:, 0] - vb[:, 0]) <= 1.0 * ia.reference_length_m + 1e-6)
            assert np.all(np.abs(va[:, 1] + vb[:, 1]) <= 1.0 * ia.reference_length_m + 1e-6)
        assert np.mean(np.asarray(ia.land[0].vertices_m)[:, 1]) < 0 < np.mean(np.asarray(ib.land[0].vertices_m)[:, 1])


def test_the_compliance_summary_counts_judged_encounters_and_failed_checks():
    fail = {"name": "15 no turn to port", "ok": False}
    rows = [{"end": "goal", "collision": False,
             "colreg": [{"situation": "crossing-give-way", "verdict": "violation", "checks": [fail]},
                        {"situation": "head-on", "verdict": "compliant", "checks": []},
                        {"situation": "undecided", "verdict": "not-judged", "checks": []}]},
            {"end": "collision", "collision": True, "colreg": []}]
    s = summary(rows)
    assert (s["agents"], s["goal"], s["collision"], s["judged"], s["compliant"]) == (2, 0.5, 0.5, 2, 1)
    assert s["by_situation"] == {"crossing-give-way": (0, 1), "head-on": (1, 1)}
    assert s["failed"] == {"15 no turn to port": 1}


class _Constant:
    """A batched stand-in for PPOPolicy: one constant rudder for every copy."""
    observation, action = "neighbours", "continuous-normalised"

    def __init__(self, value):
        self.value = value

    def actions(self, obs):
        return np.full((obs.shape[0], 1), self.value, dtype=np.float32)


def test_the_opening_turn_reads_the_side_the_ship_turns_to():
    from marinetraffic.baselines.ppo.evaluate import OPENING_TURN_RAD, opening_turns

    port = opening_turns(_Constant(-0.6), "crossing-give-way-random-v1", 4)
    starboard = opening_turns(_Constant(0.6), "crossing-give-way-random-v1", 4)
    ahead = opening_turns(_Constant(0.0), "crossing-give-way-random-v1", 4)
    assert np.all(port < -OPENING_TURN_RAD) and np.all(starboard > OPENING_TURN_RAD)
    assert np.all(np.abs(ahead) < np.radians(1.0))


# ---- the readily-apparent term (``ApparentAlterationCharge``, ``PPOConfig.apparent_alteration_weight``): a give-way
# encounter is charged in full at its onset and refunded as the alteration grows to 30 deg (to starboard in head-on
# and crossing give-way, either way when overtaking), never taken back, closed with the encounter, the leg or the
# episode; config ppo-v11 -----------------------------------------------------------------------------------------

SLOW_AHEAD = (10.0, 0.3, -0.6, 0.0, 0.5)  # a slower ship ahead on nearly the same course: own overtakes
NO_END = np.zeros(1, bool)


def _deg(d):
    return math.radians(d)


def test_the_onset_owes_the_weight_and_a_starboard_alteration_earns_it_back_up_to_30_deg():
    term = ApparentAlterationCharge(1, 10.0)
    assert term.step(_obs(rows=[FROM_STARBOARD]), NO_END)[0] == 10.0  # onset: owed in full
    assert term.held[0] and term.starboard_only[0]
    assert term.step(_obs(chi_e=_deg(-12.0), rows=[FROM_STARBOARD]), NO_END)[0] == 0.0  # to port: no refund
    assert term.step(_obs(chi_e=_deg(12.0), rows=[FROM_STARBOARD]), NO_END)[0] == pytest.approx(-4.0)
    assert term.step(_obs(chi_e=_deg(6.0), rows=[FROM_STARBOARD]), NO_END)[0] == 0.0  # back: nothing taken back
    assert term.step(_obs(chi_e=_deg(45.0), rows=[FROM_STARBOARD]), NO_END)[0] == pytest.approx(-6.0)  # to 30 deg
    assert term.step(_obs(chi_e=_deg(60.0), rows=[FROM_STARBOARD]), NO_END)[0] == 0.0  # beyond: nothing more
    assert term.credit[0] == 1.0
    assert APPARENT_ALTERATION_DEG == ComplianceParams().apparent_course_change_deg  # the judge's threshold


def test_an_encounter_costs_the_weight_times_its_shortfall_over_its_course():
    term = ApparentAlterationCharge(1, 10.0)
    total = sum(term.step(_obs(chi_e=_deg(a), rows=[FROM_STARBOARD]), NO_END)[0] for a in (0, 5, 15, 20, 9))
    assert total == pytest.approx(10.0 * (1.0 - 20.0 / 30.0))
    assert term.step(_obs(chi_e=_deg(9.0), rows=[OPENING]), NO_END)[0] == 0.0  # nothing closes: closed
    assert not term.held[0] and term.take_closed() == [pytest.approx(20.0 / 30.0)] and term.take_closed() == []


def test_a_larger_full_refund_alteration_spreads_the_refund_past_the_judges_30_deg():
    term = ApparentAlterationCharge(1, 9.0, alteration_deg=45.0)
    assert term.step(_obs(rows=[FROM_STARBOARD]), NO_END)[0] == 9.0
    assert term.step(_obs(chi_e=_deg(30.0), rows=[FROM_STARBOARD]), NO_END)[0] == pytest.approx(-6.0)  # 30 of 45
    assert term.step(_obs(chi_e=_deg(50.0), rows=[FROM_STARBOARD]), NO_END)[0] == pytest.approx(-3.0)  # the rest
    assert term.credit[0] == 1.0
    for bad in (0.0, -10.0, 91.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="apparent alteration"):
            ApparentAlterationCharge(1, 1.0, alteration_deg=bad)


def test_overtaking_counts_an_alteration_either_way():
    term = ApparentAlterationCharge(1, 3.0)
    assert term.step(_obs(rows=[SLOW_AHEAD]), NO_END)[0] == 3.0
    assert not term.starboard_only[0]
    assert term.step(_obs(chi_e=_deg(-30.0), rows=[SLOW_AHEAD]), NO_END)[0] == pytest.approx(-3.0)


def test_no_give_way_duty_no_charge_and_an_encounter_closes_with_the_episode_and_the_leg():
    term = ApparentAlterationCharge(3, 1.0)
    obs = np.concatenate([_obs(rows=[OPENING]), _obs(rows=[FROM_STARBOARD]), _obs(rows=[FROM_STARBOARD])])
    c = term.step(obs, np.array([False, True, False]))
    assert c.tolist() == [0.0, 1.0, 1.0] and term.held.tolist() == [False, False, True]  # copy 1's episode ended
    # copy 2 reaches a waypoint: d_wp jumps to the next leg's length; the encounter closes, a new onset is owed
    obs = np.concatenate([_obs(), _obs(), _obs(d_wp=40.0, rows=[FROM_STARBOARD])])
    assert term.step(obs, np.zeros(3, bool)).tolist() == [0.0, 0.0, 1.0]
    assert len(term.take_closed()) == 2


def test_a_bad_apparent_weight_is_refused_by_the_term_and_the_cli(tmp_path, capsys):
    with pytest.raises(ValueError, match="weight"):
        ApparentAlterationCharge(1, math.nan)
    assert cli_main(["--apparent-alteration-weight", "-1", "--out", str(tmp_path / "x")]) == 2
    assert "--apparent-alteration-weight" in capsys.readouterr().err
    for bad in ("0", "120", "nan"):
        assert cli_main(["--apparent-alteration-deg", bad, "--out", str(tmp_path / "x")]) == 2
        assert "--apparent-alteration-deg" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_the_trainer_subtracts_the_apparent_term_and_logs_the_closed_credits():
    reference = ApparentAlterationCharge(3, 4.0)
    # a steady turn to starboard into the crossing: onsets owed, then refunds
    plain, shaped, charges = _paired_steps("apparent_alteration_weight", reference, 0.6)
    assert (charges > 0).any() and (charges < 0).any()
    closed = reference.take_closed()
    assert closed and shaped.stats.apparent_credits == closed  # the encounters closed, with their credits
    assert math.isnan(plain._row({}, 0, 0, 1)["apparent_credit"])


def test_ppo_v11_is_ppo_v10_with_the_term_which_is_off_by_default():
    assert PPOConfig().apparent_alteration_weight == 0.0
    assert [k for k, c in CONFIGS.items() if c.apparent_alteration_weight > 0.0] == ["ppo-v11", "ppo-v12", "ppo-v13",
                                                                                        "ppo-v14"]
    assert all(c.apparent_alteration_deg == 30.0 for c in CONFIGS.values())
    v11 = CONFIGS["ppo-v11"]
    assert dataclasses.replace(v11, name="ppo-v10", apparent_alteration_weight=0.0) == CONFIGS["ppo-v10"]
    assert PPOConfig.from_dict(v11.to_dict()) == v11
