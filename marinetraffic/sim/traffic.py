"""Scripted traffic in encounters: the ``avoid`` models of autopilot ships, and contacts between scripted ships.

Every autopilot ship follows its route with ALOS guidance and the PID autopilot (:mod:`marinetraffic.sim.world`);
its compiled ``avoid_model`` (:attr:`marinetraffic.scenario.compiled.VesselSpec.avoid_model`) decides what it does
about other ships on top of that.  The models (:data:`AVOID_MODELS`):

* ``none``: holds course and speed, whatever happens (the stand-on ship that never acts: it tests an agent's
  Rule 17 duties).  As ``avoid: false``.
* ``sbmpc-v1``: the version-1 SB-MPC (:class:`marinetraffic.gnc.avoidance.SbMpc`), exactly as in 0.1 (course
  offsets added to the guidance course; the land reaches it only as bounding circles).  ``avoid: true`` in format 1.
* ``sbmpc``: SB-MPC version 2 with the scenario's chart (land, static obstacles and the area boundary as a grounding
  cost): it never turns onto land it can see.  ``avoid: true`` in format 2.  Its course offsets are relative to the
  path angle, so the autopilot is given pi_p + offset; an offset of exactly 0 (the nominal behaviour) leaves the
  ship on its ALOS guidance course.  Its speed factor P scales the propeller: the rpm command is the rpm that holds
  P times the ship's start speed in a straight run, through the engine telegraph (:mod:`marinetraffic.sim.telegraph`),
  that speed kept inside the hull's validated range the engine reaches: :func:`rpm_for_speed_factor`.
* ``port-turn``: a documented non-compliant ship (COLREG Rules 14, 15 and 17(c) all forbid what it does).  It
  watches every other ship in the water with the pair rule of :func:`marinetraffic.gnc.colregs.classify_pair`
  (version-2 risk gate: 0 < TCPA <= 64 L/U, DCPA <= 8 L, range <= 100 L in the pair's units).  An encounter opens
  when the gate opens for a pair, whatever the situation, and lasts until that ship is passed (TCPA <= 0 with the
  present velocities) or beyond the gate's range, or has left the water.  While any encounter is open the ship
  steers the fixed course pi_p - :data:`PORT_TURN_OFFSET_DEG` (30 deg to port of its leg's path angle); after the
  last one closes its guidance brings it back to its route.  It does not look at land.

The planner behind ``sbmpc`` is chosen in one place, :func:`land_aware_planner`.

Contacts.  Hull contact between two scripted ships (autopilot, constant or replay; circular ships by their
circles) is a :class:`TrafficContact` event, one per pair each time the two start touching (a pair that stays in
contact over several steps is one event).  The ships are not stopped: traffic is the setting, not the subject.  A
contact in which a ship that was meant to avoid takes part (an autopilot ship whose model is not ``none``) is a
*scenario fault*: the scenario, not the policy under test, put the traffic on a collision course it cannot resolve.
Where both ships hold their course by design (:func:`holds_course_by_design`: ``constant``, ``replay``, model
``none``; the Imazu targets all meet at the origin by construction) the contact is recorded and nothing more.
Contacts of agent ships are the agents' collisions and are reported as such (:class:`marinetraffic.sim.world.
Contact`), not here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..gnc import colregs
from ..scenario.compiled import CONTROL_AUTOPILOT, CONTROL_CONSTANT, CONTROL_REPLAY
from . import telegraph

MODEL_NONE = "none"
MODEL_SBMPC = "sbmpc"
MODEL_SBMPC_V1 = "sbmpc-v1"
MODEL_PORT_TURN = "port-turn"
AVOID_MODELS = (MODEL_NONE, MODEL_SBMPC, MODEL_SBMPC_V1, MODEL_PORT_TURN)

PORT_TURN_OFFSET_DEG = 30.0
"""The port-turn ship's course during an encounter: this far to port of its leg's path angle."""

EVENT_TRAFFIC_CONTACT = "traffic-contact"


def holds_course_by_design(spec) -> bool:
    """Whether a scripted ship never reacts to anyone: ``constant`` and ``replay`` ships, and autopilot ships with
    model ``none``.  Agents are not scripted and are never "by design"."""
    if spec.control in (CONTROL_CONSTANT, CONTROL_REPLAY):
        return True
    return spec.control == CONTROL_AUTOPILOT and spec.avoid_model == MODEL_NONE


# ---- the planner behind "sbmpc" -------------------------------------------------------------------------------

def land_aware_planner(instance):
    """The planner of model ``sbmpc`` and the chart it plans with, ``(planner, chart)``; chart None means the
    planner sees no chart, and the world then gives it the static bodies as circles (as version 1 gets them).

    SB-MPC version 2 (:mod:`marinetraffic.gnc.sbmpc`) with the scenario's chart (:mod:`marinetraffic.gnc.chart`:
    land, static bodies, the boundary), so avoiding traffic never plans onto land it can see.  The world passes
    version 2's optional speed references: the nominal speed (the ship's start speed, what "keep" means) and the
    floor of "slow" and "stop" (the lowest speed the engine telegraph commands, :func:`rpm_for_speed_factor`)."""
    from ..gnc import chart, sbmpc

    return sbmpc.SbMpcV2(), chart_of(instance, chart.Chart.from_instance)


_CHARTS: dict[str, object] = {}
_CHARTS_KEPT = 16


def chart_of(instance, build):
    """``build(instance)`` (a chart of the instance's static world), built once per distinct static world and
    reused: a World is built per episode, and every episode of a scenario whose land, obstacles and boundary do not
    change shares one chart.  The last :data:`_CHARTS_KEPT` charts are kept."""
    key = static_world_key(instance)
    chart = _CHARTS.pop(key, None)
    if chart is None:
        chart = build(instance)
    _CHARTS[key] = chart  # most recent last
    while len(_CHARTS) > _CHARTS_KEPT:
        _CHARTS.pop(next(iter(_CHARTS)))
    return chart


def static_world_key(instance) -> str:
    """A digest of everything a chart is built from: land, static polygons and circles, and the boundary."""
    import hashlib

    h = hashlib.sha256()
    for tag, shapes in (("land", instance.land), ("polygon", instance.polygons)):
        for p in shapes:
            v = np.ascontiguousarray(p.vertices_m, dtype=np.float64)
            h.update(f"{tag}{v.shape}".encode() + v.tobytes())
    for c in instance.circles:
        h.update(b"circle" + np.array([c.x_m, c.y_m, c.radius_m], dtype=np.float64).tobytes())
    if instance.boundary is not None:
        v = np.ascontiguousarray(instance.boundary.vertices_m, dtype=np.float64)
        h.update(f"boundary{v.shape}".encode() + v.tobytes())
    return h.hexdigest()


# ---- speed ------------------------------------------------------------------------------------------------------

def rpm_for_speed_factor(hull, start_speed_mps: float, factor: float, start_rps: float) -> float:
    """Propeller command (rev/s) of a scripted ship asked to sail at ``factor`` times its start speed: the engine
    telegraph's command (:mod:`marinetraffic.sim.telegraph`, the one owner of the speed-to-rpm mapping and of the
    validated speed range) for that speed, kept inside the range the telegraph commands (the hull's lowest validated
    steady speed to the highest one its engine reaches); factor 1 is the start rpm itself (``start_rps``,
    exactly)."""
    if factor == 1.0:
        return float(start_rps)
    tg = telegraph.for_vessel(hull)
    speed = min(max(factor * start_speed_mps, tg.speed_low_mps), tg.speed_high_mps)
    u0 = tg.speed_design_mps
    if speed >= u0:
        fraction = (speed - u0) / (tg.speed_high_mps - u0) if tg.speed_high_mps > u0 else 0.0
    else:
        fraction = (speed - u0) / (u0 - tg.speed_low_mps)
    return float(tg.rps(fraction))


# ---- port-turn ------------------------------------------------------------------------------------------------

class PortTurn:
    """The encounters of the port-turn ships (module docstring): ``open`` (K, N) bool, ship k's encounter with
    ship j, updated by :meth:`update` every decision step."""

    def __init__(self, ships: np.ndarray, n: int, params: colregs.ColregParams = colregs.DEFAULT_PARAMS):
        self.ships = np.asarray(ships, dtype=np.int64)
        self.n = n
        self.params = params
        self.offset_rad = math.radians(PORT_TURN_OFFSET_DEG)
        self.open = np.zeros((len(self.ships), n), dtype=bool)

    def reset(self) -> None:
        self.open[:] = False

    def update(self, position_m, velocity_mps, heading_rad, length_m, speed_mps, active) -> np.ndarray:
        """Open and close the encounters from the ships' poses now; returns which port-turn ships are in one (K,)."""
        k, n = len(self.ships), self.n
        own = np.repeat(self.ships, n)
        other = np.tile(np.arange(n), k)
        pair = colregs.classify_pair(position_m[own], velocity_mps[own], heading_rad[own], position_m[other],
                                     velocity_mps[other], heading_rad[other], length_a_m=length_m[own],
                                     speed_a_mps=speed_mps[own], length_b_m=length_m[other],
                                     speed_b_mps=speed_mps[other], params=self.params)
        length, _ = colregs.pair_units(length_m[own], speed_mps[own], length_m[other], speed_mps[other])
        visible = (own != other) & active[other]
        lasting = visible & (pair.tcpa_s > 0.0) & (pair.range_m <= self.params.encounter_range_L * length)
        self.open = ((self.open.reshape(-1) & lasting) | (visible & pair.risk)).reshape(k, n)
        return self.open.any(axis=1)


