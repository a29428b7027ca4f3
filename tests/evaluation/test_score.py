"""The versioned score and its aggregation (marinetraffic.evaluation.score, metrics.aggregate/paired_difference)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.evaluation import score as sc
from marinetraffic.evaluation.metrics import aggregate, episode_scores, paired_difference

P = sc.DEFAULT_SCORE


def perfect(**changes):
    kw = dict(collision=False, grounding=False, route_completion=1.0, near_misses=0, colreg_violations=0,
              timed_out=False, min_distance_L=None, path_efficiency=1.0, time_efficiency=1.0,
              cross_track_rms_L=0.0, rudder_effort=0.0)
    kw.update(changes)
    return sc.episode_score(**kw)


def test_perfect_episode_scores_100():
    s, terms = perfect()
    assert s == 100.0 and terms["G"] == terms["R"] == terms["P"] == terms["Q"] == 1.0


@pytest.mark.parametrize("hit", [{"collision": True}, {"grounding": True}])
def test_collision_or_grounding_scores_zero(hit):
    s, terms = perfect(**hit)
    assert s == 0.0 and terms["G"] == 0.0 and terms["Q"] == 1.0  # Q still reported for auditing


def test_penalties_multiply():
    s, terms = perfect(near_misses=2, colreg_violations=1, timed_out=True, route_completion=0.5)
    assert terms["P"] == pytest.approx(0.6 ** 2 * 0.7 * 0.7)
    assert s == pytest.approx(100 * 0.5 * 0.6 ** 2 * 0.7 * 0.7)


def test_quality_is_the_weighted_mean_of_bounded_terms():
    s, terms = perfect(min_distance_L=1.0, path_efficiency=0.8, time_efficiency=1.3, cross_track_rms_L=2.0,
                       rudder_effort=0.25)
    sub = {"cpa": 1.0 / P.preferred_distance_L, "path": 0.8, "time": 1.0,
           "tracking": math.exp(-2.0 / P.tracking_scale_L), "rudder": 0.75}
    w = P.weights
    q = sum(w[k] * sub[k] for k in w) / sum(w.values())
    assert terms["Q"] == pytest.approx(q)
    for k, v in sub.items():
        assert terms[f"Q_{k}"] == pytest.approx(v)
    assert s == pytest.approx(100 * q)
    assert w == {"cpa": 4.0, "path": 2.0, "time": 2.0, "tracking": 2.0, "rudder": 1.0}


def test_score_params_are_validated():
    with pytest.raises(ValueError):
        sc.ScoreParams(near_miss_penalty=1.5)
    with pytest.raises(ValueError):
        sc.ScoreParams(weight_cpa=-1.0)
    assert sc.ScoreParams().as_dict()["version"] == sc.SCORE_VERSION == "1"


# ---- aggregation ----------------------------------------------------------------------------------------------

def row(scenario_id, family, seed, score, *, agent="own", success=True, collision=False, min_distance_L=2.0,
        colreg=()):
    return {"scenario_id": scenario_id, "family": family, "seed": seed, "agent": agent, "score": score,
            "success": success, "collision": collision, "grounding": False, "end": "goal" if success else "collision",
            "min_distance_L": min_distance_L, "min_dcpa_L": 1.0, "near_misses": 0, "colreg": list(colreg),
            "score_version": "1", "metrics_version": "1", "compliance_version": "1", "colreg_version": "1"}


def suite_rows():
    rng = np.random.Generator(np.random.PCG64(7))
    rows = []
    for i in range(6):
        for seed in range(3):
            rows.append(row(f"imazu-{i}", "imazu", seed, float(rng.uniform(20, 90))))
    for i in range(4):
        rows.append(row(f"paper-{i}", "paper", 0, float(rng.uniform(0, 100)), success=i != 0, collision=i == 0,
                        min_distance_L=0.0 if i == 0 else 1.5))
    return rows


def test_multi_agent_episode_is_the_mean_of_its_agents():
    rows = [row("multi", "multi", 0, 40.0, agent="a"), row("multi", "multi", 0, 60.0, agent="b"),
            row("other", "multi", 0, 20.0)]
    eps = episode_scores(rows)
    assert eps[("multi", 0)]["score"] == 50.0 and eps[("multi", 0)]["agents"] == 2
    agg = aggregate(rows, n_boot=200)
    assert agg["score"]["mean"] == pytest.approx(35.0)  # (50 + 20) / 2 episodes, not (40 + 60 + 20) / 3
    assert agg["counts"] == {"rows": 3, "episodes": 2, "scenarios": 2, "families": 1}


def test_aggregate_known_means_rates_and_determinism():
    rows = suite_rows()
    agg = aggregate(rows)
    imazu = [r["score"] for r in rows if r["family"] == "imazu"]
    paper = [r["score"] for r in rows if r["family"] == "paper"]
    assert agg["score"]["per_family"]["imazu"]["mean"] == pytest.approx(np.mean(imazu))
    assert agg["score"]["per_family"]["paper"]["mean"] == pytest.approx(np.mean(paper))
    assert agg["score"]["mean"] == pytest.approx(np.mean(imazu + paper))
    lo, hi = agg["score"]["ci95"]
    assert lo < agg["score"]["mean"] < hi
    for f in ("imazu", "paper"):
        flo, fhi = agg["score"]["per_family"][f]["ci95"]
        assert flo <= agg["score"]["per_family"][f]["mean"] <= fhi
    assert agg["success_rate"] == pytest.approx(21 / 22) and agg["collision_rate"] == pytest.approx(1 / 22)
    assert agg["per_family"]["paper"]["collision_rate"] == 0.25
    assert agg["min_distance_L"]["min"] == 0.0 and agg["min_distance_L"]["n"] == 22
    assert aggregate(rows) == agg  # deterministic
    assert aggregate(list(reversed(rows))) == agg  # order of rows does not matter
    assert aggregate(rows, seed=1)["score"]["ci95"] != agg["score"]["ci95"]


def test_bootstrap_interval_of_a_constant_is_that_constant():
    rows = [row(f"s{i}", "colregs", 0, 42.0) for i in range(5)]
    agg = aggregate(rows, n_boot=100)
    assert agg["score"]["mean"] == 42.0 and agg["score"]["ci95"] == [42.0, 42.0]


def test_bootstrap_interval_width_matches_the_standard_error():
    # 400 scores uniform in [0, 100]: the 95 % interval of the mean is about +-1.96 * 28.9 / 20 = +-2.8.
    rng = np.random.Generator(np.random.PCG64(3))
    x = rng.uniform(0, 100, 400)
    rows = [row(f"s{i}", "paper", 0, float(v)) for i, v in enumerate(x)]
    lo, hi = aggregate(rows, n_boot=4000)["score"]["ci95"]
    half = 1.96 * x.std(ddof=1) / math.sqrt(len(x))
    assert (hi - lo) / 2 == pytest.approx(half, rel=0.1)


def test_colreg_compliance_rate():
    enc = [{"situation": "head-on", "verdict": "violation"}, {"situation": "head-on", "verdict": "compliant"},
           {"situation": "crossing-give-way", "verdict": "compliant"},
           {"situation": "crossing-give-way", "verdict": "not-judged"}]
    agg = aggregate([row("a", "colregs", 0, 50.0, colreg=enc)], n_boot=10)
    c = agg["colreg"]
    assert (c["encounters"], c["judged"], c["violations"]) == (4, 3, 1)
    assert c["compliance_rate"] == pytest.approx(2 / 3)
    assert c["by_situation"]["head-on"]["compliance_rate"] == 0.5
    assert c["by_situation"]["crossing-give-way"]["compliance_rate"] == 1.0


def test_paired_difference_with_itself_is_exactly_zero():
    rows = suite_rows()
    d = paired_difference(rows, rows)
    assert d["mean"] == 0.0 and d["ci95"] == [0.0, 0.0]
    assert all(v["mean"] == 0.0 and v["ci95"] == [0.0, 0.0] for v in d["per_family"].values())
    assert d["matched"] == 22 and d["only_in_rows"] == d["only_in_baseline"] == 0


def test_paired_difference_pairs_by_scenario_and_seed():
    base = suite_rows()
    better = [dict(r, score=r["score"] + 5.0) for r in base]
    extra = row("new", "paper", 0, 99.0)
    d = paired_difference(better + [extra], base, n_boot=500)
    assert d["mean"] == pytest.approx(5.0) and d["ci95"] == pytest.approx([5.0, 5.0])
    assert d["matched"] == 22 and d["only_in_rows"] == 1
    # Noisy pairs: the interval straddles the mean difference and is deterministic.
    rng = np.random.Generator(np.random.PCG64(11))
    noisy = [dict(r, score=r["score"] + float(rng.normal(2.0, 3.0))) for r in base]
    d1 = paired_difference(noisy, base)
    assert d1["ci95"][0] < d1["mean"] < d1["ci95"][1]
    assert paired_difference(noisy, base) == d1


def test_empty_rows():
    agg = aggregate([])
    assert agg["score"]["mean"] is None and agg["counts"]["rows"] == 0
    assert paired_difference([], [])["matched"] == 0
