"""Hard physical and numerical bounds of scenario quantities: what validates, runs (no NaN, no hang, no crash).

These are errors, checked on every compiled sample in SI units (a value in ``L`` or ``U`` is only a number once the
reference ship is known).  They are deliberately wide: a model's *validity envelope* (where its results can be
trusted) is a separate, narrower set of warnings.  Each bound says why it is where it is.
"""

from __future__ import annotations

MAX_MAGNITUDE = 1.0e9
"""Any number written in a scenario file (before units): far above every physical quantity here (1e9 s is 32 years,
1e9 m beyond the Moon), far below float overflow, so that sums and differences of two values (a uniform's width,
choice weights' sum) stay finite."""

MAX_COORDINATE_M = 1.0e6
"""|x| and |y| of every position, waypoint, polygon corner and obstacle centre: 1000 km, beyond any harbour or strait
scene; a flat local frame does not reach further (and 1e308 m made NaN observations)."""

MAX_DISTANCE_M = 1.0e6
"""Radii, ranges, clearances and separations (the same reach as the coordinates)."""

MAX_POSITION_NOISE_M = 1.0e4
MAX_VELOCITY_NOISE_MPS = 20.0
"""Sensor noise standard deviations: 10 km and 20 m/s are already noise without signal."""

MAX_SHIP_SPEED_U = 3.0
"""Speed of a ship moved by the MMG model (agent and autopilot ships), in its own design speed: three times the
design speed still integrates stably with every catalogue hull (checked at 0.25 L/U sub-steps); 10 000 kn diverged at
step 0."""

MAX_KINEMATIC_SPEED_MPS = 40.0
"""Speed of a ship moved kinematically (constant and generated obstacles): 78 kn, faster than any displacement
ship."""

MAX_CURRENT_MPS = 10.0
"""Tidal races peak near 8 m/s (Saltstraumen)."""

MAX_ANGLE_DEG = 3600.0
"""|angle| as written (ten turns): angles are wrapped, but a huge one has lost every digit of its direction."""

MAX_STEP_S = 600.0
"""The decision interval: ten minutes (the paper's is 0.3 L/U, 5.6 s for KCS)."""

MAX_SUBSTEP_ND = 0.25
"""The integrator's largest sub-step in each ship's own L/U (default 0.1): at 0.5 L/U the explicit integrator diverges
for KVLCC2 at speed."""

MAX_SUBSTEPS_PER_STEP = 1000
"""Sub-steps of one ship in one decision step (default 3): with the step and episode-length bounds, an episode has at
most 1e9 integrator sub-steps per ship instead of the days that max_substep 1e-9 s asked for."""

MAX_EPISODE_STEPS = 1_000_000
"""Decision steps of an episode (also the bound of ``time_limit / step``)."""

MAX_TRACK_START_S = 1.0e7
"""|track start| (116 days into a recording)."""

MAX_ORIGIN_LATITUDE_DEG = 85.0
"""A local flat-earth frame (tracks.py) needs cos(latitude) well away from 0; beyond 85 deg a degree of longitude
is under 10 km and the mapping's error grows fast (a latitude of 95 deg made NaN observations)."""

MAX_ORIGIN_LONGITUDE_DEG = 360.0

MAX_TRACK_RANGE_M = 200_000.0
"""A lat/lon track's points lie within 200 km of the stated origin, where the flat-earth mapping is still within a
ship's length of the truth at mid latitudes; farther points mean a wrong origin."""

MAX_REWARD = 1.0e6
"""|every reward constant|: a reward of 1e308 overflows a return in two steps."""

MIN_DIVISOR = 1.0e-3
"""Reward constants that divide (the cross-track scale in L^2, the distance divisor in L) are at least this."""

MAX_COURSE_GAIN = 1.0e3
"""The course reward's exponent gain: exp(-gain |chi_e|) with gain in [0, 1e3] stays in [0, 1]."""

MAX_TIME_S = 1.0e7
"""Any other time (arrival times of generators, peak periods have their own bounds)."""
