"""The PPO trainer's COLREG term (baselines/ppo/colreg_shaping.py, ``PPOConfig.port_turn_weight``): the situations
read from the ``neighbours`` observation agree with the judge's classifier on the world geometry, the charge falls
only on port turns under a give-way duty, the trainer subtracts it from the step reward, and the config/CLI."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from marinetraffic.baselines.ppo import families as fam  # noqa: E402
from marinetraffic.baselines.ppo.colreg_shaping import (give_way_duty, observed_situations,  # noqa: E402
                                                        port_turn_charge)
from marinetraffic.baselines.ppo.train import CONFIGS, PPOConfig, Trainer, cli_main  # noqa: E402
from marinetraffic.envs.observations import NEIGHBOUR_NAMES, OWN_NAMES  # noqa: E402
from marinetraffic.gnc import colregs  # noqa: E402

K = 2
W = len(NEIGHBOUR_NAMES)


def _obs(r=0.0, u=1.0, v=0.0, rows=()):
    """One neighbours observation (k = 2): own yaw rate r', velocity (u', v'); rows of
    (x_rel, y_rel, vx_rel, vy_rel, size), the rest padding."""
    o = np.zeros(len(OWN_NAMES) + K * W)
    o[OWN_NAMES.index("r")], o[OWN_NAMES.index("u")], o[OWN_NAMES.index("v")] = r, u, v
    for slot, row in enumerate(rows):
        base = len(OWN_NAMES) + slot * W
        for name, value in zip(("x_rel", "y_rel", "vx_rel", "vy_rel", "size"), row):
            o[base + NEIGHBOUR_NAMES.index(name)] = value
        o[base + NEIGHBOUR_NAMES.index("present")] = 1.0
    return o


HEAD_ON = (20.0, 0.0, -2.0, 0.0, 0.5)        # dead ahead on a reciprocal course
FROM_STARBOARD = (15.0, 15.0, -1.0, -1.0, 0.5)  # crossing from starboard, heading to port: own ship gives way
FROM_PORT = (15.0, -15.0, -1.0, 1.0, 0.5)     # crossing from port: own ship stands on
STATIC = (10.0, 0.0, -1.0, 0.0, 2.0)          # a fixed circle ahead (velocity minus the own ship's)


def test_the_observed_situations_are_the_classifiers_roles():
    obs = np.stack([_obs(rows=[HEAD_ON]), _obs(rows=[FROM_STARBOARD, FROM_PORT]), _obs(rows=[STATIC]), _obs()])
    codes = observed_situations(obs)
    assert codes.shape == (4, K)
    assert codes[0, 0] == colregs.HEAD_ON and codes[0, 1] == colregs.NONE  # padding
    assert codes[1, 0] == colregs.CROSSING_GIVE_WAY and codes[1, 1] == colregs.CROSSING_STAND_ON
    assert codes[2, 0] == colregs.NONE and codes[3].tolist() == [colregs.NONE] * K
    assert give_way_duty(obs).tolist() == [True, True, False, False]


def test_the_body_frame_reading_agrees_with_classify_pair_in_the_world_frame():
    """Random pairs in metres, x north / y east: the observation built as the neighbours kernel builds it
    (body frame, own L and U) gives the codes classify_pair gives on the world geometry (target heading = its
    course over ground, the term's stated reading)."""
    rng = np.random.default_rng(3)
    length, speed, n = 230.0, 12.0, 400
    psi = rng.uniform(-math.pi, math.pi, n)
    own_vel = speed * np.stack([np.cos(psi), np.sin(psi)], axis=1)
    pos_b = rng.uniform(-15, 15, (n, 2)) * length
    course_b = rng.uniform(-math.pi, math.pi, n)
    speed_b = rng.uniform(0.5, 1.5, n) * speed
    vel_b = speed_b[:, None] * np.stack([np.cos(course_b), np.sin(course_b)], axis=1)
    half_b = rng.choice([0.5, 0.8], n) * length
    ahead = slice(0, 60)  # a share of near head-on pairs: random geometry rarely lands in the 6-deg bands
    dist = rng.uniform(10, 30, 60) * length
    pos_b[ahead] = dist[:, None] * np.stack([np.cos(psi[ahead]), np.sin(psi[ahead])], axis=1)
    course_b[ahead] = psi[ahead] + math.pi + rng.uniform(-0.08, 0.08, 60)
    vel_b[ahead] = speed_b[ahead, None] * np.stack([np.cos(course_b[ahead]), np.sin(course_b[ahead])], axis=1)
    pair = colregs.classify_pair(np.zeros((n, 2)), own_vel, psi, pos_b, vel_b, course_b, length_a_m=length,
                                 speed_a_mps=speed, length_b_m=2 * half_b, speed_b_mps=speed_b)
    expected = pair.code_a
    persists = (pair.tcpa_s > 0) & ((pair.dcpa_m - 0.5 * length - half_b) / length < 4.0)  # compliance v2's test
    cs, sn = np.cos(psi), np.sin(psi)
    body = lambda x, y: (x * cs + y * sn, -x * sn + y * cs)  # noqa: E731  (the kernel's rotation)
    rx, ry = body(pos_b[:, 0], pos_b[:, 1])
    rvx, rvy = body(vel_b[:, 0] - own_vel[:, 0], vel_b[:, 1] - own_vel[:, 1])
    obs = np.stack([_obs(rows=[(rx[i] / length, ry[i] / length, rvx[i] / speed, rvy[i] / speed,
                                half_b[i] / length)]) for i in range(n)])
    got = observed_situations(obs)[:, 0]
    np.testing.assert_array_equal(got, expected)
    persisting = observed_situations(obs, persisting_only=True)[:, 0]
    np.testing.assert_array_equal(persisting, np.where(persists, expected, colregs.NONE))
    assert 0 < np.count_nonzero(persisting) < np.count_nonzero(expected)
    assert {colregs.HEAD_ON, colregs.CROSSING_GIVE_WAY, colregs.CROSSING_STAND_ON} <= set(expected.tolist())


def test_the_duty_ends_once_the_predicted_clearance_reaches_the_preferred_passing_distance():
    # FROM_STARBOARD moved 4.9 / 5.1 L across its relative track: DCPA 4.9 / 5.1 L, predicted clearance 3.9 / 4.1 L
    # (less both half lengths), both inside the classifier's 8 L gate
    side = np.array([1.0, -1.0]) / math.sqrt(2.0)
    rows = [(*(np.array([15.0, 15.0]) + d * side), -1.0, -1.0, 0.5) for d in (4.9, 5.1)]
    obs = np.stack([_obs(r=-0.3, rows=[row]) for row in rows])
    assert observed_situations(obs)[:, 0].tolist() == [colregs.CROSSING_GIVE_WAY] * 2
    assert observed_situations(obs, persisting_only=True)[:, 0].tolist() == [colregs.CROSSING_GIVE_WAY, colregs.NONE]
    np.testing.assert_allclose(port_turn_charge(obs, 10.0), [3.0, 0.0])


def test_only_a_port_turn_under_a_give_way_duty_is_charged():
    obs = np.stack([_obs(r=-0.4, rows=[HEAD_ON]), _obs(r=0.4, rows=[HEAD_ON]), _obs(r=-0.4, rows=[FROM_PORT]),
                    _obs(r=-0.2, rows=[FROM_PORT, FROM_STARBOARD]), _obs(r=-0.4, rows=[STATIC]), _obs(r=-0.4)])
    np.testing.assert_allclose(port_turn_charge(obs, 5.0), [2.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(port_turn_charge(obs, 0.0), 0.0)
    with pytest.raises(ValueError, match="neighbours observation"):
        port_turn_charge(np.zeros((1, 9)), 1.0)


TINY = PPOConfig(name="ppo-colreg-test", families=(fam.Family("crossing-give-way", "crossing-give-way-random-v1", 3),),
                 hidden=(8,), num_steps=8, total_steps=48, num_minibatches=2, update_epochs=1, checkpoint_every=100)


def test_the_trainer_charges_the_port_turn_term_on_the_step_reward():
    weight = 3.0
    plain = Trainer(dataclasses.replace(TINY, log_give_way=True), seed=2)  # logs the duty without the term
    shaped = Trainer(dataclasses.replace(TINY, port_turn_weight=weight), seed=2)
    charged = 0
    for t in range(80):
        actions = np.full((3, 1), -1.0 if t % 20 < 10 else 0.5)  # swing to port and back
        o0, r0, te0, tr0, _, ended0 = plain._step_envs(actions)
        o1, r1, te1, tr1, _, ended1 = shaped._step_envs(actions)
        np.testing.assert_array_equal(o0, o1)  # the term changes rewards only
        live = ~(te0 | tr0)
        expected = port_turn_charge(o0, weight)
        np.testing.assert_allclose((r0 - r1)[live], expected[live], atol=1e-9)
        charged += int((expected[live] > 0).sum())
        assert ended0 == ended1
    assert charged > 0  # the give-way encounters were seen while turning to port
    assert plain.stats.duty_steps == shaped.stats.duty_steps > 0


def test_the_colregs_config_adds_only_the_port_turn_term_and_is_off_by_default():
    assert PPOConfig().port_turn_weight == 0.0 and CONFIGS["ppo-clearance"].port_turn_weight == 0.0
    shaped = CONFIGS["ppo-colregs"]
    assert shaped.port_turn_weight > 0.0
    assert dataclasses.replace(shaped, name="ppo-clearance", port_turn_weight=0.0) == CONFIGS["ppo-clearance"]
    assert PPOConfig.from_dict(shaped.to_dict()) == shaped


def test_a_bad_port_turn_weight_is_refused(tmp_path, capsys):
    assert cli_main(["--port-turn-weight", "nan", "--out", str(tmp_path / "x")]) == 2
    assert "--port-turn-weight" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