# ---- contacts ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class TrafficContact:
    """Scripted ships ``ships`` (indices, the lower first) started touching at step ``step``, their midships'
    midpoint then at ``at_m`` (x, y); ``scenario_fault``: one of them was meant to avoid (module docstring)."""

    step: int
    t_s: float
    ships: tuple[int, int]
    names: tuple[str, str]
    at_m: tuple[float, float]
    scenario_fault: bool

    def as_dict(self) -> dict:
        """The event as the env's infos and the episode record carry it."""
        return {"type": EVENT_TRAFFIC_CONTACT, "ships": list(self.names), "scenario_fault": self.scenario_fault,
                "at_m": list(self.at_m), "step": self.step, "t_s": self.t_s}


# ---- paths of course-holding ships ------------------------------------------------------------------------------

def planned_path_m(spec, duration_s: float) -> np.ndarray | None:
    """The path (K, 2) a ship that holds its course by design (:func:`holds_course_by_design`) will sail in an
    episode of ``duration_s``: an autopilot ship's start and route, a constant ship's straight line over the episode,
    a replay ship's track over the episode (its positions at t = 0, the samples inside, and at the end).  None for
    other ships and for a constant ship at rest."""
    if not holds_course_by_design(spec):
        return None
    if spec.control == CONTROL_AUTOPILOT:
        return np.vstack([[spec.x_m, spec.y_m], np.asarray(spec.route_m, dtype=float).reshape(-1, 2)])
    if spec.control == CONTROL_CONSTANT:
        if spec.speed_mps <= 0.0:
            return None
        run = spec.speed_mps * duration_s
        return np.array([[spec.x_m, spec.y_m],
                         [spec.x_m + run * math.cos(spec.psi_rad), spec.y_m + run * math.sin(spec.psi_rad)]])
    track = spec.replay
    t = np.asarray(track.t_s, dtype=float)
    inside = (t > 0.0) & (t < duration_s)
    times = np.concatenate([[0.0], t[inside], [duration_s]])
    return np.column_stack([np.interp(times, t, track.x_m), np.interp(times, t, track.y_m)])


def land_crossings(instance) -> list[tuple[str, str, list[str]]]:
    """``(ship name, control, [land names])`` for every ship of ``instance`` that holds its course by design and
    whose planned path (:func:`planned_path_m`, its midship's line) runs across land; land polygons without a name
    are called ``land[i]``."""
    import shapely

    if not instance.land:
        return []
    duration = instance.termination.max_steps * instance.dt_s
    polygons = [shapely.Polygon(p.vertices_m) for p in instance.land]
    names = [p.name or f"land[{i}]" for i, p in enumerate(instance.land)]
    found = []
    for v in instance.vessels:
        path = planned_path_m(v, duration)
        if path is None:
            continue
        line = shapely.LineString(path) if len(path) > 1 else shapely.Point(path[0])
        hit = [name for name, poly in zip(names, polygons) if line.intersects(poly)]
        if hit:
            found.append((v.name, v.control, hit))
    return found
