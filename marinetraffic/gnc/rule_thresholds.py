"""The Rule 16 / Rule 17 stage thresholds that the compliance judge (:mod:`marinetraffic.evaluation.compliance`) and
the SB-MPC v2 planner (:mod:`marinetraffic.gnc.sbmpc`) must share: one owner, so that the planner's "early stage",
"failing" and "has acted" can never drift from the judge's.  In own ship lengths L and L/U; the sources of each value
are given with :class:`marinetraffic.evaluation.compliance.ComplianceParams` (and ``docs/scoring.md``, "Compliance
v2").  A changed value changes the judge: it is a new compliance version.

``gnc`` may not import ``evaluation``; both import this module.
"""

from __future__ import annotations

EARLY_RANGE_L = 24.0
"""Rule 16, early action: it starts at a range of at least this (and a TCPA of at least :data:`EARLY_TCPA_ND`)."""

EARLY_TCPA_ND = 16.0
"""Rule 16, early action: the TCPA (L/U) at or beyond which it starts, with the range of :data:`EARLY_RANGE_L`."""

TCPA_ALONE_FACTOR = 2.0
"""A TCPA of this many times a stage's TCPA meets the stage whatever the range (slow closing speeds)."""

TURN_DETECT_DEG = 5.0
"""An alteration of course counts from this (deg); a stand-on ship holds course within it."""

HOLD_SPEED_CHANGE = 0.15
"""A speed change of this fraction counts as an action; a stand-on ship keeps its speed within it."""
