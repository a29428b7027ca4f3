"""The PPO trainer's readily-apparent term (baselines/ppo/colreg_shaping.py ``ApparentAlterationCharge``,
``PPOConfig.apparent_alteration_weight``): a give-way encounter is charged in full at its onset and refunded as the
alteration grows to 30 deg (to starboard in head-on and crossing give-way, either way when overtaking), never
taken back, closed with the encounter, the leg or the episode; the trainer subtracts it; config ppo-v11."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.colreg_shaping import APPARENT_ALTERATION_RAD, ApparentAlterationCharge  # noqa: E402
from marinetraffic.baselines.ppo.train import CONFIGS, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402

K = 2
W = len(NEIGHBOUR_NAMES)
FROM_STARBOARD = (15.0, 15.0, -1.0, -1.0, 0.5)  # crossing from starboard: the own ship gives way
SLOW_AHEAD = (10.0, 0.3, -0.6, 0.0, 0.5)        # a slower ship ahead on nearly the same course: own overtakes
OPENING = (15.0, 15.0, 1.0, 1.0, 0.5)           # moving away: not closing
NO_END = np.zeros(1, bool)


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
    assert term.credit[0] == 1.0 and APPARENT_ALTERATION_RAD == pytest.approx(_deg(30.0))


def test_an_encounter_costs_the_weight_times_its_shortfall_over_its_course():
    term = ApparentAlterationCharge(1, 10.0)
    total = sum(term.step(_obs(chi_e=_deg(a), rows=[FROM_STARBOARD]), NO_END)[0] for a in (0, 5, 15, 20, 9))
    assert total == pytest.approx(10.0 * (1.0 - 20.0 / 30.0))
    assert term.step(_obs(chi_e=_deg(9.0), rows=[OPENING]), NO_END)[0] == 0.0  # nothing closes: closed
    assert not term.held[0] and term.take_closed() == [pytest.approx(20.0 / 30.0)] and term.take_closed() == []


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


def test_a_bad_weight_is_refused_by_the_term_and_the_cli(tmp_path, capsys):
    with pytest.raises(ValueError, match="weight"):
        ApparentAlterationCharge(1, math.nan)
    assert cli_main(["--apparent-alteration-weight", "-1", "--out", str(tmp_path / "x")]) == 2
    assert "--apparent-alteration-weight" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


TINY = PPOConfig(name="ppo-apparent-test",
                 families=(fam.Family("crossing-give-way", "crossing-give-way-random-v1", 3),),
                 hidden=(8,), num_steps=8, total_steps=48, num_minibatches=2, update_epochs=1, checkpoint_every=100)


def test_the_trainer_subtracts_the_term_and_logs_the_closed_credits():
    weight = 4.0
    plain = Trainer(TINY, seed=2)
    shaped = Trainer(dataclasses.replace(TINY, apparent_alteration_weight=weight), seed=2)
    reference = ApparentAlterationCharge(3, weight)
    onsets = refunds = 0
    for t in range(40):
        actions = np.full((3, 1), 0.6)  # a steady turn to starboard into the crossing
        o0, r0, te0, tr0, _, _ = plain._step_envs(actions)
        o1, r1, te1, tr1, _, _ = shaped._step_envs(actions)
        np.testing.assert_array_equal(o0, o1)  # the term changes rewards only
        expected = reference.step(o0, te0 | tr0)
        live = ~(te0 | tr0)
        np.testing.assert_allclose((r0 - r1)[live], expected[live], atol=1e-9)
        onsets += int((expected > 0).sum())
        refunds += int((expected < 0).sum())
    assert onsets > 0 and refunds > 0
    closed = reference.take_closed()
    assert closed and shaped.stats.apparent_credits == closed  # the encounters closed, with their credits
    assert math.isnan(plain._row({}, 0, 0, 1)["apparent_credit"])


def test_ppo_v11_is_ppo_v10_with_the_term_which_is_off_by_default():
    assert PPOConfig().apparent_alteration_weight == 0.0
    assert [k for k, c in CONFIGS.items() if c.apparent_alteration_weight > 0.0] == ["ppo-v11"]
    v11 = CONFIGS["ppo-v11"]
    assert dataclasses.replace(v11, name="ppo-v10", apparent_alteration_weight=0.0) == CONFIGS["ppo-v10"]
    assert PPOConfig.from_dict(v11.to_dict()) == v11
