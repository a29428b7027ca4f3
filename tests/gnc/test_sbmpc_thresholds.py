"""One owner for the Rule 16/17 stage thresholds the judge and SB-MPC v2 share (marinetraffic.gnc.rule_thresholds):
both parameter sets default to it, and its values are those of compliance version 2."""

from __future__ import annotations

from marinetraffic.evaluation.compliance import COMPLIANCE_VERSION, ComplianceParams
from marinetraffic.gnc import rule_thresholds
from marinetraffic.gnc.sbmpc import SbMpcV2Params

NAMES = {"early_range_L": "EARLY_RANGE_L", "early_tcpa_nd": "EARLY_TCPA_ND", "tcpa_alone_factor": "TCPA_ALONE_FACTOR",
         "turn_detect_deg": "TURN_DETECT_DEG", "hold_speed_change": "HOLD_SPEED_CHANGE"}


def test_the_judge_and_the_planner_default_to_the_shared_thresholds():
    judge, planner = ComplianceParams(), SbMpcV2Params()
    for field, constant in NAMES.items():
        value = getattr(rule_thresholds, constant)
        assert getattr(judge, field) == value, field
        assert getattr(planner, field) == value, field


def test_the_shared_thresholds_are_compliance_version_2s():
    # a changed value changes the judge: a new compliance version, not a silent move
    assert COMPLIANCE_VERSION == "2"
    assert (rule_thresholds.EARLY_RANGE_L, rule_thresholds.EARLY_TCPA_ND, rule_thresholds.TCPA_ALONE_FACTOR,
            rule_thresholds.TURN_DETECT_DEG, rule_thresholds.HOLD_SPEED_CHANGE) == (24.0, 16.0, 2.0, 5.0, 0.15)
