"""Write ``judge-crossing.csv``: a constructed AIS-like trajectory log (no real ships) for ``marinetraffic colregs
judge``, the worked example of docs/scoring.md, "Judging any trajectory".

Four ships, each reported at its own irregular times, positions in WGS 84 about 59.0 N, 10.6 E:

* Nordic Star (180 m, 6 m/s, north-bound) gives way to Ferry Bergen crossing from starboard: from 120 s it turns
  40 deg to starboard at 0.5 deg/s, passes astern and comes back to its course from 600 s.
* Ferry Bergen (length not reported, heading 270 at 7 m/s, set south by a 0.25 m/s current, so its course over
  ground is about 268 deg) stands on; its reports stop from 500 to 560 s.
* 15 km to the south, Kari (90 m, east-bound) and the coaster Odin (120 m, west-bound) meet head-on at 5 m/s: Kari
  turns 20 deg to starboard from 100 s, Odin holds on.

    python examples/judge_crossing_log.py
    marinetraffic colregs judge examples/judge-crossing.csv --origin 59.0,10.6
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from marinetraffic.scenario.tracks import WGS84_A_M, WGS84_F

LAT0, LON0 = 59.0, 10.6
DURATION_S = 1200


def to_lat_lon(x_m: float, y_m: float) -> tuple[float, float]:
    """The inverse of the local tangent plane the reader uses (marinetraffic.scenario.tracks.geodetic_to_local)."""
    e2 = WGS84_F * (2.0 - WGS84_F)
    s2 = math.sin(math.radians(LAT0)) ** 2
    meridional = WGS84_A_M * (1.0 - e2) / (1.0 - e2 * s2) ** 1.5
    prime_vertical = WGS84_A_M / math.sqrt(1.0 - e2 * s2)
    return (LAT0 + math.degrees(x_m / meridional),
            LON0 + math.degrees(y_m / (prime_vertical * math.cos(math.radians(LAT0)))))


def headings(start_deg: float, turn_at_s: int, back_at_s: int, offset_deg: float, rate_deg_s: float) -> np.ndarray:
    """Per-second headings: ``start``, a turn by ``offset`` from ``turn_at``, back to ``start`` from ``back_at``."""
    h = np.full(DURATION_S + 1, start_deg)
    for t in range(1, DURATION_S + 1):
        goal = start_deg + offset_deg if turn_at_s <= t < back_at_s else start_deg
        h[t] = h[t - 1] + float(np.clip(goal - h[t - 1], -rate_deg_s, rate_deg_s))
    return h


def sail(start_m, heading_deg: np.ndarray, speed_mps: float, set_mps=(0.0, 0.0)) -> np.ndarray:
    """Per-second positions from headings, a speed through the water and a current's set (north, east)."""
    pos = np.zeros((DURATION_S + 1, 2))
    pos[0] = start_m
    for t in range(1, DURATION_S + 1):
        psi = math.radians(heading_deg[t - 1])
        pos[t] = pos[t - 1] + speed_mps * np.array([math.cos(psi), math.sin(psi)]) + set_mps
    return pos


def main(out: Path | None = None) -> Path:
    rng = np.random.default_rng(7)
    star_h = headings(0.0, 120, 600, 40.0, 0.5)
    ferry_h = np.full(DURATION_S + 1, 270.0)
    kari_h = headings(90.0, 100, 700, 20.0, 0.8)
    odin_h = np.full(DURATION_S + 1, 270.0)
    ships = [  # name, positions, headings, speed over ground, length cell, report interval and jitter, first report
        ("Nordic Star", sail((0.0, 0.0), star_h, 6.0), star_h, 6.0, "180", 15, 3, 0.0),
        ("Ferry Bergen", sail((4000.0 + 0.25 * 667, 4667.0), ferry_h, 7.0, (-0.25, 0.0)), ferry_h,
         math.hypot(7.0, 0.25), "", 10, 2, 4.0),
        ("Kari", sail((-15000.0, -3000.0), kari_h, 5.0), kari_h, 5.0, "90", 20, 4, 0.0),
        ("Odin", sail((-15000.0, 3000.0), odin_h, 5.0), odin_h, 5.0, "120", 30, 4, 0.0),
    ]
    rows = []
    for name, pos, heading, sog, length, every, jitter, first in ships:
        t = first
        while t <= DURATION_S:
            k = int(round(t))
            if not (name == "Ferry Bergen" and 500 <= k <= 560):  # a minute without reports
                lat, lon = to_lat_lon(*pos[k])
                rows.append((k, name, f"{k},{name},{lat:.7f},{lon:.7f},{heading[k]:.1f},{sog:.2f},{length}"))
            t += every + int(rng.integers(-jitter, jitter + 1))
    rows.sort()
    out = Path(__file__).with_name("judge-crossing.csv") if out is None else Path(out)
    out.write_text("# A constructed AIS-like log (no real ships), written by judge_crossing_log.py; positions in "
                   "WGS 84.\n# Nordic Star gives way to Ferry Bergen (length unknown, silent from 500 to 560 s); "
                   "15 km south, Kari and Odin meet head-on.\n"
                   "t_s,ship,lat_deg,lon_deg,heading_deg,speed_mps,length_m\n" + "\n".join(r[2] for r in rows) + "\n")
    return out


if __name__ == "__main__":
    print(f"wrote {main()}")
