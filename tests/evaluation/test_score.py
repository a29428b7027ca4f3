"""The versioned score and its aggregation (marinetraffic.evaluation.score, metrics.aggregate/paired_difference)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from marinetraffic.evaluation import score as sc
from marinetraffic.evaluation.metrics import aggregate, episode_scores, paired_difference

P = sc.DEFAULT_SCORE


def perfect(**changes):
    kw = dict(success=True, collision=False, grounding=False, route_completion=1.0, near_misses=0,
              violation_severities=[], min_clearance_L=None, path_efficiency=1.0, time_efficiency=1.0,
              cross_track_rms_L=0.0, rudder_effort=0.0)
    kw.update(changes)
    return sc.episode_score(**kw)


def test_perfect_episode_scores_100():
    s, terms = perfect()
    assert s == 100.0 and terms["G"] == terms["R"] == terms["P"] == terms["Q"] == terms["B"] == 1.0


@pytest.mark.parametrize("hit", [{"collision": True}, {"grounding": True}])
def test_collision_or_grounding_scores_zero(hit):
    s, terms = perfect(**hit)
    assert s == 0.0 and terms["G"] == 0.0 and terms["Q"] == 1.0  # Q still reported for auditing


def test_clearance_credit_through_the_bands():
    b = P.bands
    assert (b.near_miss_L, b.minimum_L, b.preferred_L) == (1.0, 2.0, 4.0)  # clearance.DEFAULT_BANDS
    credit = lambda d: sc.clearance_credit(d, P)  # noqa: E731
    assert credit(None) == 1.0 and credit(0.0) == 0.0
    assert credit(1e-9) == pytest.approx(0.25)
    assert credit(0.5) == pytest.approx(0.375)
    assert credit(1.0) == pytest.approx(0.5)
    assert credit(1.5) == pytest.approx(0.65)
    assert credit(2.0) == pytest.approx(0.8)
    assert credit(3.0) == pytest.approx(0.9)
    assert credit(4.0) == 1.0 and credit(50.0) == 1.0
    # Monotone and continuous at every band edge.
    d = np.linspace(1e-6, 6.0, 6001)
    c = np.array([credit(x) for x in d])
    assert np.all(np.diff(c) >= 0.0)
    for edge in (1.0, 2.0, 4.0):
        assert credit(edge - 1e-9) == pytest.approx(credit(edge), abs=1e-8)
    with pytest.raises(ValueError):
        credit(float("nan"))


def test_clearance_credit_follows_other_bands():
    from marinetraffic.evaluation.clearance import PassingBands

    wide = sc.ScoreParams(bands=PassingBands(preferred_L=8.0, minimum_L=4.0, near_miss_L=2.0))
    assert sc.clearance_credit(4.0, wide) == pytest.approx(0.8)
    assert sc.clearance_credit(6.0, wide) == pytest.approx(0.9)
    assert sc.clearance_credit(8.0, wide) == 1.0
    assert sc.ScoreParams(bands=wide.bands).as_dict()["bands"]["preferred_L"] == 8.0


def test_safety_factors_multiply():
    s, terms = perfect(near_misses=2, violation_severities=[1.0, 0.5], min_clearance_L=0.5)
    assert terms["P_near_miss"] == pytest.approx(0.6 ** 2)
    assert terms["P_colreg"] == pytest.approx(0.7 * 0.7 ** 0.5)
    assert terms["P_clearance"] == pytest.approx(0.375)
    assert terms["P"] == pytest.approx(0.6 ** 2 * 0.7 ** 1.5 * 0.375)
    assert s == pytest.approx(100 * terms["P"])


def test_violations_are_weighted_by_severity():
    assert sc.violation_factor([]) == 1.0
    assert sc.violation_factor([1.0]) == pytest.approx(0.7)
    assert sc.violation_factor([0.1]) == pytest.approx(0.7 ** 0.1)  # a small stand-on wiggle costs 3.5 %
    assert sc.violation_factor([0.1]) > sc.violation_factor([0.5]) > sc.violation_factor([1.0])
    assert sc.violation_factor([0.5, 0.5]) == pytest.approx(sc.violation_factor([1.0]))
    for bad in (0.0, -0.1, 1.5, float("nan")):
        with pytest.raises(ValueError):
            sc.violation_factor([bad])


def test_quality_is_the_weighted_mean_of_bounded_terms():
    s, terms = perfect(path_efficiency=0.8, time_efficiency=1.3, cross_track_rms_L=2.0, rudder_effort=0.25)
    sub = {"path": 0.8, "time": 1.0, "tracking": math.exp(-2.0 / P.tracking_scale_L), "rudder": 0.75}
    w = P.weights
    q = sum(w[k] * sub[k] for k in w) / sum(w.values())
    assert terms["Q"] == pytest.approx(q)
    for k, v in sub.items():
        assert terms[f"Q_{k}"] == pytest.approx(v)
    assert terms["B"] == pytest.approx(0.6 + 0.4 * q)
    assert s == pytest.approx(100 * (0.6 + 0.4 * q))
    assert w == {"path": 2.0, "time": 2.0, "tracking": 2.0, "rudder": 1.0}


def test_failure_is_graded_in_the_failure_band():
    s, terms = perfect(success=False, route_completion=0.78, path_efficiency=0.5)
    q = (2 * 0.5 + 2 + 2 + 1) / 7
    assert terms["R"] == 0.78 and terms["B"] == pytest.approx(0.5 * 0.78 * q)
    assert s == pytest.approx(100 * 0.5 * 0.78 * q)
    # route completion is 1 on success whatever is passed
    assert perfect(route_completion=0.3)[1]["R"] == 1.0


def random_episode(rng, **fixed):
    kw = dict(collision=False, grounding=False, route_completion=float(rng.uniform(0, 1)),
              path_efficiency=float(rng.uniform(0, 1.2)), time_efficiency=float(rng.uniform(0, 1.2)),
              cross_track_rms_L=float(rng.exponential(3.0)), rudder_effort=float(rng.uniform(0, 1)))
    kw.update(fixed)
    return kw


def test_a_success_outscores_every_failure_of_equal_safety():
    # Property over random inputs: same gate, clearance, near misses and violations; everything else (route
    # completion, efficiencies, tracking, rudder) drawn independently for the success and the failure, plus the
    # extremes (a perfect failure that reached 100 % of the route, a success with every quality term at 0).
    rng = np.random.Generator(np.random.PCG64(2024))
    for _ in range(3000):
        safety = dict(near_misses=int(rng.integers(0, 4)),
                      violation_severities=list(rng.uniform(1e-3, 1.0, int(rng.integers(0, 4)))),
                      min_clearance_L=None if rng.uniform() < 0.1 else float(rng.uniform(1e-3, 8.0)))
        won, _ = sc.episode_score(success=True, **random_episode(rng, **safety))
        lost, _ = sc.episode_score(success=False, **random_episode(rng, **safety))
        assert won > lost
        worst_win, _ = sc.episode_score(success=True, **random_episode(
            rng, route_completion=0.0, path_efficiency=0.0, time_efficiency=0.0, cross_track_rms_L=1e9,
            rudder_effort=1.0, **safety))
        best_loss, _ = sc.episode_score(success=False, **random_episode(
            rng, route_completion=1.0, path_efficiency=1.0, time_efficiency=1.0, cross_track_rms_L=0.0,
            rudder_effort=0.0, **safety))
        assert worst_win > best_loss
        # A collision is 0 either way.
        hit = dict(safety, collision=True)
        assert sc.episode_score(success=True, **random_episode(rng, **hit))[0] == 0.0


def test_more_clearance_never_scores_less():
    rng = np.random.Generator(np.random.PCG64(5))
    for _ in range(500):
        kw = random_episode(rng)
        d = sorted(rng.uniform(1e-3, 6.0, 2))
        ok = bool(rng.uniform() < 0.5)
        low, _ = sc.episode_score(success=ok, near_misses=0, violation_severities=[], min_clearance_L=d[0], **kw)
        high, _ = sc.episode_score(success=ok, near_misses=0, violation_severities=[], min_clearance_L=d[1], **kw)
        assert high >= low


def test_score_params_are_validated():
    with pytest.raises(ValueError):
        sc.ScoreParams(near_miss_penalty=1.5)
    with pytest.raises(ValueError):
        sc.ScoreParams(weight_path=-1.0)
    with pytest.raises(ValueError):
        sc.ScoreParams(failure_cap=0.6, success_floor=0.6)  # the order would not hold by construction
    with pytest.raises(ValueError):
        sc.ScoreParams(credit_near_miss=0.9)  # above credit_minimum: not monotone
    with pytest.raises(ValueError):
        perfect(near_misses=-1)
    d = sc.ScoreParams().as_dict()
    assert d["version"] == sc.SCORE_VERSION == "2"
    assert d["bands"] == sc.DEFAULT_BANDS.as_dict()


# ---- aggregation ----------------------------------------------------------------------------------------------

def row(scenario_id, family, seed, score, *, agent="own", success=True, collision=False, min_clearance_L=2.0,
        colreg=()):
    return {"scenario_id": scenario_id, "family": family, "seed": seed, "agent": agent, "score": score,
            "success": success, "collision": collision, "grounding": False, "end": "goal" if success else "collision",
            "min_clearance_L": min_clearance_L, "min_dcpa_L": 1.0, "near_misses": 0, "colreg": list(colreg),
            "score_version": "2", "metrics_version": "2", "compliance_version": "2", "colreg_version": "2"}


def suite_rows():
    rng = np.random.Generator(np.random.PCG64(7))
    rows = []
    for i in range(6):
        for seed in range(3):
            rows.append(row(f"imazu-{i}", "imazu", seed, float(rng.uniform(20, 90))))
    for i in range(4):
        rows.append(row(f"paper-{i}", "paper", 0, float(rng.uniform(0, 100)), success=i != 0, collision=i == 0,
                        min_clearance_L=0.0 if i == 0 else 1.5))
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
    assert agg["min_clearance_L"]["min"] == 0.0 and agg["min_clearance_L"]["n"] == 22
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
    enc = [{"situation": "head-on", "verdict": "violation", "min_clearance_L": 3.0},
           {"situation": "head-on", "verdict": "compliant", "min_clearance_L": 5.0},
           {"situation": "crossing-give-way", "verdict": "compliant", "min_clearance_L": 2.5},
           {"situation": "crossing-give-way", "verdict": "not-judged", "min_clearance_L": 4.0},
           {"situation": "crossing-give-way", "verdict": "violation", "min_clearance_L": 0.4},  # a near miss
           {"situation": "undecided", "verdict": "not-judged", "min_clearance_L": 6.0}]
    agg = aggregate([row("a", "colregs", 0, 50.0, colreg=enc)], n_boot=10)
    c = agg["colreg"]
    assert (c["encounters"], c["judged"], c["compliant"], c["violations"], c["undecided"]) == (6, 4, 2, 2, 1)
    assert c["compliance_rate"] == pytest.approx(2 / 4)
    assert c["undecided_rate"] == pytest.approx(1 / 6)
    assert c["safe_compliance_rate"] == pytest.approx(2 / 3)  # the near-miss encounter is left out
    by = c["by_situation"]
    assert by["head-on"] == {"encounters": 2, "judged": 2, "compliant": 1, "compliance_rate": 0.5}
    assert by["crossing-give-way"] == {"encounters": 3, "judged": 2, "compliant": 1, "compliance_rate": 0.5}
    assert by["undecided"]["compliance_rate"] is None


def test_leaderboard_columns():
    rows = [row(f"s{i}", "imazu", 0, 50.0, min_clearance_L=d) for i, d in enumerate([0.0, 0.5, 2.0, 3.0, 6.0])]
    rows[1]["near_misses"] = 2
    rows[0]["collision"] = True
    rows.append(row("none", "imazu", 0, 90.0, min_clearance_L=None))  # nothing else in the water
    agg = aggregate(rows, n_boot=10)
    assert agg["clearance"]["median_L"] == 2.0 and agg["clearance"]["n"] == 5
    assert agg["clearance"]["p05_L"] == pytest.approx(np.percentile([0.0, 0.5, 2.0, 3.0, 6.0], 5))
    assert agg["near_miss_rate"] == pytest.approx(1 / 6)
    assert agg["collision_rate"] == pytest.approx(1 / 6) and agg["grounding_rate"] == 0.0
    assert agg["per_family"]["imazu"]["clearance"]["median_L"] == 2.0
    assert agg["colreg"]["compliance_rate"] is None and agg["colreg"]["undecided_rate"] is None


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
