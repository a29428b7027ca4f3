"""Pairwise consistency of the COLREG classification: classify seeded random pair geometries from both ships and
count the pairs whose two answers are not complementary, and the undecided share (docs/scoring.md, "COLREG
classification v2").

    python benchmarks/colregs_consistency.py [--pairs 5000] [--seeds 0 1 2]

For comparison it also runs version 1's per-ship rule on the same geometries (the two-angle sector test with
closed edges, :class:`marinetraffic.gnc.colregs.SectorRule`, each ship gated in its own units), which is how
issue 10 measured 21.8 % disagreement.  Deterministic; a few seconds.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from marinetraffic.gnc import colregs
from marinetraffic.gnc.risk import cpa_relative

L, U = 230.0, 12.35  # KCS


def version_1_disagreement(g: dict) -> tuple[int, int]:
    """(risky pairs, pairs whose two per-ship v1 answers are not complementary) on the geometries ``g``."""
    rule = colregs.SectorRule()
    tol = rule.wrap_tolerance_rad
    rel = g["pos_b_m"] - g["pos_a_m"]
    dcpa, tcpa = cpa_relative(rel, g["vel_b_mps"] - g["vel_a_mps"])
    rng = np.hypot(rel[:, 0], rel[:, 1])
    p = colregs.ColregParams()

    def gate(length, speed):
        return ((tcpa > 0) & (tcpa <= p.tcpa_window_nd * length / speed) & (dcpa <= p.dcpa_threshold_L * length)
                & (rng <= p.encounter_range_L * length))

    theta_ab = colregs.relative_bearing(rel[:, 0], rel[:, 1], g["psi_a_rad"], tol)
    theta_ba = colregs.relative_bearing(-rel[:, 0], -rel[:, 1], g["psi_b_rad"], tol)
    a = colregs.planner_sector_codes(theta_ab, theta_ba, rule, gate(g["length_a_m"], g["speed_a_mps"]))
    b = colregs.planner_sector_codes(theta_ba, theta_ab, rule, gate(g["length_b_m"], g["speed_b_mps"]))
    sa = np.array([colregs.SECTOR_SITUATIONS[k].code for k in a])
    sb = np.array([colregs.SECTOR_SITUATIONS[k].code for k in b])
    risky = (sa != colregs.NONE) | (sb != colregs.NONE)
    return int(risky.sum()), int(np.count_nonzero(risky & (colregs.COMPLEMENT_CODE[sa] != sb)))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pairs", type=int, default=5000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    args = ap.parse_args(argv)
    print(f"| seed | pairs | risky | inconsistent (v2) | undecided (v2) | inconsistent (v1 rule) |")
    print("|---|---|---|---|---|---|")
    for seed in args.seeds:
        s = colregs.consistency_survey(args.pairs, seed, length_m=L, speed_mps=U)
        risky1, bad1 = version_1_disagreement(colregs.random_pairs(args.pairs, seed, L, U))
        print(f"| {seed} | {s.pairs} | {s.risky} | {s.inconsistent} | {s.undecided} ({100 * s.undecided_share:.1f} %) "
              f"| {bad1} of {risky1} ({100 * bad1 / max(risky1, 1):.1f} %) |")
    s = colregs.consistency_survey(args.pairs, args.seeds[0], length_m=L, speed_mps=U)
    print("situations of ship A (seed %d): " % args.seeds[0] + ", ".join(f"{k} {v}" for k, v in s.by_situation.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
