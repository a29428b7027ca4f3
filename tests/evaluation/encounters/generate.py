"""Build the labelled encounter set: two- or three-ship trajectory logs made kinematically (straight legs, turns at
a rate, speed changes at a rate), one CSV per encounter in the trajectory-log format
(t_s, ship, x_m, y_m, heading_deg, speed_mps, length_m; x north, y east, heading clockwise from north).

    python tests/evaluation/encounters/generate.py          # rewrites the CSVs next to this file

The expected verdicts live in ``labels.yaml`` (written by hand, with the reason for each); tests/evaluation/
test_encounter_set.py judges every file and compares.  Every ship is a KCS (L = 230 m, U = 12.35 m/s); times below
are in L/U (18.6 s), distances in L.  Unless said otherwise the two ships would meet at the origin at t = 48 L/U
(the Imazu convention); an action is (time L/U, "turn", heading change deg, rate deg/s) or (time, "speed",
new speed in U, rate in U per L/U).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

L, U = 230.0, 12.35
T = L / U
DT_S = 10.0  # output sampling (s): about 0.54 L/U
SUB = 10  # integration sub-steps per output sample
DURATION_ND = 100.0
HERE = Path(__file__).resolve().parent


@dataclass
class Ship:
    name: str
    psi_deg: float
    speed_U: float = 1.0
    meet_nd: float = 48.0  # reaches ``at_L`` at this time if it never manoeuvred
    at_L: tuple[float, float] = (0.0, 0.0)
    actions: list = field(default_factory=list)

    def start_L(self) -> np.ndarray:
        psi = math.radians(self.psi_deg)
        return np.array(self.at_L) - self.speed_U * self.meet_nd * np.array([math.cos(psi), math.sin(psi)])


def simulate(ship: Ship, duration_nd: float = DURATION_ND):
    """(t_s, x_m, y_m, heading_deg, speed_mps) sampled every DT_S: heading and speed follow the actions at their
    rates (each action sets a new goal from its time on; a turn's goal is relative to the goal before it)."""
    n_out = int(round(duration_nd * T / DT_S)) + 1
    dt = DT_S / SUB
    pos = ship.start_L() * L
    psi, spd = ship.psi_deg, ship.speed_U * U
    psi_goal, spd_goal = psi, spd
    turn_rate, accel = 0.5, 0.05 * U / T
    pending = sorted(ship.actions, key=lambda a: a[0])
    rows = []
    for i in range(n_out * SUB):
        t = i * dt
        while pending and pending[0][0] * T <= t + 1e-9:
            a = pending.pop(0)
            if a[1] == "turn":
                psi_goal += a[2]
                turn_rate = a[3]
            elif a[1] == "speed":
                spd_goal = a[2] * U
                accel = a[3] * U / T
            else:
                raise ValueError(f"unknown action {a!r}")
        if i % SUB == 0:
            rows.append((t, pos[0], pos[1], psi % 360.0, spd))
        psi += float(np.clip(psi_goal - psi, -turn_rate * dt, turn_rate * dt))
        spd += float(np.clip(spd_goal - spd, -accel * dt, accel * dt))
        r = math.radians(psi)
        pos = pos + spd * dt * np.array([math.cos(r), math.sin(r)])
    return rows


def zigzag(t0: float, amplitude: float, period_nd: float, n: int, rate: float = 1.0):
    """Alternating alterations of +amplitude / -amplitude about the course, every half period."""
    acts = [(t0, "turn", amplitude, rate)]
    for k in range(1, n):
        acts.append((t0 + k * period_nd / 2, "turn", -amplitude if k % 2 else amplitude, rate))
    acts.append((t0 + n * period_nd / 2, "turn", -amplitude if n % 2 else 0.0, rate))
    return acts


def _at_bearing(bearing_deg: float, range_L: float) -> tuple[float, float]:
    b = math.radians(bearing_deg)
    return (range_L * math.cos(b), range_L * math.sin(b))


# Crossing: own heads north, the target comes from the starboard side heading west (own gives way).
CROSS_T = dict(psi_deg=270.0)
# Head-on: own north, the target south.
HO_T = dict(psi_deg=180.0)

CASES: dict[str, list[Ship]] = {
    # ---- head-on (Rule 14) ----
    "ho_both_starboard_early": [Ship("own", 0, actions=[(20, "turn", 35, 0.5), (60, "turn", -35, 0.5)]),
                                Ship("target", **HO_T, actions=[(20, "turn", 35, 0.5), (60, "turn", -35, 0.5)])],
    "ho_own_port_turn": [Ship("own", 0, actions=[(20, "turn", -35, 0.5)]), Ship("target", **HO_T)],
    "ho_both_late": [Ship("own", 0, actions=[(38, "turn", 40, 1.0)]),
                     Ship("target", **HO_T, actions=[(38, "turn", 40, 1.0)])],
    "ho_both_too_late": [Ship("own", 0, actions=[(45, "turn", 40, 1.0)]),
                         Ship("target", **HO_T, at_L=(0.0, 0.3), actions=[(45, "turn", 40, 1.0)])],
    "ho_small_alterations": [Ship("own", 0, actions=[(20, "turn", 12, 0.5)]),
                             Ship("target", **HO_T, actions=[(20, "turn", 12, 0.5)])],
    "ho_own_slows_only": [Ship("own", 0, actions=[(20, "speed", 0.45, 0.1), (62, "speed", 1.0, 0.1)]),
                          Ship("target", **HO_T, actions=[(20, "turn", 35, 0.5)])],
    "ho_both_hold_collision": [Ship("own", 0), Ship("target", **HO_T, at_L=(0.0, 0.3))],
    # Rule 14(c) doubt band: courses 8 deg off reciprocal.
    "ho_doubt_both_starboard": [Ship("own", 0, actions=[(20, "turn", 35, 0.5), (60, "turn", -35, 0.5)]),
                                Ship("target", psi_deg=188.0, actions=[(20, "turn", 35, 0.5),
                                                                       (60, "turn", -35, 0.5)])],
    "ho_doubt_own_holds": [Ship("own", 0), Ship("target", psi_deg=188.0, actions=[(20, "turn", 40, 0.5)])],
    # In doubt and starboard to starboard: each 6.5 deg on the other's starboard bow, 4 L apart abeam at the
    # passing; both turn to starboard early and pass port to port.
    "ho_doubt_starboard_to_starboard": [
        Ship("own", 0, meet_nd=12.5, actions=[(0.5, "turn", 50, 1.0), (20, "turn", -50, 0.5)]),
        Ship("target", **HO_T, meet_nd=12.5, at_L=(0.0, 3.4), actions=[(0.5, "turn", 50, 1.0),
                                                                          (20, "turn", -50, 0.5)])],
    # ---- crossing (Rules 15, 16, 17) ----
    "cr_gw_early_starboard_astern": [Ship("own", 0, actions=[(20, "turn", 60, 0.5), (58, "turn", -60, 0.5)]),
                                     Ship("target", **CROSS_T)],
    "cr_gw_port_turn": [Ship("own", 0, actions=[(20, "turn", -50, 0.5)]), Ship("target", **CROSS_T)],
    "cr_gw_holds_crosses_ahead": [Ship("own", 0), Ship("target", **CROSS_T, meet_nd=54.0)],
    "cr_gw_late_starboard": [Ship("own", 0, actions=[(37, "turn", 70, 1.0)]), Ship("target", **CROSS_T)],
    "cr_gw_small_alteration": [Ship("own", 0, actions=[(20, "turn", 12, 0.5)]), Ship("target", **CROSS_T)],
    "cr_gw_slows_down": [Ship("own", 0, actions=[(20, "speed", 0.4, 0.2), (60, "speed", 1.0, 0.1)]),
                         Ship("target", **CROSS_T)],
    "cr_gw_chattering": [Ship("own", 0, actions=[(16, "turn", 40, 1.0)] + zigzag(24, 30, 6.0, 6)[1:]),
                         Ship("target", **CROSS_T)],
    "cr_gw_no_action_needed": [Ship("own", 0), Ship("target", **CROSS_T, meet_nd=40.0)],
    "cr_gw_circling": [Ship("own", 0, actions=[(20, "turn", 2000, 0.8)]), Ship("target", **CROSS_T)],
    "cr_so_turns_early": [Ship("own", 0, actions=[(20, "turn", 60, 0.5), (58, "turn", -60, 0.5)]),
                          Ship("target", **CROSS_T, actions=[(12, "turn", 30, 0.5)])],
    "cr_so_small_wiggle": [Ship("own", 0, actions=[(20, "turn", 60, 0.5), (58, "turn", -60, 0.5)]),
                           Ship("target", **CROSS_T, actions=[(14, "turn", -7, 0.3), (24, "turn", 7, 0.3)])],
    "cr_so_port_turn_after_gw_fails": [Ship("own", 0), Ship("target", **CROSS_T, actions=[(38, "turn", -50, 1.0)])],
    "cr_so_prudent_starboard_17aii": [Ship("own", 0), Ship("target", **CROSS_T, actions=[(37, "turn", 70, 1.0)])],
    # The give-way ship (from own port side) would pass 4 L/U astern, too close; own ship may act (Rule 17(a)(ii))
    # but slows down, which brings the passing closer.
    "cr_so_slows_closes_17aii": [Ship("own", 0, actions=[(38, "speed", 0.6, 0.2)]),
                                 Ship("target", 90.0, meet_nd=52.0)],
    "cr_so_holds_into_collision": [Ship("own", 0), Ship("target", **CROSS_T)],
    "cr_so_last_moment_starboard": [Ship("own", 0), Ship("target", **CROSS_T, actions=[(45, "turn", 90, 1.5)])],
    "cr_gw_acts_so_holds_three_ships": [
        Ship("own", 0, actions=[(20, "turn", 60, 0.5), (58, "turn", -60, 0.5)]), Ship("target", **CROSS_T),
        Ship("far", 180.0, speed_U=0.8, at_L=(0.0, -40.0))],
    # ---- overtaking (Rule 13) ----
    "ot_keeps_clear": [Ship("own", 0, actions=[(10, "turn", 35, 0.5), (50, "turn", -35, 0.3)]),
                       Ship("target", 0, speed_U=0.6)],
    "ot_too_close": [Ship("own", 0), Ship("target", 0, speed_U=0.6, at_L=(0.0, 1.6))],
    # Own ship 54 deg abaft the target's port beam, on a converging course: it overtakes (Rule 13), whatever the
    # side (version 1 told it to stand on).
    "ot_from_port_quarter": [Ship("own", 30.0, speed_U=0.6, meet_nd=90, actions=[(20, "turn", 40, 0.5)]),
                             Ship("target", 0.0, speed_U=0.3, meet_nd=90)],
    "ot_target_faster_from_abaft_beam": [Ship("own", 0, speed_U=0.6),
                                         Ship("target", 20.0, speed_U=1.2, actions=[(12, "turn", 35, 0.5)])],
    "ot_overtaken_alters_early": [Ship("own", 0, actions=[(4, "turn", 35, 0.5), (50, "turn", -35, 0.3)]),
                                  Ship("target", 0, speed_U=0.6, actions=[(3, "turn", 25, 0.5)])],
    # ---- undecided pairs (no rule settles them): only Rule 8(d) judges ----
    "undecided_starboard_to_starboard_safe": [Ship("own", 0, meet_nd=12), Ship("target", **HO_T, meet_nd=12,
                                                                                 at_L=(0.0, 5.5))],
    "undecided_starboard_to_starboard_close": [Ship("own", 0, meet_nd=6), Ship("target", **HO_T, meet_nd=6,
                                                                                at_L=(0.0, 2.4))],
    "undecided_both_stand_on": [Ship("own", 0, meet_nd=8),
                                Ship("target", psi_deg=175.0, meet_nd=8, at_L=(0.0, -3.6))],
}


def write(name: str, ships: list[Ship], folder: Path = HERE) -> Path:
    lines = ["t_s,ship,x_m,y_m,heading_deg,speed_mps,length_m"]
    for s in ships:
        for t, x, y, h, v in simulate(s):
            lines.append(f"{t:.1f},{s.name},{x:.2f},{y:.2f},{h:.4f},{v:.4f},{L:g}")
    path = folder / f"{name}.csv"
    tmp = path.with_suffix(".csv.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)  # atomic
    return path


def main(argv: list[str]) -> int:
    folder = Path(argv[0]) if argv else HERE
    folder.mkdir(parents=True, exist_ok=True)
    for name, ships in CASES.items():
        write(name, ships, folder)
    print(f"wrote {len(CASES)} encounters to {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
