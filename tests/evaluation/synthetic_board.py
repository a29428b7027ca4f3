"""Small synthetic result files for the leaderboard's tests: hand-made rows and score-v2 aggregates (the keys of
INTERFACES.md), and thumbnails drawn by the real :func:`marinetraffic.evaluation.results.thumbnail` from constructed
episode records; every file goes through the real validator and writer (:func:`results.parse_result`,
:func:`results.save_result`).  Nothing is simulated, so these build in milliseconds."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from marinetraffic.evaluation import results
from marinetraffic.evaluation.metrics import record_from_tracks

SCENARIOS = {"head-on-v1": "colregs", "crossing-give-way-v1": "colregs", "static-line-1-v1": "paper"}
SITUATIONS = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken")


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def crossing_record(scenario_id: str, seed: int, turn: float):
    """Own ship north-bound at 6 m/s, a target west-bound across its bow; own ship turns ``turn`` rad to starboard
    over the episode, so that different policies draw different tracks."""
    n, dt = 120, 5.0
    t = np.arange(n) * dt
    psi_own = np.linspace(0.0, turn, n)
    own = np.zeros((n, 2))
    for k in range(1, n):
        own[k] = own[k - 1] + 6.0 * dt * np.array([np.cos(psi_own[k]), np.sin(psi_own[k])])
    target = np.stack([np.full(n, 1800.0), 1800.0 - 5.0 * t], axis=1)
    pos = np.stack([own, target], axis=1)
    psi = np.stack([psi_own, np.full(n, -np.pi / 2)], axis=1)
    return record_from_tracks(t_s=t, position_m=pos, heading_rad=psi, names=["own", "target"], agents=["own"],
                              routes_m={"own": [[0.0, 0.0], [3600.0, 0.0]]}, controls=["agent", "autopilot"],
                              endings={"own": {"end": "goal", "step": n - 10}}, scenario_id=scenario_id,
                              family=SCENARIOS[scenario_id], seed=seed, circles=[(2400.0, -600.0, 150.0)])


def aggregate_v2(level: float, *, score_v2: bool = True) -> dict:
    """A score-v2 aggregate whose numbers grow with ``level`` in [0, 1] (INTERFACES.md's keys when ``score_v2``)."""
    agg = {"score": {"mean": 100 * level, "ci95": [100 * level - 3, 100 * level + 3],
                     "per_family": {"colregs": {"mean": 100 * level, "ci95": [100 * level - 4, 100 * level + 4]},
                                    "paper": {"mean": 90 * level, "ci95": [90 * level - 5, 90 * level + 5]}}},
           "success_rate": level, "collision_rate": 0.5 * (1 - level), "grounding_rate": 0.125 * (1 - level),
           "counts": {"rows": 4, "episodes": 4, "scenarios": 3, "families": 2},
           "colreg": {"encounters": 10, "judged": 9, "compliant": round(9 * level), "violations": 9 - round(9 * level),
                      "undecided": 1, "compliance_rate": level}}
    if score_v2:
        agg["clearance"] = {"median_L": 4.0 * level, "p05_L": 1.5 * level}
        agg["near_miss_rate"] = 0.25 * (1 - level)
        agg["colreg"].update(undecided_rate=0.1, safe_compliance_rate=min(1.0, level + 0.05), by_situation={
            s: {"encounters": 2, "judged": 2, "compliant": 1, "compliance_rate": round(level * (k + 1) / 5, 3)}
            for k, s in enumerate(SITUATIONS)})
    return agg


def result_dict(policy: str, level: float, *, suite: str = "public-v2", split: str = "public",
                version: str = "1", turn: float = 0.6, score_v2: bool = True) -> dict:
    episodes = [("head-on-v1", 0), ("crossing-give-way-v1", 0), ("crossing-give-way-v1", 1), ("static-line-1-v1", 0)]
    rows = []
    for k, (scenario_id, seed) in enumerate(episodes):
        score = max(0.0, min(100.0, 100 * level - 5 * k))
        end = "goal" if k < 3 else "collision"
        rows.append({"agent": "own", "scenario_id": scenario_id, "family": SCENARIOS[scenario_id], "seed": seed,
                     "end": end, "success": end == "goal", "collision": end == "collision", "score": score,
                     "min_clearance_L": round(3.0 * level + k, 3),
                     "colreg": [{"situation": "crossing-give-way", "verdict": "compliant" if k % 2 else "violation"},
                                {"situation": "head-on", "verdict": "compliant"},
                                {"situation": "undecided", "verdict": "not-judged"}]})
    thumbs = [results.thumbnail(crossing_record("crossing-give-way-v1", 0, turn))] if split == "public" else []
    data = {
        "format": results.RESULT_FORMAT, "format_version": results.RESULT_FORMAT_VERSION,
        "package_version": "0.2.0", "git_commit": "0" * 40, "git_dirty": False, "score_version": "2",
        "metrics_version": "2", "behaviour_fingerprint": _sha("behaviour"),
        "suite": {"name": suite, "version": int(suite.rsplit("-v", 1)[1]), "split": split,
                  "content_hash": _sha(suite), "salt_sha256": _sha("salt") if split == "heldout" else None},
        "policy": {"spec": policy, "name": policy, "version": version, "privileged": policy == "sbmpc",
                   "observation": "paper", "action": "paper"},
        "scenarios": {s: {"family": f, "content_hash": _sha(s)} for s, f in SCENARIOS.items()},
        "episodes": [{"scenario_id": s, "seed": seed} for s, seed in episodes],
        "rows": rows, "aggregate": aggregate_v2(level, score_v2=score_v2), "thumbnails": thumbs,
        "run": {"backend": "serial", "workers": 1, "wall_time_s": 1.0, "python": "3.11", "platform": "test"}}
    if split == "heldout":  # aggregates only (format 2)
        for key in ("rows", "episodes", "thumbnails"):
            data.pop(key)
    return json.loads(results.dumps(data))


def write_result(folder: Path, data: dict) -> Path:
    """Validate (the real parser) and write (the real writer) a result dict as ``<policy>.<suite>.json``."""
    parsed = results.parse_result(json.dumps(data), "synthetic")
    return results.save_result(parsed, Path(folder) / f"{data['policy']['name']}.{data['suite']['name']}.json")


def write_board(folder: Path) -> Path:
    """Four policies on public-v2, three of them with a held-out result; ``los-pid`` is the paired baseline."""
    for policy, level, turn in (("sbmpc", 0.8, 0.9), ("los-pid", 0.5, 0.0), ("random", 0.1, 2.5),
                                ("dqn-static", 0.6, 0.4)):
        write_result(folder, result_dict(policy, level, turn=turn))
        if policy != "dqn-static":
            write_result(folder, result_dict(policy, level * 0.9, suite="heldout-v2", split="heldout"))
    return Path(folder)
