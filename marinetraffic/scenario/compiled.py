"""The compiled scenario: what the loader produces and the world consumes.

Everything here is SI and radians, immutable, and fully sampled: randomised values in a scenario file have been
drawn from the reset seed already.  Nothing downstream of this module reads YAML or knows about units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

CONTROL_AGENT = "agent"
CONTROL_AUTOPILOT = "autopilot"
CONTROL_CONSTANT = "constant"
CONTROL_REPLAY = "replay"
CONTROLS = (CONTROL_AGENT, CONTROL_AUTOPILOT, CONTROL_CONSTANT, CONTROL_REPLAY)


def _frozen_array(values, shape_tail: tuple[int, ...] = ()) -> np.ndarray:
    array = np.array(values, dtype=np.float64)
    if shape_tail and array.size == 0:
        array = array.reshape((0, *shape_tail))
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class ReplayTrack:
    """Timed positions a ``replay`` ship follows (linear interpolation; held at the ends)."""

    t_s: np.ndarray  # (K,), strictly increasing
    x_m: np.ndarray  # (K,)
    y_m: np.ndarray  # (K,)


@dataclass(frozen=True)
class VesselSpec:
    """One ship at the start of an episode.

    ``type`` names a catalogue hull (:mod:`marinetraffic.sim.vessels`).  ``agent`` and ``autopilot`` ships move by the
    MMG model of that hull; ``constant`` and ``replay`` ships move kinematically and use the hull only for their
    outline, unless ``radius_m`` is set, in which case they are circles of that radius (the paper's dynamic
    obstacles of size S_obs).
    """

    name: str
    type: str
    control: str
    x_m: float
    y_m: float
    psi_rad: float
    speed_mps: float
    route_m: np.ndarray  # (K, 2) waypoints, the last is the destination; (0, 2) for ships without a route
    # autopilot ships: the encounter behaviour on top of LOS-PID (schema.AVOID_MODELS; "none" holds course and speed)
    avoid_model: str = "none"
    radius_m: float | None = None
    replay: ReplayTrack | None = None

    @property
    def avoid(self) -> bool:
        """Whether the ship reacts to encounters at all (any model but ``none``)."""
        return self.avoid_model != "none"


@dataclass(frozen=True)
class CircleObstacle:
    x_m: float
    y_m: float
    radius_m: float
    name: str = ""  # the scenario file's name for it, if any


@dataclass(frozen=True)
class PolygonObstacle:
    vertices_m: np.ndarray  # (K, 2), x north / y east, not closed (first vertex not repeated)
    name: str = ""  # the scenario file's name for it, if any


def static_body_names(circles: Sequence[str] = (), polygons: Sequence[str] = (),
                      land: Sequence[str] = ()) -> tuple[str, ...]:
    """The one naming rule for static bodies, given their scenario names ("" for unnamed) per kind: in the order the
    episode record and the collision world stack them (circles, then polygons, then land), each its scenario name,
    else ``circle[i]`` / ``polygon[i]`` / ``land[i]`` with ``i`` counted within its kind.  The env reports
    collisions, the metrics their per-body clearances and the paper table its nearest body by these names."""
    return (tuple(n or f"circle[{i}]" for i, n in enumerate(circles))
            + tuple(n or f"polygon[{i}]" for i, n in enumerate(polygons))
            + tuple(n or f"land[{i}]" for i, n in enumerate(land)))


@dataclass(frozen=True)
class Termination:
    success_radius_m: float  # paper: 0.5 L of the destination
    waypoint_radius_m: float  # leg switching radius for agents (default: the success radius)
    safety_radius_m: float = 0.0  # 0: collision is hull contact; > 0: centre distance below this also counts
    wandering: bool = True  # the paper's eq. 11
    max_steps: int = 160
    waypoint_acceptance: str = "paper"  # "paper" (0.5 L circle, eq. 11 per leg) or "along-track"


@dataclass(frozen=True)
class Rewards:
    """The paper's reward (Section 3.3-3.4); every constant configurable from the scenario."""

    cross_track_scale_L2: float = 12.5  # r1 = 2 exp(-d_c^2 / 12.5) - 1, d_c in L
    course_gain: float = 10.0  # r2 = 1.3 exp(-10 |chi_e|) - 0.3
    course_amplitude: float = 1.3
    course_offset: float = 0.3
    distance_divisor_L: float = 4.0  # r3 = -d_wp / 4
    goal: float = 20.0
    collision_static: float = -100.0
    collision_moving: float = -200.0
    wandering: float = 0.0  # the paper gives no terminal reward for wandering


@dataclass(frozen=True)
class Sensing:
    """Optional sensing realism on the obstacle part of the observation (off by default)."""

    detection_range_m: float = math.inf
    position_noise_m: float = 0.0
    velocity_noise_mps: float = 0.0


@dataclass(frozen=True)
class WindSpec:
    """A uniform wind: mean ``speed_mps`` at 10 m coming *from* ``from_rad`` (compass); NPD gusts when ``gusts``,
    their phases seeded by ``seed`` (drawn from the episode seed)."""

    speed_mps: float
    from_rad: float
    gusts: bool = False
    seed: int = 0


@dataclass(frozen=True)
class WavesSpec:
    """A long-crested JONSWAP sea: significant height ``hs_m``, peak period ``tp_s``, coming *from* ``from_rad``
    (compass); ``seed`` fixes the phases of a drawn surface (the mean forces do not depend on it)."""

    hs_m: float
    tp_s: float
    from_rad: float
    seed: int = 0


@dataclass(frozen=True)
class ScenarioInstance:
    """One fully sampled episode definition."""

    id: str
    family: str
    description: str
    content_hash: str
    seed: int | None
    dt_s: float
    max_substep_nd: float
    reference_length_m: float
    reference_speed_mps: float
    current_mps: tuple[float, float]
    vessels: tuple[VesselSpec, ...]
    circles: tuple[CircleObstacle, ...] = ()
    polygons: tuple[PolygonObstacle, ...] = ()
    land: tuple[PolygonObstacle, ...] = ()
    boundary: PolygonObstacle | None = None
    termination: Termination = field(default_factory=lambda: Termination(115.0, 115.0))
    rewards: Rewards = field(default_factory=Rewards)
    sensing: Sensing = field(default_factory=Sensing)
    tags: tuple[str, ...] = ()
    reference_ship: str = "kcs"  # catalogue name of the ship that defines L and U in the scenario file
    wind: WindSpec | None = None  # None: no wind (not even the air resistance of the ships' own motion)
    waves: WavesSpec | None = None  # None: calm water

    @property
    def agents(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.vessels if v.control == CONTROL_AGENT)

    @property
    def max_steps(self) -> int:
        return self.termination.max_steps

    @property
    def static_names(self) -> tuple[str, ...]:
        """Names of the static bodies, circles then polygons then land (:func:`static_body_names`)."""
        return static_body_names([o.name for o in self.circles], [o.name for o in self.polygons],
                                 [o.name for o in self.land])
