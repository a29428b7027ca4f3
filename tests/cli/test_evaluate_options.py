"""``evaluate --policy-option``: passed to the policy factory and recorded in the result's policy block; a resume
with other options is another run."""

from __future__ import annotations

import json

from marinetraffic.cli import main

SUITE = "name: tiny-v1\nsplit: public\ndescription: one episode\nentries:\n  - {scenario: head-on-v1, seeds: [0]}\n"


def test_policy_options_reach_the_policy_and_the_result(tmp_path, capsys):
    suite = tmp_path / "tiny-v1.yaml"
    suite.write_text(SUITE)
    results = {}
    for name, options in (("straight", []), ("turning", ["--policy-option", "rudder_deg=20"])):
        out = tmp_path / f"{name}.json"
        assert main(["evaluate", "--policy", "hold-rudder", *options, "--suite", str(suite), "--out", str(out),
                     "--backend", "serial", "--no-progress"]) == 0, capsys.readouterr().err
        results[name] = json.loads(out.read_text())
    assert results["straight"]["policy"]["options"] == {}
    assert results["turning"]["policy"]["options"] == {"rudder_deg": 20}
    rows = {name: r["rows"][0] for name, r in results.items()}
    clearance = {name: row.get("min_clearance_L", row.get("min_distance_L")) for name, row in rows.items()}
    assert clearance["straight"] != clearance["turning"]  # the option changed what the policy did
