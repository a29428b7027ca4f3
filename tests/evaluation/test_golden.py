"""Golden rollouts: the stored digests, what the cases cover, and what the digest does and does not see."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from marinetraffic import scenario as scenario_lib
from marinetraffic.evaluation import golden

STORED = Path(__file__).resolve().parents[1] / "golden" / "rollouts.json"
UPDATE = "python -m marinetraffic.evaluation.golden --write tests/golden/rollouts.json"


@pytest.fixture(scope="module")
def played() -> dict[str, golden.Episode]:
    return {c.name: golden.rollout(c) for c in golden.episodes()}


@pytest.fixture(scope="module")
def computed(played) -> dict:
    return golden.summarise(played.values())


@pytest.fixture(scope="module")
def stored() -> dict:
    return json.loads(STORED.read_text())


def test_digests_match_the_stored_ones(computed, stored):
    assert stored["format"] == golden.FORMAT and stored["version"] == golden.FORMAT_VERSION
    now, then = computed["cases"], stored["cases"]
    differ = []
    for name in sorted(now.keys() | then.keys()):
        if name not in then:
            differ.append(f"  {name}: new case, not stored")
        elif name not in now:
            differ.append(f"  {name}: stored, but no longer a golden case")
        elif now[name] != then[name]:
            differ.append(f"  {name}: stored {then[name]['steps']} steps {then[name]['endings']} "
                          f"{then[name]['digest'][:12]}, now {now[name]['steps']} steps {now[name]['endings']} "
                          f"{now[name]['digest'][:12]}")
    assert not differ, (
        "the golden rollouts changed:\n" + "\n".join(differ) + "\nIf the change of behaviour is intended, run\n  "
        + UPDATE + "\nand commit the new digests in the same commit as the change, saying why they moved "
        "(and bump the version of what changed: the env, a scenario, the dynamics).")
    assert computed["fingerprint"] == stored["fingerprint"]


def test_the_stored_file_is_consistent(stored):
    # A hand-edited file (one digest changed, the total not) would otherwise hide a change.
    assert golden.combine({n: row["digest"] for n, row in stored["cases"].items()}) == stored["fingerprint"]
    assert stored["quanta"] == golden.QUANTA


def test_the_cases_exercise_every_part_of_the_simulation(played):
    cases = golden.episodes()
    assert len({c.name for c in cases}) == len(cases)
    assert {c.policy for c in cases} == {"los-pid", "sbmpc-v1", "sbmpc", "random", "hold-rudder"}  # none needs torch
    instances = [scenario_lib.loads(c.scenario).sample(c.seed) if "\n" in c.scenario
                 else scenario_lib.load(c.scenario).sample(c.seed) for c in cases]
    assert any(inst.circles for inst in instances)
    assert any(inst.polygons for inst in instances)
    assert any(inst.land for inst in instances)
    assert any(inst.boundary is not None for inst in instances)
    assert any(np.any(np.asarray(inst.current_mps) != 0.0) for inst in instances)
    assert any(inst.sensing.position_noise_m > 0.0 for inst in instances)
    vessels = [v for inst in instances for v in inst.vessels]
    assert {v.control for v in vessels} == {"agent", "autopilot", "constant", "replay"}
    assert {bool(v.avoid) for v in vessels if v.control == "autopilot"} == {True, False}
    assert {"none", "sbmpc-v1", "sbmpc"} <= {v.avoid_model for v in vessels if v.control == "autopilot"}
    assert {inst.termination.waypoint_acceptance for inst in instances} == {"paper", "along-track"}
    assert {v.type for v in vessels} == {"kcs", "kcs-mmg-standard", "kvlcc2"}
    assert max(len(inst.agents) for inst in instances) >= 4

    endings = {e for ep in played.values() for e in ep.endings.values()}
    assert endings == {"goal", "collision", "wandering", "time_limit"}
    hits = {(e["kind"], e["moving"]) for ep in played.values() for s in ep.steps for r in s.agents.values()
            for e in r["events"] if e["type"] == "collision"}
    assert {kind for kind, _ in hits} == {"ship", "static", "land", "boundary"}
    assert {moving for _, moving in hits} == {True, False}
    widths = {len(r["observation"]) for ep in played.values() for r in ep.start.agents.values()}
    assert {7, 9} < widths and max(widths) > 9  # paper static, paper dynamic and neighbours observations
    kinds = {r["action"].dtype.kind for ep in played.values() for s in ep.steps for r in s.agents.values()}
    assert kinds == {"i", "f"}  # discrete and continuous actions
    sizes = {r["action"].size for ep in played.values() for s in ep.steps for r in s.agents.values()}
    assert sizes == {1, 2}  # rudder alone, and rudder and speed (SB-MPC v2)


def test_a_two_millimetre_shift_changes_the_digest(played):
    episode = played["imazu-14-sbmpc"]
    before = golden.digest_episode(episode)
    for ship, step in ((0, 0), (3, len(episode.steps) // 2), (1, len(episode.steps) - 1)):
        shifted = copy.deepcopy(episode)
        shifted.steps[step].position_m[ship, 0] += 0.002
        assert golden.digest_episode(shifted) != before, (ship, step)
    assert golden.digest_episode(episode) == before  # the copies left the original alone


@pytest.mark.parametrize("change", ["heading", "reward", "observation", "ending", "event"])
def test_one_changed_value_or_outcome_changes_the_digest(played, change):
    episode = copy.deepcopy(played["narrow-channel-los-pid"])
    before = golden.digest_episode(episode)
    step = episode.steps[149]  # north1 and north2 collide at step 150
    agent = step.agents["north1"]
    if change == "heading":
        step.heading_rad[2] += 2e-6
    elif change == "reward":
        agent["reward"] += 2e-6
    elif change == "observation":
        agent["observation"][3] += 2e-6
    elif change == "ending":
        agent["end"] = "wandering"
    else:
        agent["events"][0]["with"] = "north1"
    assert golden.digest_episode(episode) != before


def test_rounding_absorbs_a_nanometre(played):
    for name in ("imazu-14-sbmpc", "mixed-sbmpc", "narrow-channel-los-pid"):
        episode = copy.deepcopy(played[name])
        before = golden.digest_episode(episode)
        for step in [episode.start, *episode.steps]:
            step.position_m += 1e-9  # every ship, every step
            step.heading_rad -= 1e-12
            for r in step.agents.values():
                r["observation"] = r["observation"] * (1.0 + 1e-13)
                if "reward" in r:
                    r["reward"] += 1e-12
        assert golden.digest_episode(episode) == before, name


def test_quantise_rounds_to_the_quantum_and_keeps_non_finite_values_apart():
    q = golden.quantise([0.0014, -0.0016, -0.0, np.inf, -np.inf, np.nan], 1e-3)
    assert q[:3].tolist() == [1, -2, 0]
    assert golden.quantise([1.25, 1.75], 0.5).tolist() == [2, 4]  # halves (exact in binary) round to even
    assert len(set(q[3:].tolist())) == 3
    assert all(abs(int(v)) > 10**18 for v in q[3:])  # far from any finite value


def test_fresh_process_gives_the_same_digests(computed, tmp_path):
    out = tmp_path / "rollouts.json"
    child_env = dict(os.environ, PYTHONHASHSEED="12345")  # a different set and dict iteration order of strings
    done = subprocess.run([sys.executable, "-m", "marinetraffic.evaluation.golden", "--write", str(out)],
                          capture_output=True, text=True, env=child_env, timeout=600,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert json.loads(out.read_text()) == computed
    lines = done.stdout.splitlines()
    for name, row in computed["cases"].items():
        assert any(line.startswith(row["digest"]) and f" {name} " in line for line in lines), name
    assert lines[-1].startswith(computed["fingerprint"])


def test_one_case_by_name(played):
    c = golden.case("static-path-hold")
    assert golden.digest(c) == golden.digest("static-path-hold") == golden.digest_episode(played[c.name])
    with pytest.raises(KeyError, match="no golden case"):
        golden.case("no-such-case")
