"""The engine telegraph: a speed command as a fraction of a hull's validated speed range, turned into a propeller
rpm command inside the hull's engine range.

A speed fraction s in [-1, 1] means (piecewise linear, two pieces):

* s = -1: the hull's lowest validated steady speed ("stop"; ``Envelope.service_speed_nd[0]``: 0 for
  ``kcs-mmg-standard`` and ``kvlcc2``, 0.9 U0 for ``kcs``, whose model is validated near its design speed only);
* s = 0: the design speed U0, at the hull's design rpm (exactly the rpm every ship starts with at U0, so a speed
  command of 0 leaves a design-speed ship as it is);
* s = +1: the highest validated steady speed the engine reaches: the lower of ``service_speed_nd[1]`` (1.3 U0 for
  every catalogue hull) and the steady speed at full ahead (110 % of the design rpm: 1.10 U0).

The rpm is interpolated between the three rpm anchors (the straight-run rpm of each anchor speed,
:func:`marinetraffic.sim.dynamics.steady_rps`).  In a straight run every catalogue hull's steady speed is
proportional to its rpm (resistance and thrust both scale with speed squared at a fixed advance ratio; measured by
``benchmarks/speed_rpm.py``: the settled speed is the commanded one to 2e-4 U0), so the command is piecewise linear
in speed as well.  The ship reaches the commanded speed through the propeller's lag and rate limit
(:mod:`marinetraffic.sim.dynamics.kernel`) and its own inertia; a turn, a current or wind make it settle away from
it (the command is an rpm, not a speed autopilot), within the hull's validated range, since the rpm anchors never
leave it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import dynamics
from .vessels import Vessel


@dataclass(frozen=True)
class Telegraph:
    """One hull's speed-command mapping (:func:`for_vessel`): anchor speeds (m/s) and their rpm (rev/s)."""

    vessel: str
    speed_low_mps: float
    speed_design_mps: float
    speed_high_mps: float
    rps_low: float
    rps_design: float
    rps_high: float

    def rps(self, fraction: float) -> float:
        """The propeller command (rev/s) for a speed fraction in [-1, 1] (the caller checks the range)."""
        if fraction >= 0.0:
            return self.rps_design + fraction * (self.rps_high - self.rps_design)
        return self.rps_design + fraction * (self.rps_design - self.rps_low)

    def speed_mps(self, fraction: float) -> float:
        """The straight-run steady speed (m/s) that a speed fraction commands."""
        if fraction >= 0.0:
            return self.speed_design_mps + fraction * (self.speed_high_mps - self.speed_design_mps)
        return self.speed_design_mps + fraction * (self.speed_design_mps - self.speed_low_mps)


def for_vessel(vessel: Vessel) -> Telegraph:
    """The speed-command mapping of a catalogue hull; a hull without an envelope has no validated speed range
    besides its design point, so every fraction commands the design rpm."""
    u0 = vessel.design_speed_mps
    if vessel.envelope is None:
        return Telegraph(vessel.name, u0, u0, u0, vessel.design_rps, vessel.design_rps, vessel.design_rps)
    low_nd, high_nd = vessel.envelope.service_speed_nd
    # The design point is the hull's own design rpm; the anchors scale the straight-run relation through it (for
    # kcs, 115.5 rpm holds 0.9998 U0 where the resistance balance says 115.52 rpm: the anchors keep that ratio).
    scale = vessel.design_rps / dynamics.steady_rps(vessel, u0)
    rps_low = scale * dynamics.steady_rps(vessel, low_nd * u0)
    rps_top = scale * dynamics.steady_rps(vessel, high_nd * u0)
    rps_high = min(rps_top, vessel.rps_ahead_max)
    # The steady speed is proportional to rpm in a straight run, so the engine-limited top speed follows.
    speed_high = high_nd * u0 * rps_high / rps_top if rps_top > 0.0 else u0
    return Telegraph(vessel.name, low_nd * u0, u0, speed_high, rps_low, vessel.design_rps, rps_high)


def rps_of_fractions(fraction: np.ndarray, rps_low: np.ndarray, rps_design: np.ndarray,
                     rps_high: np.ndarray) -> np.ndarray:
    """:meth:`Telegraph.rps` of many ships at once (the batched env's copies, each its own hull's anchors): the same
    two pieces with the same floating-point operations in the same order, so each entry equals the scalar method's
    result bit for bit (tested)."""
    return np.where(fraction >= 0.0, rps_design + fraction * (rps_high - rps_design),
                    rps_design + fraction * (rps_design - rps_low))


__all__ = ["Telegraph", "for_vessel", "rps_of_fractions"]
