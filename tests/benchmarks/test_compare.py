"""benchmarks/compare.py reads the rows that the benchmark scripts print, old layout and new."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

COMPARE = runpy.run_path(str(Path(__file__).resolve().parents[2] / "benchmarks" / "compare.py"))

# benchmarks/dynamics.py since issue 12 (the wind-and-waves kernel beside the calm one).
DYNAMICS_NOW = """\
load average 2.31 (CPU time of this process)
 vessels   numba us/vessel-step  wind+waves  ratio   pure Python us/vessel-step  speed-up
       1                  1.912       2.310  1.21x                        412.7      216x
    1000                  0.571       0.822  1.44x                        388.0      680x
single vessel through dynamics.step (public wrapper): 3.05 us per call
targets: <= 2 us per vessel-step at 1 000 vessels, <= 5 us for a single vessel; wind and waves within 1.5x of calm
"""

# benchmarks/dynamics.py of 0.1 (no weather column).
DYNAMICS_0_1 = """\
 vessels   numba us/vessel-step   pure Python us/vessel-step  speed-up
       1                  2.100                        420.0      200x
    1000                  0.630                        400.0      635x
single vessel through dynamics.step (public wrapper): 3.40 us per call
"""


def test_the_rows_with_wind_and_waves_are_parsed():
    figures = COMPARE["parse_dynamics"](DYNAMICS_NOW)
    assert figures == {
        "numba, 1 vessel(s)": (1.912, "us/vessel-step"),
        "numba wind+waves, 1 vessel(s)": (2.310, "us/vessel-step"),
        "pure Python, 1 vessel(s)": (412.7, "us/vessel-step"),
        "numba, 1000 vessel(s)": (0.571, "us/vessel-step"),
        "numba wind+waves, 1000 vessel(s)": (0.822, "us/vessel-step"),
        "pure Python, 1000 vessel(s)": (388.0, "us/vessel-step"),
        "dynamics.step, 1 vessel": (3.05, "us/call"),
    }


def test_the_rows_of_0_1_are_still_parsed():
    figures = COMPARE["parse_dynamics"](DYNAMICS_0_1)
    assert figures["numba, 1000 vessel(s)"] == (0.630, "us/vessel-step")
    assert figures["pure Python, 1000 vessel(s)"] == (400.0, "us/vessel-step")
    assert "numba wind+waves, 1000 vessel(s)" not in figures
    assert len(figures) == 5


@pytest.mark.parametrize("unit", ["us/vessel-step", "us/call"])
def test_dynamics_units_are_times(unit):
    assert COMPARE["_lower_is_better"](unit) is True
