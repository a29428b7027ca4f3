"""COLREG classification version 2 (marinetraffic.gnc.colregs): the pair rule, its consistency over random
geometries, Rule 13 by the stern sector alone, the head-on and Rule 14(c) doubt bands, undecided pairs, the Imazu
labels, and the legacy sector test the SB-MPC plans with."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from marinetraffic import geometry
from marinetraffic.gnc import colregs
from marinetraffic.gnc.colregs import ColregParams, Situation
from marinetraffic.sim.vessels import KCS

L, U = KCS.length_m, KCS.design_speed_mps
S = Situation
HO, GW, SO, OT = S.HEAD_ON, S.CROSSING_GIVE_WAY, S.CROSSING_STAND_ON, S.OVERTAKING

# reference/guidance_colregs.md, "The Imazu problem" (Sawada, Sato & Majima 2021, Table 4): targets as
# (X NM, Y NM, heading deg, speed in own-ship speeds) and own ship's role per target at t = 0.
IMAZU = {
    1: ([(6.000, 0.000, 180, 1)], [HO]),
    2: ([(0.000, 6.000, -90, 1)], [GW]),
    3: ([(-4.200, 0.000, 0, 0.7)], [OT]),
    4: ([(-4.243, -4.243, 45, 1)], [SO]),
    5: ([(6.000, 0.000, 180, 1), (0.000, 6.000, -90, 1)], [HO, GW]),
    6: ([(-5.909, 1.042, -10, 1), (-4.243, 4.243, -45, 1)], [GW, GW]),
    7: ([(-4.200, 0.000, 0, 0.7), (-4.243, 4.243, -45, 1)], [OT, GW]),
    8: ([(6.000, 0.000, 180, 1), (0.000, 6.000, -90, 1)], [HO, GW]),
    9: ([(-5.196, 3.000, -30, 1), (0.000, 6.000, -90, 1)], [GW, GW]),
    10: ([(0.000, 6.000, -90, 1), (-5.796, -1.553, 15, 1)], [GW, SO]),
    11: ([(0.000, -6.000, 90, 1), (-5.196, 3.000, -30, 1)], [SO, GW]),
    12: ([(-4.243, 4.243, -45, 1), (-5.909, 1.042, -10, 1)], [GW, GW]),
    13: ([(6.000, 0.000, 180, 1), (-5.909, -1.042, 10, 1), (-4.243, -4.243, 45, 1)], [HO, SO, SO]),
    14: ([(-5.909, 1.042, -10, 1), (-4.243, 4.243, -45, 1), (0.000, 6.000, -90, 1)], [GW, GW, GW]),
    15: ([(-4.200, 0.000, 0, 0.7), (-4.243, 4.243, -45, 1), (0.000, 6.000, -90, 1)], [OT, GW, GW]),
    16: ([(-2.970, -2.970, 45, 0.7), (0.000, -6.000, 90, 1), (0.000, 6.000, -90, 1)], [SO, SO, GW]),
    17: ([(-4.200, 0.000, 0, 0.7), (-5.909, -1.042, 10, 1), (-4.243, 4.243, -45, 1)], [OT, SO, GW]),
    18: ([(4.243, 4.243, -135, 1), (-5.796, 1.553, -15, 1), (-5.196, 3.000, -30, 1)], [GW, GW, GW]),
    19: ([(-5.796, -1.553, 15, 1), (-5.796, 1.553, -15, 1), (4.243, 4.243, -135, 1)], [SO, GW, GW]),
    20: ([(-4.200, 0.000, 0, 0.7), (-5.796, 1.553, -15, 1), (0.000, 6.000, -90, 1)], [OT, GW, GW]),
    21: ([(-5.796, 1.553, -15, 1), (-5.796, -1.553, 15, 1), (0.000, 6.000, -90, 1)], [GW, SO, GW]),
    22: ([(-4.200, 0.000, 0, 0.7), (-4.243, 4.243, -45, 1), (0.000, 6.000, -90, 1)], [OT, GW, GW]),
}
OWN_POS = np.array([-48.0 * L, 0.0])
OWN_VEL = np.array([U, 0.0])


def _targets(rows, mirror=False):
    sign = -1.0 if mirror else 1.0
    pos = np.array([[8.0 * x * L, sign * 8.0 * y * L] for x, y, _, _ in rows])
    psi = np.array([sign * math.radians(h) for _, _, h, _ in rows])
    vel = np.column_stack([[s * U for *_, s in rows] * np.cos(psi), [s * U for *_, s in rows] * np.sin(psi)])
    return pos, vel, psi


def _classify(pos, vel, psi, params=colregs.DEFAULT_PARAMS):
    return colregs.classify_many(OWN_POS, OWN_VEL, 0.0, pos, vel, psi, length_m=L, speed_mps=U, params=params)


@pytest.mark.parametrize("case", sorted(IMAZU))
def test_imazu_cases_classify_to_the_reference_labels(case):
    rows, labels = IMAZU[case]
    enc = _classify(*_targets(rows))
    assert enc.situations == labels
    assert not enc.doubt.any()
    assert np.all(enc.dcpa_m < 0.05 * L)
    np.testing.assert_allclose(enc.tcpa_s, 48.0 * L / U, rtol=2e-3)
    assert enc.params_version == "2"


@pytest.mark.parametrize("case", sorted(IMAZU))
def test_imazu_mirror_image_swaps_give_way_and_stand_on(case):
    rows, labels = IMAZU[case]
    enc = _classify(*_targets(rows, mirror=True))
    assert enc.situations == [colregs.complement(s) if s in (GW, SO) else s for s in labels]


@pytest.mark.parametrize("case", sorted(IMAZU))
def test_imazu_targets_see_the_complementary_role(case):
    rows, labels = IMAZU[case]
    pos, vel, psi = _targets(rows)
    for k, label in enumerate(labels):
        seen = colregs.classify(pos[k], vel[k], psi[k], OWN_POS, OWN_VEL, 0.0, length_m=L, speed_mps=U)
        assert seen.situation == colregs.complement(label)


def test_imazu_18_is_crossing_outside_both_head_on_bands():
    # 22.5 deg off each other's bow (two points): outside the 6 deg band and the 11.25 deg doubt band.
    enc = _classify(*_targets(IMAZU[18][0]))
    assert math.degrees(enc.theta_t_rad[0]) == pytest.approx(22.5, abs=0.01)
    assert enc.situations[0] == GW and not enc.doubt[0]
    # Bearings alone would make it head-on with a 22.5 deg band (v1 with wide sectors did); the courses are 45 deg
    # off reciprocal, so v2 keeps it a crossing even then.
    wide = ColregParams(version="test-wide", head_on_half_width_deg=22.6, doubt_half_width_deg=22.6)
    assert _classify(*_targets(IMAZU[18][0]), params=wide).situations[0] == GW


def _ship(x_L, y_L, psi_deg, speed_U):
    psi = math.radians(psi_deg)
    return np.array([x_L * L, y_L * L]), speed_U * U * np.array([math.cos(psi), math.sin(psi)]), psi


def _pair(a, b, params=colregs.DEFAULT_PARAMS, la=L, lb=L):
    p = colregs.classify_pair(a[0], a[1], a[2], b[0], b[1], b[2], length_a_m=la, speed_a_mps=U, length_b_m=lb,
                              speed_b_mps=U, params=params)
    return colregs.SITUATIONS[int(p.code_a[0])], colregs.SITUATIONS[int(p.code_b[0])], bool(p.doubt[0])


def _meeting(own_psi_deg, own_U, tgt_psi_deg, tgt_U, bearing_deg, t_nd=20.0):
    """Own ship at the origin; the target placed so both reach the same point after t_nd L/U, unless the bearing
    is given: then the target is placed on that relative bearing at the range that makes the two meet."""
    own = _ship(0.0, 0.0, own_psi_deg, own_U)
    tgt_v = _ship(0.0, 0.0, tgt_psi_deg, tgt_U)[1]
    meet = own[1] * t_nd * L / U
    pos = meet - tgt_v * t_nd * L / U
    return own, (pos, tgt_v, math.radians(tgt_psi_deg))


def test_consistency_over_random_geometries():
    survey = colregs.consistency_survey(4000, seed=7)
    assert survey.pairs == 4000 and survey.risky > 2000  # the generator aims most pairs at each other
    assert survey.inconsistent == 0
    assert 0 < survey.undecided < 0.2 * survey.risky
    assert survey.undecided_share == pytest.approx(survey.undecided / survey.risky)
    assert all(survey.by_situation[s.value] > 0 for s in colregs.SITUATIONS[1:])
    # the two sides of every pair, computed independently, are complementary
    g = colregs.random_pairs(500, 3, L, U)
    ab = colregs.classify_pair(**g)
    assert np.array_equal(ab.code_b, colregs.COMPLEMENT_CODE[ab.code_a])


def test_rule_13_by_the_stern_sector_alone_whatever_the_speeds():
    # A slower ship 30 deg abaft the target's port beam (bearing 240 deg from the target), closing on a crossing
    # course: it comes up from more than 22.5 deg abaft the beam, so it is overtaking (v1 told it to stand on).
    tgt = _ship(0.0, 0.0, 0.0, 0.5)
    b = math.radians(240.0)
    own_pos = 6 * L * np.array([math.cos(b), math.sin(b)])
    own_vel = (tgt[1] * 12 * L / U - own_pos) / (12 * L / U)
    own = (own_pos, own_vel, geometry.bearing(own_vel[0], own_vel[1]))
    assert _pair(own, tgt)[:2] == (OT, S.BEING_OVERTAKEN)
    # A faster target coming up from abaft own beam: the target overtakes, own ship stands on (v1: give way).
    own, tgt = _meeting(0.0, 0.6, 20.0, 1.2, None)
    assert math.degrees(colregs.classify(*own, *tgt, length_m=L, speed_mps=U).theta_t_rad) > 112.5
    assert _pair(own, tgt)[:2] == (S.BEING_OVERTAKEN, OT)


def test_both_in_each_others_stern_sector_is_undecided():
    # Stern to stern, closing by drift: velocities opposite to the headings.
    a = (np.zeros(2), np.array([-0.3 * U, 0.0]), 0.0)
    b = (np.array([-10 * L, 0.5 * L]), np.array([0.3 * U, 0.0]), math.pi)
    assert _pair(a, b) == (S.UNDECIDED, S.UNDECIDED, False)


@pytest.mark.parametrize("course_off, expect, doubt", [(0.0, HO, False), (5.0, HO, False), (8.0, HO, True),
                                                       (11.0, HO, True), (14.0, GW, False)])
def test_head_on_band_and_the_rule_14c_doubt_band(course_off, expect, doubt):
    # Meeting at equal speeds on courses course_off off reciprocal: own ship sees the target course_off / 2 on its
    # starboard bow, the target sees own ship course_off / 2 on its port bow.  The largest of the three angles is
    # the course difference: head-on to 6 deg, in doubt to 11.25 deg, then a crossing (own ship gives way).
    own, tgt = _meeting(0.0, 1.0, 180.0 + course_off, 1.0, None)
    assert _pair(own, tgt) == (expect, colregs.complement(expect), doubt)


def test_head_on_needs_reciprocal_courses_not_only_bearings():
    # Both bearings near 0 deg but courses 20 deg off reciprocal is impossible for a closing pair far apart;
    # what v1 admitted was 10 deg off reciprocal with both bearings at 5 deg.  Here: bearings 5 deg each side.
    own = _ship(0.0, 0.0, 0.0, 1.0)
    tgt_pos = 20 * L * np.array([math.cos(math.radians(5.0)), math.sin(math.radians(5.0))])
    psi_t = math.radians(180.0 + 5.0 + 5.0)  # own ship 5 deg on the target's port bow -> 10 deg off reciprocal
    tgt = (tgt_pos, U * np.array([math.cos(psi_t), math.sin(psi_t)]), psi_t)
    a, b, d = _pair(own, tgt)
    assert (a, b, d) == (HO, HO, True)  # outside the 6 deg band (10 deg off reciprocal), inside the doubt band
    narrow = ColregParams(version="x", doubt_half_width_deg=6.0)
    assert _pair(own, tgt, narrow)[:2] == (GW, SO)  # target on own starboard bow, own ship on its port bow


def test_crossing_give_way_is_the_ship_with_the_other_to_starboard():
    own, tgt = _meeting(0.0, 1.0, -90.0, 1.0, None)  # target from the starboard side heading west
    assert _pair(own, tgt) == (GW, SO, False)
    assert _pair(tgt, own) == (SO, GW, False)


def test_both_or_neither_with_the_other_to_starboard_is_undecided():
    # Reciprocal courses, each 30 deg on the other's starboard bow, 8 L apart: a starboard-to-starboard passing
    # at 4 L that the head-on rule (bearings 30 deg off the bow) does not cover.
    own = _ship(0.0, 0.0, 0.0, 1.0)
    b = math.radians(30.0)
    tgt = (8 * L * np.array([math.cos(b), math.sin(b)]), np.array([-U, 0.0]), math.pi)
    p = colregs.classify_pair(*own, *tgt, length_a_m=L, speed_a_mps=U, length_b_m=L, speed_b_mps=U)
    assert p.risk[0]
    assert math.degrees(p.theta_ab_rad[0]) == pytest.approx(30.0)
    assert math.degrees(p.theta_ba_rad[0]) == pytest.approx(30.0)
    assert _pair(own, tgt)[:2] == (S.UNDECIDED, S.UNDECIDED)
    # neither: each sees the other on its port side (mirror image)
    m = lambda s: (s[0] * [1, -1], s[1] * [1, -1], -s[2])  # noqa: E731
    assert _pair(m(own), m(tgt))[:2] == (S.UNDECIDED, S.UNDECIDED)


@pytest.mark.parametrize("eps", [1e-12, -1e-12, 0.0])
def test_dead_ahead_crossing_does_not_flip_through_rounding(eps):
    # A slow target dead ahead (bearing off by +-1e-12 rad) crossing from port to starboard: it has own ship on its
    # starboard beam and gives way; dead ahead is neither side for own ship, which stands on.
    own = (np.zeros(2), np.array([0.5 * U, 0.0]), 0.0)
    target = (np.array([10 * L * math.cos(eps), 10 * L * math.sin(eps)]), np.array([0.0, 0.5 * U]), math.pi / 2)
    assert _pair(own, target)[:2] == (SO, GW)
    # Without the tolerance, +1e-12 rad reads as starboard: both have the other to starboard, undecided.
    bare = ColregParams(version="x", wrap_tolerance_deg=0.0)
    assert _pair(own, target, bare)[:2] == ((S.UNDECIDED, S.UNDECIDED) if eps > 0 else (SO, GW))


@pytest.mark.parametrize("eps", [1e-12, -1e-12, 0.0])
def test_dead_astern_overtaking(eps):
    ahead = _ship(10 * math.cos(eps), 10 * math.sin(eps), 0.0, 0.5)
    behind = _ship(0.0, 0.0, 0.0, 1.0)
    assert _pair(behind, ahead)[:2] == (OT, S.BEING_OVERTAKEN)


def test_no_risk_is_none_and_the_gate_uses_the_larger_ships_units():
    own = _ship(0.0, 0.0, 0.0, 1.0)
    assert _pair(own, _ship(20, 0.0, 0.0, 1.5))[0] == S.NONE  # faster ahead: diverging
    assert _pair(own, _ship(20, 9, 180.0, 1.0))[0] == S.NONE  # DCPA 9 L > 8 L
    # DCPA 7 L: risk; reciprocal courses 19 deg off each other's starboard bow: passing starboard to starboard,
    # which no rule settles
    assert _pair(own, _ship(20, 7, 180.0, 1.0))[0] == S.UNDECIDED
    assert _pair(own, _ship(-5, 0.0, 180.0, 1.0))[0] == S.NONE  # passed
    # A small own ship (L/2) and a KCS: 6 L (of KCS) DCPA is 12 own lengths, inside the gate of the pair (KCS).
    small = _pair(own, _ship(20, 6, 180.0, 1.0), la=0.5 * L, lb=L)
    assert small[0] == S.UNDECIDED and _pair(_ship(20, 6, 180.0, 1.0), own, la=L, lb=0.5 * L)[0] == S.UNDECIDED
    assert _pair(own, _ship(20, 6, 180.0, 1.0), la=0.5 * L, lb=0.5 * L)[0] == S.NONE  # 12 L of the pair's L/2
    length, time = colregs.pair_units(100.0, 5.0, 200.0, 8.0)
    assert (float(length), float(time)) == (200.0, 25.0)
    assert tuple(map(float, colregs.pair_units(200.0, 8.0, 100.0, 5.0))) == (200.0, 25.0)
    assert tuple(map(float, colregs.pair_units(200.0, 8.0, 200.0, 5.0))) == (200.0, 40.0)


angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(st.floats(1.0, 70.0), st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), angle, angle, st.floats(0.1, 2.0),
       st.floats(0.0, 2.0), angle)
def test_mirror_and_rotation_on_random_encounters(meet_nd, miss_x, miss_y, psi_o, psi_t, v_o, v_t, rot):
    own = _ship(0.0, 0.0, math.degrees(psi_o), v_o)
    t = meet_nd * L / U
    x, y = ((own[1] - v_t * U * np.array([math.cos(psi_t), math.sin(psi_t)])) * t) / L + [miss_x, miss_y]
    target = _ship(x, y, math.degrees(psi_t), v_t)
    p = colregs.classify_pair(*own, *target, length_a_m=L, speed_a_mps=U, length_b_m=L, speed_b_mps=U)
    params = colregs.DEFAULT_PARAMS
    edges = np.radians([0.0, params.stern_sector_edge_deg, 360 - params.stern_sector_edge_deg, 360.0])
    assume(math.hypot(x, y) > 1e-3)
    for th in (p.theta_ab_rad[0], p.theta_ba_rad[0]):
        assume(np.min(np.abs(th - edges)) > 1e-6)
    off = max(abs(geometry.ssa(p.theta_ab_rad[0])), abs(geometry.ssa(p.theta_ba_rad[0])),
              abs(geometry.ssa(psi_o - psi_t - math.pi)))
    assume(min(abs(off - math.radians(params.head_on_half_width_deg)),
               abs(off - math.radians(params.doubt_half_width_deg))) > 1e-6)
    tau = L / U
    for value, edge in ((p.tcpa_s[0], 0.0), (p.tcpa_s[0], params.tcpa_window_nd * tau),
                        (p.dcpa_m[0], params.dcpa_threshold_L * L), (p.range_m[0], params.encounter_range_L * L)):
        assume(abs(value - edge) > 1e-6 * (1.0 + abs(edge)))
    a, b, doubt = _pair(own, target)
    assert b == colregs.complement(a)
    mirror = _pair(_ship(0.0, 0.0, -math.degrees(psi_o), v_o), _ship(x, -y, -math.degrees(psi_t), v_t))
    swap = {GW: SO, SO: GW}
    assert mirror[:2] == (swap.get(a, a), swap.get(b, b))
    c, s = math.cos(rot), math.sin(rot)
    R = np.array([[c, -s], [s, c]])
    shift = np.array([1234.0, -987.0])
    rotated = _pair((own[0] @ R.T + shift, own[1] @ R.T, own[2] + rot),
                    (target[0] @ R.T + shift, target[1] @ R.T, target[2] + rot))
    assert rotated == (a, b, doubt)


def test_vectorised_equals_one_by_one():
    g = colregs.random_pairs(300, 11, L, U)
    p = colregs.classify_pair(**g)
    for k in range(300):
        one = colregs.classify_pair(g["pos_a_m"][k], g["vel_a_mps"][k], g["psi_a_rad"][k], g["pos_b_m"][k],
                                    g["vel_b_mps"][k], g["psi_b_rad"][k], length_a_m=g["length_a_m"][k],
                                    speed_a_mps=U, length_b_m=g["length_b_m"][k], speed_b_mps=U)
        assert (int(one.code_a[0]), bool(one.doubt[0])) == (int(p.code_a[k]), bool(p.doubt[k]))
    many = colregs.classify_many(g["pos_a_m"][0], g["vel_a_mps"][0], g["psi_a_rad"][0], g["pos_b_m"][:1],
                                 g["vel_b_mps"][:1], g["psi_b_rad"][:1], length_m=g["length_a_m"][0], speed_mps=U,
                                 target_length_m=g["length_b_m"][:1])
    assert int(many.code[0]) == int(p.code_a[0])


def test_situation_names_roles_and_rules():
    assert [s.value for s in colregs.SITUATIONS[1:]] == ["head-on", "crossing-give-way", "crossing-stand-on",
                                                         "overtaking", "being-overtaken", "undecided"]
    assert GW.own_role == "give-way" and GW.rule == 15 and SO.own_role == "stand-on" and SO.rule == 17
    assert HO.own_role == "both" and HO.rule == 14 and OT.rule == 13 and S.BEING_OVERTAKEN.rule == 17
    assert S.UNDECIDED.rule is None and S.NONE.own_role is None
    assert [s.code for s in colregs.SITUATIONS] == list(range(7))
    assert all(colregs.complement(colregs.complement(s)) is s for s in colregs.SITUATIONS)
    assert colregs.situation("crossing-give-way") is GW
    with pytest.raises(ValueError, match="unknown situation 'CR-GW'"):
        colregs.situation("CR-GW")


def test_parameters_are_versioned_and_validated():
    assert colregs.parameters("2") is colregs.DEFAULT_PARAMS
    assert colregs.DEFAULT_PARAMS.head_on_half_width_deg == 6.0 and colregs.DEFAULT_PARAMS.doubt_half_width_deg == 11.25
    assert colregs.DEFAULT_PARAMS.as_dict()["version"] == "2"
    with pytest.raises(ValueError):
        colregs.parameters("1")
    for bad in (dict(head_on_half_width_deg=-1.0), dict(head_on_half_width_deg=12.0), dict(dcpa_threshold_L=0.0),
                dict(stern_sector_edge_deg=80.0), dict(wrap_tolerance_deg=1.0)):
        with pytest.raises(ValueError):
            ColregParams(**bad)
    with pytest.raises(Exception):
        colregs.DEFAULT_PARAMS.head_on_half_width_deg = 13.0  # frozen


# ---- the legacy sector test (the SB-MPC's planning rule until issue 11) ------------------------------------------

def test_planner_sector_codes_broadcast_and_gate():
    rule = colregs.SectorRule()
    theta_t = np.radians([0.0, 30.0, 300.0, 180.0, 2.0])[:, None]
    theta_o = np.radians([0.0, 180.0])[None, :]
    codes = colregs.planner_sector_codes(theta_t, theta_o, rule)
    assert codes.shape == (5, 2)
    assert codes[:, 0].tolist() == [colregs.SECTOR_HEAD_ON, colregs.SECTOR_GIVE_WAY, colregs.SECTOR_STAND_ON,
                                    colregs.SECTOR_BEING_OVERTAKEN, colregs.SECTOR_HEAD_ON]
    assert codes[:, 1].tolist() == [colregs.SECTOR_OVERTAKING] * 3 + [colregs.SECTOR_GIVE_WAY,
                                                                      colregs.SECTOR_OVERTAKING]
    gated = colregs.planner_sector_codes(theta_t, theta_o, rule, gate=np.array([True, False])[None, :])
    assert np.array_equal(gated[:, 0], codes[:, 0]) and np.all(gated[:, 1] == colregs.SECTOR_NONE)
    assert [s.value for s in colregs.SECTOR_SITUATIONS] == ["none", "overtaking", "being-overtaken", "head-on",
                                                            "crossing-give-way", "crossing-stand-on"]


def test_sector_rules_are_validated():
    for bad in (dict(head_on_half_width_deg=90.0), dict(stern_sector_edge_deg=80.0), dict(overtaking_ahead_deg=0.0),
                dict(wrap_tolerance_deg=1.0), dict(open_region="guess")):
        with pytest.raises(ValueError):
            colregs.SectorRule(**bad)


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(finite, finite, finite, finite)
def test_angles_wrap_into_their_ranges(a, dx, dy, psi):
    s = geometry.ssa(a)
    assert -math.pi <= s <= math.pi
    assume(math.hypot(dx, dy) > 0.0)
    theta_t, theta_o = colregs.encounter_bearings(np.zeros(2), psi, np.array([dx, dy]), a, 1e-9)
    assert 0.0 <= theta_t < 2 * math.pi and 0.0 <= theta_o < 2 * math.pi
