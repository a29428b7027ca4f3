"""The world: every ship and obstacle of one episode, advanced together.  No RL concepts live here.

A :class:`World` is built from a compiled :class:`~marinetraffic.scenario.compiled.ScenarioInstance`:

* ``agent`` and ``autopilot`` ships move by the MMG model of their hull (:mod:`marinetraffic.sim.dynamics`), all of
  them in one kernel call per decision step.  Agents take their rudder command (and, optionally, a propeller rpm
  command: :meth:`World.step`) from outside; autopilot ships steer themselves along their routes with LOS guidance
  (:mod:`marinetraffic.gnc.guidance`) and the PID heading autopilot (:mod:`marinetraffic.gnc.control`), with the
  encounter behaviour their ``avoid_model`` names (:mod:`.traffic`: SB-MPC v2 with the chart, the version-1 SB-MPC
  of :mod:`marinetraffic.gnc.avoidance`, none, port-turn);
* ``constant`` ships move in straight lines at constant velocity over ground, ``replay`` ships follow their timed
  tracks (linear interpolation, held at the ends); both are kinematic: they never react;
* static circles, polygons, land and the boundary stay put.

The world also owns every ship's route progress (:mod:`marinetraffic.gnc.route`): autopilot ships switch legs by
the along-track rule inside their guidance (:func:`marinetraffic.gnc.guidance.los_one`, with the 3 L circle); agent
ships by the scenario's ``termination.waypoint_acceptance`` (:data:`marinetraffic.gnc.route.ACCEPTANCE_RULES`):
``paper``, the paper's circle rule (``RULE_CIRCLE``: the waypoint radius for intermediate waypoints, the success
radius for the last), or ``along-track`` (``RULE_PERPENDICULAR``: past an intermediate waypoint's perpendicular or
inside its circle; the success radius for the last), applied after every step's motion and once when the world is
built (a start inside a radius switches at once).
The agents' routes (start, then the route points) and their state are exposed read-only as :attr:`World.routes`,
:attr:`World.route_leg` (0-based: leg k runs from point k to point k+1) and :attr:`World.route_finished`, in the
order of ``agent_ids``; the env, policies, the recorder and the renderer only read them.

Weather (the scenario's ``wind`` and ``waves``, :mod:`marinetraffic.sim.dynamics.weather`) acts on every MMG ship
alike, agents and autopilot traffic: the environment rows are built once per episode, the gusting wind updated
before every step.  The kernel is chosen once per episode: without weather the world runs exactly the calm-water
kernel (:func:`marinetraffic.sim.dynamics.kernel.advance_vessel`), at no extra cost.

Every step the world also checks each MMG ship against its hull's validity envelope
(:mod:`marinetraffic.sim.dynamics.envelope`): a ship whose violation code changes to a nonzero one (it left its
envelope, or broke another bound) gives an :class:`EnvelopeEvent` in :attr:`World.envelope_events` (the whole
episode's, in order; :attr:`World.new_envelope_events` holds those of the last step or reset), so that a model
used outside its range is never a silent wrong answer.

After every step the world reports the agent ships' contacts (hull outlines against other ships, obstacles, land and
the boundary, plus the scenario's safety radius) as :class:`Contact` events.  Only agents collide: scripted traffic
is the setting, not the subject, and passes through other traffic and obstacles unharmed; but two scripted ships
that start touching (hull to hull, without the agents' safety radius) are a :class:`.traffic.TrafficContact` in
:attr:`World.traffic_contacts` (the whole episode's; :attr:`World.new_traffic_contacts` those of the last step or
reset).  A ship that has left the episode (finished or collided, decided by the caller through
:meth:`World.retire`) is frozen and no longer seen by anyone.

Units: SI and radians; positions x north / y east; velocities over ground unless named ``_water``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from ..geometry import ssa
from ..gnc import avoidance, control, guidance, route
from . import collision, dynamics, telegraph, traffic, vessels
from .dynamics import envelope, weather
from ..scenario.compiled import (CONTROL_AGENT, CONTROL_AUTOPILOT, CONTROL_CONSTANT, CONTROL_REPLAY, ScenarioInstance)

KIND_SHIP = collision.KIND_NAMES[collision.KIND_SHIP]
KIND_MOVING = collision.KIND_NAMES[collision.KIND_MOVING]

AUTOPILOT_GUIDANCE = guidance.LosParams(method="alos")
"""Scripted traffic's guidance: ALOS, so that autopilot ships also hold their tracks in a current."""
AUTOPILOT_GAINS = control.PidGains()
"""Scripted traffic's heading autopilot (Kp = 2, Kd' = 2, tuned on KCS at the 0.3 L/U decision step)."""


_PACKED: dict[tuple, np.ndarray] = {}
_PACKED_KEPT = 64


def _distinct(hulls) -> tuple[list, np.ndarray]:
    """The distinct hull objects of ``hulls`` (first-seen order) and each hull's index among them.  By identity:
    a fleet's ships share their catalogue entry, and hashing a frozen Vessel (every field) costs microseconds."""
    first: dict[int, int] = {}
    distinct = []
    index = np.empty(len(hulls), dtype=np.int64)
    for k, h in enumerate(hulls):
        j = first.get(id(h))
        if j is None:
            j = first[id(h)] = len(distinct)
            distinct.append(h)
        index[k] = j
    return distinct, index


def _memo(key: tuple, build) -> np.ndarray:
    """``build()``, kept under ``key`` (the last :data:`_PACKED_KEPT` keys); the caller gets rows of it, never the
    kept array itself."""
    rows = _PACKED.pop(key, None)
    if rows is None:
        rows = build()
        rows.setflags(write=False)
    _PACKED[key] = rows  # most recent last
    while len(_PACKED) > _PACKED_KEPT:
        _PACKED.pop(next(iter(_PACKED)))
    return rows


def packed_hull_params(hulls, max_substep_nd: float) -> tuple[np.ndarray, np.ndarray]:
    """The distinct hulls' parameter rows (``dynamics.pack`` of them, a new array) and each ship's row among them:
    ``rows[index]`` is ``dynamics.pack(hulls, max_substep_nd)`` value for value.  Each distinct hull is packed once
    per process: a World is built per episode, and packing a hull's row in Python costs ~100 us (at 1 000 ships
    that was most of an episode's reset).  The step kernel reads a ship's parameters through the index, so that a
    fleet of one hull reads one row that stays in cache (1 000 KCS rows are 1.6 MB, beyond the L2 cache)."""
    if not hulls:
        return dynamics.pack(hulls, max_substep_nd), np.zeros(0, dtype=np.int64)
    distinct, index = _distinct(hulls)
    # The key holds the (frozen, hashable) hulls themselves: equal hulls pack to equal rows.
    rows = _memo(("params", tuple(distinct), float(max_substep_nd)),
                 lambda: dynamics.pack(distinct, max_substep_nd))
    return rows.copy(), index


def packed_envelopes(hulls) -> np.ndarray:
    """``envelope.pack_envelopes(hulls)``, value for value (a new array), each distinct hull packed once."""
    if not hulls:
        return envelope.pack_envelopes(hulls)
    distinct, index = _distinct(hulls)
    return _memo(("envelopes", tuple(distinct)), lambda: envelope.pack_envelopes(distinct))[index]


_ROUTES: dict[tuple[int, str], tuple[ScenarioInstance, route.Routes]] = {}
_ROUTES_KEPT = 16


def _routes_of(instance: ScenarioInstance, which: str, ships: np.ndarray) -> route.Routes:
    """The routes (start, then the route points) of ``instance``'s ships ``ships`` (all its ``which`` ships), as
    ``route.Routes.from_lists`` pads them: a copy of arrays kept for the last :data:`_ROUTES_KEPT` instances, by
    identity (a fixed scenario hands the env the same instance at every reset; padding 1 000 routes in Python cost
    2.5 ms a reset).  The instance is kept with them, so an id is never matched to another instance."""
    key = (id(instance), which)
    kept = _ROUTES.pop(key, None)
    if kept is None or kept[0] is not instance:
        specs = instance.vessels
        built = route.Routes.from_lists([specs[i].route_m for i in ships],
                                        starts_m=np.array([(specs[i].x_m, specs[i].y_m) for i in ships]).reshape(-1, 2))
        kept = (instance, built)
    _ROUTES[key] = kept  # most recent last
    while len(_ROUTES) > _ROUTES_KEPT:
        _ROUTES.pop(next(iter(_ROUTES)))
    return route.Routes(kept[1].waypoints_m.copy(), kept[1].count.copy())


@dataclass(frozen=True)
class Contact:
    """A collision event: ship ``ship`` touched ``other`` (a ship index, a static obstacle index, or -1 for land
    and boundary) of kind ``kind``; ``moving`` says whether the other party moves (the paper's -200 case)."""

    ship: int
    other: int
    kind: str
    moving: bool


@dataclass(frozen=True)
class EnvelopeEvent:
    """MMG ship ``ship`` (index in :attr:`World.names`) left its validity envelope, or broke a further bound, at
    step ``step`` (0: it started outside): ``code`` is the :mod:`~marinetraffic.sim.dynamics.envelope` bit code,
    ``reason`` its bounds in words."""

    step: int
    t_s: float
    ship: int
    name: str
    code: int
    reason: tuple[str, ...]

    def as_dict(self) -> dict:
        """The event as the env's info and the episode record carry it."""
        return {"type": "envelope", "ship": self.name, "reason": list(self.reason), "code": self.code,
                "step": self.step, "t_s": self.t_s}


class World:
    """All ships' states as arrays, advanced together one decision step at a time."""

    def __init__(self, instance: ScenarioInstance):
        self.instance = instance
        specs = instance.vessels
        self.names: tuple[str, ...] = tuple(v.name for v in specs)
        self.index = {name: i for i, name in enumerate(self.names)}
        self.controls: tuple[str, ...] = tuple(v.control for v in specs)
        self.hulls = tuple(vessels.get_vessel(v.type) for v in specs)
        n = len(specs)
        self.n = n
        self.dt_s = instance.dt_s
        self.current_mps = np.asarray(instance.current_mps, dtype=np.float64)

        self.length_m = np.array([h.length_m for h in self.hulls])
        self.beam_m = np.array([h.beam_m for h in self.hulls])
        self.design_speed_mps = np.array([h.design_speed_mps for h in self.hulls])
        radius = [np.nan if v.radius_m is None else float(v.radius_m) for v in specs]
        self.circle_radius_m = np.array(radius)
        self.is_circle = ~np.isnan(self.circle_radius_m)
        # The size seen by collision risk and observations: the circle's radius, or half the hull length.
        self.size_m = np.where(self.is_circle, self.circle_radius_m, 0.5 * self.length_m)

        self.agent_ids = np.array([i for i, c in enumerate(self.controls) if c == CONTROL_AGENT], dtype=np.int64)
        self.is_agent = np.array([c == CONTROL_AGENT for c in self.controls], dtype=bool)
        self.autopilot_ids = np.array([i for i, c in enumerate(self.controls) if c == CONTROL_AUTOPILOT],
                                      dtype=np.int64)
        self.mmg_ids = np.array([i for i, c in enumerate(self.controls) if c in (CONTROL_AGENT, CONTROL_AUTOPILOT)],
                                dtype=np.int64)
        self.kinematic_ids = np.array([i for i, c in enumerate(self.controls)
                                       if c in (CONTROL_CONSTANT, CONTROL_REPLAY)], dtype=np.int64)
        self._constant_ids = np.array([i for i in self.kinematic_ids if specs[i].control == CONTROL_CONSTANT],
                                      dtype=np.int64)
        self._replay_ids = np.array([i for i in self.kinematic_ids if specs[i].control == CONTROL_REPLAY],
                                    dtype=np.int64)
        self._constant_start = np.array([(specs[i].x_m, specs[i].y_m) for i in self._constant_ids]).reshape(-1, 2)
        self._constant_velocity = np.array([(specs[i].speed_mps * np.cos(specs[i].psi_rad),
                                             specs[i].speed_mps * np.sin(specs[i].psi_rad))
                                            for i in self._constant_ids]).reshape(-1, 2)
        self.moving = np.ones(n, dtype=bool)
        self.moving[self._constant_ids] = np.hypot(*self._constant_velocity.T) > 0.0
        self._hull_ids = np.flatnonzero(~self.is_circle)
        self._circle_ids = np.flatnonzero(self.is_circle)
        self._all_hulls = len(self._hull_ids) == n
        self._hull_length = self.length_m[self._hull_ids].copy()
        self._hull_beam = self.beam_m[self._hull_ids].copy()
        # Row of each MMG ship in the dynamics arrays.
        self._mmg_row = np.full(n, -1, dtype=np.int64)
        self._mmg_row[self.mmg_ids] = np.arange(len(self.mmg_ids))
        self._agent_rows = self._mmg_row[self.agent_ids]
        self._autopilot_rows = self._mmg_row[self.autopilot_ids]
        self._mmg_names = [self.names[i] for i in self.mmg_ids]
        mmg_hulls = [self.hulls[i] for i in self.mmg_ids]
        self._hull_params, self._param_index = packed_hull_params(mmg_hulls, instance.max_substep_nd)
        # Weather, once per episode: None keeps the calm kernel (not a zero row, which would cost per stage).
        self.wind = (None if instance.wind is None else
                     weather.Wind(instance.wind.speed_mps, instance.wind.from_rad, instance.wind.gusts,
                                  instance.wind.seed))
        self.sea = (None if instance.waves is None else
                    weather.Sea(instance.waves.hs_m, instance.waves.tp_s, instance.waves.from_rad,
                                seed=instance.waves.seed))
        self.has_weather = self.wind is not None or self.sea is not None
        self._gusts = self.wind is not None and self.wind.gusts
        self.environment = (weather.environment(mmg_hulls, wind=self.wind, sea=self.sea) if self.has_weather
                            else None)
        """The MMG ships' environment rows (``kernel.E_*``, :attr:`mmg_ids` order), or None in calm water."""
        # The envelope watch, one array (one kernel argument less): each MMG ship's envelope bounds
        # (``envelope.pack_envelopes``), then its code now and a flag the step kernel sets when it changed to nonzero.
        self._envelope_watch = np.zeros((len(self.mmg_ids), _WATCH_SIZE))
        self._envelope_watch[:, :envelope.ENVELOPE_SIZE] = packed_envelopes(mmg_hulls)

        self._ap_routes = _routes_of(instance, "autopilot", self.autopilot_ids)
        ap_len = self.length_m[self.autopilot_ids]
        ap_speed = self.design_speed_mps[self.autopilot_ids]
        self._ap_los = AUTOPILOT_GUIDANCE.resolve(ap_len, ap_speed)
        self._ap_pid = AUTOPILOT_GAINS.resolve(ap_len, ap_speed)
        self._ap_table = self._ap_los.table()
        self._pid_table = self._ap_pid.table()
        self._psi_d = np.zeros(len(self.autopilot_ids))
        self.routes = _routes_of(instance, "agent", self.agent_ids)
        """The agent ships' routes (start, then the scenario's route points; read-only), in ``agent_ids`` order."""
        self.routes.waypoints_m.setflags(write=False)
        self.routes.count.setflags(write=False)
        term = instance.termination
        # The step kernel's small inputs packed into two arrays (a numba call costs ~0.1 us per argument):
        # ship indices (agent rows, autopilot rows, MMG ship ids, the autopilot and agent route lengths) and
        # constants (current x, y in m/s, the decision step in s, the agents' waypoint and success radii in m, the
        # agents' waypoint rule, a route.RULE_* code).
        self._step_ids = np.concatenate([self._agent_rows, self._autopilot_rows, self.mmg_ids, self._ap_routes.count,
                                         self.routes.count]).astype(np.int64)
        self.waypoint_rule = route.ACCEPTANCE_RULES[term.waypoint_acceptance]
        """The agents' waypoint rule (``route.RULE_CIRCLE`` or ``route.RULE_PERPENDICULAR``)."""
        self._step_consts = np.array([self.current_mps[0], self.current_mps[1], float(self.dt_s),
                                      float(term.waypoint_radius_m), float(term.success_radius_m),
                                      float(self.waypoint_rule)])
        self._agent_rudder = np.zeros(len(self.agent_ids))
        self._has_kinematic = len(self.kinematic_ids) > 0
        # Autopilot ships' encounter behaviours by their avoid model (marinetraffic.sim.traffic; "none" holds course
        # and speed).  "sbmpc-v1" ships re-plan a course offset with the version-1 SB-MPC every step, against every
        # other body (ships in a fixed order, masked when retired or themselves, then statics), exactly as in 0.1.
        models = [specs[i].avoid_model for i in self.autopilot_ids]
        self._avoid_rows = np.flatnonzero([m == traffic.MODEL_SBMPC_V1 for m in models])
        self._avoider = avoidance.SbMpc() if len(self._avoid_rows) else None
        polys = [p.vertices_m for p in instance.polygons] + [p.vertices_m for p in instance.land]
        self._avoid_static_pos = np.array([(c.x_m, c.y_m) for c in instance.circles]
                                          + [p.mean(axis=0) for p in polys]).reshape(-1, 2)
        self._avoid_static_radius = np.array([c.radius_m for c in instance.circles]
                                             + [np.max(np.hypot(*(p - p.mean(axis=0)).T)) for p in polys])
        # "sbmpc" ships: SB-MPC v2 with the chart (traffic.land_aware_planner), offsets relative to the path angle
        # and a speed factor that scales their rpm.
        self._v2_rows = np.flatnonzero([m == traffic.MODEL_SBMPC for m in models])
        self._v2_planner, self._v2_chart = (traffic.land_aware_planner(instance) if len(self._v2_rows)
                                            else (None, None))
        self._v2_rpm_cache: dict[tuple[int, float], float] = {}
        # "port-turn" ships: a fixed course to port of their leg while an encounter lasts.
        self._port_rows = np.flatnonzero([m == traffic.MODEL_PORT_TURN for m in models])
        self._port_turn = (traffic.PortTurn(self.autopilot_ids[self._port_rows], n) if len(self._port_rows)
                           else None)
        self._steers = self._avoider is not None or self._v2_planner is not None or self._port_turn is not None
        # Contacts between scripted ships (traffic.TrafficContact): the pairs touching now, and whether each ship
        # holds its course by design.  The safety radius is the agents' alone: traffic meets traffic hull to hull.
        self._holds_course = np.array([traffic.holds_course_by_design(v) for v in specs], dtype=bool)
        self._safety_m = np.where(self.is_agent, float(instance.termination.safety_radius_m), 0.0)
        c = len(self._circle_ids)
        self._circle_pair_rows = np.empty((c * (c - 1) // 2, 2), dtype=np.int64)

        self._collider = collision.CollisionWorld.from_scenario(instance)
        self._contact_rows = np.empty((64, 3), dtype=np.int64)
        # The collision kernel's scratch (every ship a hull, no moving circles: see _bind), kept for the episode.
        self._contact_scratch = collision.check_scratch(n, 0)
        self.static_circles = np.array([(c.x_m, c.y_m, c.radius_m) for c in instance.circles]).reshape(-1, 3)
        self.reset()

    # ---- episode state --------------------------------------------------------------------------------------------

    def reset(self) -> None:
        specs = self.instance.vessels
        self.t_s = 0.0
        self.step_count = 0
        self.active = np.ones(self.n, dtype=bool)
        self._retired_mmg = False
        mmg_specs = [specs[i] for i in self.mmg_ids]
        self.state = dynamics.straight_run_state(
            [self.hulls[i] for i in self.mmg_ids],
            x_m=[s.x_m for s in mmg_specs], y_m=[s.y_m for s in mmg_specs],
            psi_rad=[s.psi_rad for s in mmg_specs], speed_mps=[s.speed_mps for s in mmg_specs])
        self.command = dynamics.hold_course_command(self.state)
        self._ap_guidance = guidance.LosState.initial(len(self.autopilot_ids), self._ap_routes)
        self._ap_autopilot = control.PidState.initial(len(self.autopilot_ids))
        if self._avoider is not None:
            self._avoid_state = self._avoider.initial_state(len(self._avoid_rows),
                                                            self.n + len(self._avoid_static_radius))
        if self._v2_planner is not None:
            self._v2_state = self._v2_planner.initial_state(len(self._v2_rows), self._v2_targets_count())
            self._v2_start_rps = self.state[self._autopilot_rows[self._v2_rows], dynamics.S_N].copy()
            v2_ships = self.autopilot_ids[self._v2_rows]
            self._v2_start_speed = np.array([specs[i].speed_mps for i in v2_ships])
            self._v2_min_speed = np.array([telegraph.for_vessel(self.hulls[i]).speed_low_mps for i in v2_ships])
        if self._port_turn is not None:
            self._port_turn.reset()
        self._touching: set[tuple[int, int]] = set()
        self.traffic_contacts: list[traffic.TrafficContact] = []
        self.new_traffic_contacts: list[traffic.TrafficContact] = []
        self.position_m = np.zeros((self.n, 2))
        self.velocity_mps = np.zeros((self.n, 2))
        self.heading_rad = np.array([s.psi_rad for s in specs], dtype=float)
        self._route_leg = np.zeros(len(self.agent_ids), dtype=np.int64)
        self._route_finished = np.zeros(len(self.agent_ids), dtype=bool)
        self._envelope_watch[:, _WATCH_CODE:] = 0.0
        self.envelope_events: list[EnvelopeEvent] = []
        self.new_envelope_events: list[EnvelopeEvent] = []
        if self._gusts:
            weather.set_wind(self.environment, self.wind, 0.0)
        self._refresh()
        self._bind()
        if _check_envelopes(self.state, self.active, self.mmg_ids, self._envelope_watch):
            self._collect_envelope_events(0, 0.0)
        _advance_agent_routes(self._step_ids, self.state, self.active, self.routes.waypoints_m, self._route_leg,
                              self._route_finished, self._step_consts)
        self.contacts()
        self._note_traffic_contacts(0, 0.0)

    def _bind(self) -> None:
        """Argument tuples of the per-step kernels, built once per episode (and again after unpickling, which
        would turn their column views into copies)."""
        g, p = self._ap_guidance, self._ap_autopilot
        # Read-only views of the agents' route state, which the step kernel advances in place.
        self.route_leg = self._route_leg.view()
        self.route_leg.setflags(write=False)
        self.route_finished = self._route_finished.view()
        self.route_finished.setflags(write=False)
        # The fused kernel's arguments after (stage, rudder), built once per episode: every step
        # updates these arrays in place.
        self._step_args = (self._step_ids, self._ap_table, self._ap_routes.waypoints_m, g.leg, g.y_int_m,
                           g.beta_hat_rad, g.finished, self._pid_table, p.integral_rad_s, p.prev_error_rad, p.primed,
                           self._psi_d, self._hull_params, self._param_index, self.state, self.command,
                           self._step_consts, self.active, self.position_m, self.velocity_mps, self.heading_rad,
                           self.routes.waypoints_m, self._route_leg, self._route_finished, self._envelope_watch)
        if self.environment is not None:
            self._step_args = self._step_args + (self.environment,)
            self._step_kernel = _world_step_env
        else:
            self._step_kernel = _world_step
        self._collide_args = None
        if self._all_hulls:
            # The collision kernel's arguments, built once per episode: the pose arrays are column views of the
            # world's own buffers, which every step updates in place.
            c = self._collider
            self._collide_args = (
                self.position_m[:, 0], self.position_m[:, 1], self.heading_rad, self._hull_length, self._hull_beam,
                c.bow_fraction, self._safety_m, self.active,
                np.zeros((0, 2)), np.zeros(1), c.circles, c.polygon_vertices, c.polygon_offsets, c.polygon_boxes,
                c.land_vertices, c.land_offsets, c.land_boxes, c.boundary, collision.CONTACT_TOL_M)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_step_args", None)
        state.pop("_step_kernel", None)
        state.pop("_collide_args", None)
        state.pop("route_leg", None)
        state.pop("route_finished", None)
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.routes.waypoints_m.setflags(write=False)  # a pickle does not keep the flag
        self.routes.count.setflags(write=False)
        self._bind()

    def _replay_pose(self, i: int, t_s: float):
        track = self.instance.vessels[i].replay
        x = float(np.interp(t_s, track.t_s, track.x_m))
        y = float(np.interp(t_s, track.t_s, track.y_m))
        k = int(np.clip(np.searchsorted(track.t_s, t_s, side="right") - 1, 0, len(track.t_s) - 2))
        dt = track.t_s[k + 1] - track.t_s[k]
        inside = track.t_s[0] <= t_s < track.t_s[-1]
        vx = (track.x_m[k + 1] - track.x_m[k]) / dt if inside else 0.0
        vy = (track.y_m[k + 1] - track.y_m[k]) / dt if inside else 0.0
        heading = float(np.arctan2(vy, vx)) if (vx or vy) else float(np.arctan2(
            track.y_m[k + 1] - track.y_m[k], track.x_m[k + 1] - track.x_m[k]))
        return x, y, vx, vy, heading

    def _refresh(self) -> None:
        """Recompute positions, velocities over ground and headings of every active ship."""
        _refresh_mmg(self.state, self.mmg_ids, self.active, self.current_mps, self.position_m, self.velocity_mps,
                     self.heading_rad)
        self._refresh_kinematic()

    def _refresh_kinematic(self) -> None:
        """Positions, velocities and headings of the active constant-velocity and replayed ships at ``t_s``."""
        if len(self._constant_ids):
            constant_poses(self._constant_ids, self._constant_start, self._constant_velocity, self.active,
                           self.t_s, self.position_m, self.velocity_mps)
        for i in self._replay_ids:
            if self.active[i]:
                x, y, vx, vy, h = self._replay_pose(int(i), self.t_s)
                self.position_m[i] = (x, y)
                self.velocity_mps[i] = (vx, vy)
                self.heading_rad[i] = h

    def retire(self, ship: int) -> None:
        """Take a ship out of the episode (it reached its goal or collided): frozen, invisible, not collidable."""
        self.active[ship] = False
        self.velocity_mps[ship] = 0.0
        if self._mmg_row[ship] >= 0:
            self._retired_mmg = True

    # ---- stepping -------------------------------------------------------------------------------------------------

    @property
    def collider(self) -> collision.CollisionWorld:
        """The static world the contact check meets (circles, polygons, land, boundary), packed once per episode;
        read-only by convention (the ``rays`` observation casts against it)."""
        return self._collider

    @property
    def params(self) -> np.ndarray:
        """The MMG ships' parameter rows (``dynamics.pack``, :attr:`mmg_ids` order), built when asked for: the step
        kernel reads the distinct hulls' rows through an index instead (:func:`packed_hull_params`), and a fleet of
        1 000 KCS need not copy its one row 1 000 times at every reset."""
        return self._hull_params[self._param_index]

    def mmg_index(self, ship: int) -> int:
        """Row of an MMG ship in :attr:`state` (x, y, psi, u, v, r, delta, n); -1 for kinematic ships."""
        return int(self._mmg_row[ship])

    def _autopilot_commands(self) -> None:
        """Autopilot rudder commands of this step (guidance, avoidance offsets, PID) into :attr:`command`, without
        moving anyone; :meth:`step` does the same inside its fused kernel."""
        if len(self.autopilot_ids) == 0:
            return
        self._guide_and_avoid()
        self._kernel(_STAGE_CONTROL)

    def _guide_and_avoid(self) -> None:
        """LOS guidance into :attr:`_psi_d`, then each avoid model's course (and the ``sbmpc`` ships' rpm)."""
        self._kernel(_STAGE_GUIDANCE)
        if self._avoider is not None:
            self._psi_d[self._avoid_rows] += self._avoidance_offsets(self._psi_d)
        if self._v2_planner is not None or self._port_turn is not None:
            start, pi_p, lookahead = guidance.leg_reference(self._ap_los, self._ap_guidance, self._ap_routes)
            if self._v2_planner is not None:
                self._plan_v2(start, pi_p, lookahead)
            if self._port_turn is not None:
                rows = self._port_rows
                turning = self._port_turn.update(self.position_m, self.velocity_mps, self.heading_rad,
                                                 self.length_m, self.design_speed_mps, self.active)
                self._psi_d[rows] = np.where(turning, ssa(pi_p[rows] - self._port_turn.offset_rad),
                                             self._psi_d[rows])

    def _v2_targets_count(self) -> int:
        """Targets of the ``sbmpc`` planner: every ship, plus the static bodies as circles when it has no chart."""
        return self.n + (len(self._avoid_static_radius) if self._v2_chart is None else 0)

    def _plan_v2(self, start: np.ndarray, pi_p: np.ndarray, lookahead: np.ndarray) -> None:
        """Model ``sbmpc`` (:mod:`.traffic`): the planner's course relative to the path angle into :attr:`_psi_d`
        (an offset of 0 keeps the guidance course) and its speed factor into the rpm commands."""
        rows = self._v2_rows
        ships = self.autopilot_ids[rows]
        if self._v2_chart is None:  # no chart: the static bodies as circles, as version 1 sees them
            n_static = len(self._avoid_static_radius)
            targets = avoidance.Targets(
                pos_m=np.vstack([self.position_m, self._avoid_static_pos]),
                vel_mps=np.vstack([self.velocity_mps, np.zeros((n_static, 2))]),
                radius_m=np.concatenate([self.size_m, self._avoid_static_radius]))
        else:
            targets = avoidance.Targets(pos_m=self.position_m, vel_mps=self.velocity_mps, radius_m=self.size_m)
        mask = np.ones((len(rows), targets.m), dtype=bool)
        mask[:, :self.n] = self.active[None, :]
        mask[np.arange(len(rows)), ships] = False
        path = avoidance.PathRef(start[rows], pi_p[rows], lookahead[rows])
        offset, factor, self._v2_state = self._v2_planner.plan(
            self._v2_state, self.position_m[ships], self.velocity_mps[ships], pi_p[rows], self.length_m[ships],
            self.design_speed_mps[ships], targets, path=path, own_radius_m=self.size_m[ships], target_mask=mask,
            chart=self._v2_chart, nominal_speed_mps=self._v2_start_speed, min_speed_mps=self._v2_min_speed)
        self._psi_d[rows] = np.where(offset != 0.0, ssa(pi_p[rows] + offset), self._psi_d[rows])
        specs = self.instance.vessels
        for k, (ship, p) in enumerate(zip(ships.tolist(), np.asarray(factor, dtype=float).tolist())):
            key = (k, p)
            rps = self._v2_rpm_cache.get(key)
            if rps is None:
                rps = traffic.rpm_for_speed_factor(self.hulls[ship], specs[ship].speed_mps, p,
                                                   self._v2_start_rps[k])
                self._v2_rpm_cache[key] = rps
            self.command[self._mmg_row[ship], dynamics.C_N] = rps

    def _avoidance_offsets(self, psi_d: np.ndarray) -> np.ndarray:
        """SB-MPC course offsets of the avoiding autopilot ships (rows of ``_avoid_rows``)."""
        rows = self._avoid_rows
        ships = self.autopilot_ids[rows]
        n_static = len(self._avoid_static_radius)
        targets = avoidance.Targets(
            pos_m=np.vstack([self.position_m, self._avoid_static_pos]),
            vel_mps=np.vstack([self.velocity_mps, np.zeros((n_static, 2))]),
            radius_m=np.concatenate([self.size_m, self._avoid_static_radius]))
        mask = np.ones((len(rows), targets.m), dtype=bool)
        mask[:, :self.n] = self.active[None, :]
        mask[np.arange(len(rows)), ships] = False
        start, pi_p, lookahead = guidance.leg_reference(self._ap_los, self._ap_guidance, self._ap_routes)
        path = avoidance.PathRef(start[rows], pi_p[rows], lookahead[rows])
        offsets, self._avoid_state = self._avoider.plan(
            self._avoid_state, self.position_m[ships], self.velocity_mps[ships], psi_d[rows], self.length_m[ships],
            self.design_speed_mps[ships], targets, path=path, own_radius_m=self.size_m[ships], target_mask=mask)
        return offsets

    def _kernel(self, stage: int, rudder: np.ndarray | None = None) -> int:
        return self._step_kernel(stage, self._agent_rudder if rudder is None else rudder, *self._step_args)

    def step(self, agent_rudder_rad: np.ndarray, agent_rpm: np.ndarray | None = None) -> list[Contact]:
        """Advance one decision step.  ``agent_rudder_rad`` holds one rudder command per agent ship (in the order
        of ``agent_ids``), held over the step; retired agents' entries are ignored.  ``agent_rpm``: one propeller
        command per agent ship in rev/min (finite; the dynamics clip it to the hull's [full astern, full ahead]
        and follow it with the engine's lag and rate limit), held from this step on; None keeps every agent's
        present command (the rpm it started with, unless a command changed it).  Returns the contacts after the
        step."""
        rudder = agent_rudder_rad
        if type(rudder) is not np.ndarray or rudder.dtype is not _FLOAT64:  # `is`: builtin dtypes are singletons
            rudder = np.asarray(rudder, dtype=np.float64)
        if rudder.shape != self._agent_rows.shape:
            raise ValueError(f"expected {len(self.agent_ids)} finite agent rudder commands, got {rudder!r}")
        if agent_rpm is not None:
            if not np.isfinite(rudder).all():  # refused before the rpm commands change
                raise ValueError(f"expected {len(self.agent_ids)} finite agent rudder commands, got {rudder!r}")
            self._command_rpm(agent_rpm)
        if self._gusts:
            weather.set_wind(self.environment, self.wind, self.t_s)  # held over the step
        if self.new_envelope_events:
            self.new_envelope_events = []
        if not self._steers:
            bad = self._step_kernel(_STAGE_ALL, rudder, *self._step_args)
        else:
            if not np.isfinite(rudder).all():
                bad = _BAD_RUDDER
            else:
                self._guide_and_avoid()
                bad = self._kernel(_STAGE_CONTROL_AND_MOTION, rudder)
        if bad != -1:  # one comparison on the common path
            if bad == _BAD_RUDDER:
                raise ValueError(f"expected {len(self.agent_ids)} finite agent rudder commands, got {rudder!r}")
            if bad >= 0:
                raise dynamics.DynamicsError(bad, self._mmg_names[bad], self.step_count, self.state[bad])
            self._collect_envelope_events(self.step_count + 1, self.t_s + self.dt_s)  # _ENVELOPE_CHANGED
        self.t_s += self.dt_s
        self.step_count += 1
        if self._has_kinematic:
            self._refresh_kinematic()
        contacts = self.contacts()
        if self._touching or self._touching_now:
            self._note_traffic_contacts(self.step_count, self.t_s)
        elif self.new_traffic_contacts:
            self.new_traffic_contacts = []
        return contacts

    def _note_traffic_contacts(self, step: int, t_s: float) -> None:
        """Traffic contacts (:class:`.traffic.TrafficContact`) of the pairs that started touching in the last
        :meth:`contacts`."""
        now = self._touching_now
        events = []
        for a, b in sorted(now - self._touching):
            fault = not (self._holds_course[a] and self._holds_course[b])
            at = 0.5 * (self.position_m[a] + self.position_m[b])
            events.append(traffic.TrafficContact(step, float(t_s), (a, b), (self.names[a], self.names[b]),
                                                 (float(at[0]), float(at[1])), bool(fault)))
        self._touching = now
        self.new_traffic_contacts = events
        self.traffic_contacts.extend(events)

    def _command_rpm(self, agent_rpm) -> None:
        """The agents' propeller commands (rev/min, ``agent_ids`` order) into :attr:`command` (as rev/s), after
        checking them all: nothing changes when one is refused."""
        rpm = np.asarray(agent_rpm, dtype=np.float64)
        if rpm.shape != self._agent_rows.shape or not np.isfinite(rpm).all():
            raise ValueError(f"expected {len(self.agent_ids)} finite agent rpm commands, got {agent_rpm!r}")
        self.command[self._agent_rows, dynamics.C_N] = rpm * (1.0 / 60.0)  # rev/min to the state's rev/s

    def _collect_envelope_events(self, step: int, t_s: float) -> None:
        """Turn the rows the step kernel flagged into :class:`EnvelopeEvent` s of step ``step`` (and clear the
        flags)."""
        watch = self._envelope_watch
        events = []
        for row in np.flatnonzero(watch[:, _WATCH_FLAG]):
            code = int(watch[row, _WATCH_CODE])
            ship = int(self.mmg_ids[row])
            events.append(EnvelopeEvent(step, float(t_s), ship, self.names[ship], code,
                                        tuple(envelope.describe_code(code))))
        watch[:, _WATCH_FLAG] = 0.0
        self.new_envelope_events = events
        self.envelope_events.extend(events)

    def envelope_code(self, ship: int) -> int:
        """The envelope violation code of MMG ship ``ship`` now (0 inside; :mod:`.dynamics.envelope` bits)."""
        row = self._mmg_row[ship]
        return int(self._envelope_watch[row, _WATCH_CODE]) if row >= 0 else 0

    def contacts(self) -> list[Contact]:
        """Collisions of active ships with each other, static obstacles, land and the boundary, now.

        Hull ships are checked with their outlines; circular ships (the paper's dynamic obstacles) as moving
        circles, which only hulls can hit (two kinematic obstacles pass through each other unharmed).
        """
        circles = self._circle_ids
        hulls = self._hull_ids
        if self._collide_args is not None:
            # Every ship is a hull: the collision kernel straight on the prebuilt arguments (what
            # CollisionWorld.check does, without re-checking its inputs every step).
            count = collision.check_kernel_into(*self._collide_args, self._contact_rows, *self._contact_scratch)
            if count > self._contact_rows.shape[0]:
                self._contact_rows = np.empty((2 * count, 3), dtype=np.int64)
                count = collision.check_kernel_into(*self._collide_args, self._contact_rows, *self._contact_scratch)
            if count == 0:
                self._touching_now = _NO_PAIRS
                return []
            found = collision.Contacts(self._contact_rows[:count].copy())
        else:
            if len(circles):
                circles = circles[self.active[circles]]
                moving_xy, moving_r = self.position_m[circles], self.circle_radius_m[circles]
            else:
                moving_xy, moving_r = None, 0.0
            x, y = self.position_m[hulls, 0], self.position_m[hulls, 1]
            psi, active = self.heading_rad[hulls], self.active[hulls]
            found = self._collider.check(x, y, psi, self._hull_length, self._hull_beam,
                                         safety_radius_m=self._safety_m[hulls], active=active,
                                         moving_xy_m=moving_xy, moving_radius_m=moving_r)
        touching = self._circle_pairs() if len(self._circle_ids) > 1 else set()
        self._touching_now = touching
        if not len(found):
            return []
        # Only agent ships collide: scripted traffic is context, not under test, and passes through other traffic,
        # obstacles and land unharmed (the Imazu targets all cross the origin at the same instant).  Two scripted
        # ships touching are noted as a traffic contact (the pair, lower index first; see step()).
        contacts = []
        for a, b, kind in found:
            ship = int(hulls[a])
            if not self.is_agent[ship]:
                if kind == KIND_SHIP:
                    other = int(hulls[b])
                    if ship < other and not self.is_agent[other]:
                        touching.add((ship, other))
                elif kind == KIND_MOVING:
                    other = int(circles[b])
                    touching.add((min(ship, other), max(ship, other)))
                continue
            if kind == KIND_SHIP:
                other = int(hulls[b])
                contacts.append(Contact(ship, other, KIND_SHIP, bool(self.moving[other])))
            elif kind == KIND_MOVING:
                other = int(circles[b])
                contacts.append(Contact(ship, other, KIND_SHIP, bool(self.moving[other])))
            else:
                contacts.append(Contact(ship, int(b), kind, False))
        return contacts

    def _circle_pairs(self) -> set[tuple[int, int]]:
        """Pairs of active circular ships (lower index first) that overlap now (the collision kernel checks circles
        against hulls only)."""
        out = self._circle_pair_rows
        count = _overlapping_circles(self._circle_ids, self.position_m, self.circle_radius_m, self.active, out)
        if count == 0:
            return set()
        return {(int(a), int(b)) for a, b in out[:count]}


_FLOAT64 = np.dtype(np.float64)
_NO_PAIRS: frozenset = frozenset()

# Stages of the fused step kernel (bit flags).
_STAGE_GUIDANCE = 1
_STAGE_CONTROL = 2
_STAGE_MOTION = 4
_STAGE_CONTROL_AND_MOTION = _STAGE_CONTROL | _STAGE_MOTION
_STAGE_ALL = _STAGE_GUIDANCE | _STAGE_CONTROL | _STAGE_MOTION
_BAD_RUDDER = -2
_ENVELOPE_CHANGED = -3
# Columns of World._envelope_watch after the envelope bounds.
_WATCH_CODE = envelope.ENVELOPE_SIZE
_WATCH_FLAG = envelope.ENVELOPE_SIZE + 1
_WATCH_SIZE = envelope.ENVELOPE_SIZE + 2


@numba.njit(cache=True, nogil=True)
def _world_step(stage, agent_rudder, ids, los_table, waypoints, leg, y_int, beta_hat, finished, pid_table, z,
                prev_error, primed, psi_d, params, param_index, state, command, consts, active, position, velocity,
                heading, agent_waypoints, agent_leg, agent_finished, watch):
    """One decision step of every MMG ship in one call (numba calls cost ~0.1 us per argument, numpy's small-array
    calls microseconds each, so the whole step is one kernel, its small inputs packed: ``ids`` and ``consts`` as
    ``World._step_ids`` and ``World._step_consts``):

    * ``_STAGE_MOTION``: check the agents' rudder commands (returns ``_BAD_RUDDER`` if one is not finite, before
      anything moves) and hold them over the step;
    * ``_STAGE_GUIDANCE``: autopilot guidance, :func:`marinetraffic.gnc.guidance.los_one` (state updated in place,
      desired headings into ``psi_d``);
    * ``_STAGE_CONTROL``: autopilot heading control, :func:`marinetraffic.gnc.control.pid_one`, into ``command``;
    * ``_STAGE_MOTION``: RK4 of every active ship (:func:`marinetraffic.sim.dynamics.kernel.advance_vessel`; retired
      ships stay frozen), their poses over ground (:func:`_refresh_mmg`), the agents' route progress
      (:func:`_advance_agent_routes`) and the envelope check (:func:`_check_envelopes`).

    Returns -1, ``_BAD_RUDDER``, the row of the first ship whose state diverged, or ``_ENVELOPE_CHANGED`` when a
    ship's envelope code changed to a nonzero one (rows flagged in ``watch``, :func:`_check_envelopes`).
    """
    return _step_impl(stage, agent_rudder, ids, los_table, waypoints, leg, y_int, beta_hat, finished, pid_table, z,
                      prev_error, primed, psi_d, params, param_index, state, command, consts, active, position,
                      velocity, heading, agent_waypoints, agent_leg, agent_finished, watch, None)


@numba.njit(cache=True, nogil=True)
def _world_step_env(stage, agent_rudder, ids, los_table, waypoints, leg, y_int, beta_hat, finished, pid_table, z,
                    prev_error, primed, psi_d, params, param_index, state, command, consts, active, position, velocity,
                    heading, agent_waypoints, agent_leg, agent_finished, watch, environment):
    """:func:`_world_step` in wind and waves: ``environment`` holds the MMG ships' rows
    (:func:`marinetraffic.sim.dynamics.weather.environment`), each ship integrated by
    :func:`marinetraffic.sim.dynamics.kernel.advance_vessel_env`."""
    return _step_impl(stage, agent_rudder, ids, los_table, waypoints, leg, y_int, beta_hat, finished, pid_table, z,
                      prev_error, primed, psi_d, params, param_index, state, command, consts, active, position,
                      velocity, heading, agent_waypoints, agent_leg, agent_finished, watch, environment)


@numba.njit(cache=True, nogil=True)
def _step_impl(stage, agent_rudder, ids, los_table, waypoints, leg, y_int, beta_hat, finished, pid_table, z,
               prev_error, primed, psi_d, params, param_index, state, command, consts, active, position, velocity,
               heading, agent_waypoints, agent_leg, agent_finished, watch, environment):
    """The body of both step kernels; ``environment`` None (pruned at compile time) is calm water.  MMG row ``row``
    sails with the parameters ``params[param_index[row]]`` (a row per distinct hull: :func:`packed_hull_params`)."""
    n_agents = agent_rudder.shape[0]
    n_ap = psi_d.shape[0]
    agent_rows = ids[:n_agents]
    ap_rows = ids[n_agents:n_agents + n_ap]
    mmg_ids = ids[n_agents + n_ap:n_agents + n_ap + state.shape[0]]
    count = ids[n_agents + n_ap + state.shape[0]:n_agents + 2 * n_ap + state.shape[0]]
    dt = consts[2]
    if stage & _STAGE_MOTION:
        for k in range(n_agents):
            if not math.isfinite(agent_rudder[k]):
                return _BAD_RUDDER
        for k in range(n_agents):
            command[agent_rows[k], dynamics.C_DELTA] = agent_rudder[k]
    for k in range(n_ap):
        row = ap_rows[k]
        psi = state[row, dynamics.S_PSI]
        if stage & _STAGE_GUIDANCE:
            psi_d[k], leg[k], y_int[k], beta_hat[k], finished[k] = guidance.los_one(
                los_table, waypoints, count, k, leg[k], y_int[k], beta_hat[k], finished[k],
                state[row, dynamics.S_X], state[row, dynamics.S_Y], state[row, dynamics.S_U],
                state[row, dynamics.S_V], psi, dt)
        if stage & _STAGE_CONTROL:
            command[row, dynamics.C_DELTA], z[k], prev_error[k] = control.pid_one(
                pid_table[k, 0], pid_table[k, 1], pid_table[k, 2], pid_table[k, 3], z[k], prev_error[k], primed[k],
                psi, psi_d[k], state[row, dynamics.S_R], dt)
            primed[k] = True
    if not stage & _STAGE_MOTION:
        return -1
    bad = -1
    for row in range(mmg_ids.shape[0]):
        if not active[mmg_ids[row]]:
            continue
        if environment is None:
            ok = dynamics.kernel.advance_vessel(params[param_index[row]], state, row,
                                                command[row, dynamics.C_DELTA], command[row, dynamics.C_N], consts[0],
                                                consts[1], dt)
        else:
            ok = dynamics.kernel.advance_vessel_env(params[param_index[row]], state, row,
                                                    command[row, dynamics.C_DELTA], command[row, dynamics.C_N],
                                                    consts[0], consts[1], environment[row], True, dt)
        if not ok and bad < 0:
            bad = row
    _refresh_mmg(state, mmg_ids, active, consts, position, velocity, heading)
    _advance_agent_routes(ids, state, active, agent_waypoints, agent_leg, agent_finished, consts)
    if bad < 0 and _check_envelopes(state, active, mmg_ids, watch):
        return _ENVELOPE_CHANGED
    return bad


@numba.njit(cache=True, nogil=True)
def _overlapping_circles(ids, position, radius, active, out):
    """Rows (i, j), i < j, of the active circles among ships ``ids`` (ascending) that overlap or touch (within
    :data:`marinetraffic.sim.collision.CONTACT_TOL_M`) into ``out`` (room for every pair); returns how many."""
    count = 0
    for a in range(ids.shape[0]):
        i = ids[a]
        if not active[i]:
            continue
        for b in range(a + 1, ids.shape[0]):
            j = ids[b]
            if not active[j]:
                continue
            dx = position[i, 0] - position[j, 0]
            dy = position[i, 1] - position[j, 1]
            if math.sqrt(dx * dx + dy * dy) <= radius[i] + radius[j] + collision.CONTACT_TOL_M:
                out[count, 0] = i
                out[count, 1] = j
                count += 1
    return count


@numba.njit(cache=True, nogil=True)
def _check_envelopes(state, active, mmg_ids, watch):
    """Each active MMG ship's envelope code (:func:`marinetraffic.sim.dynamics.envelope.violation_code` on the bounds
    in ``watch[row, :ENVELOPE_SIZE]``) into ``watch[row, _WATCH_CODE]``; a change to a nonzero code sets
    ``watch[row, _WATCH_FLAG]``.  Returns whether any row was flagged."""
    changed = False
    for row in range(state.shape[0]):
        if not active[mmg_ids[row]]:
            continue
        c = envelope.violation_code(watch[row], state[row, dynamics.S_U], state[row, dynamics.S_V],
                                    state[row, dynamics.S_R])
        if c != watch[row, _WATCH_CODE]:
            watch[row, _WATCH_CODE] = c
            if c != 0:
                watch[row, _WATCH_FLAG] = 1.0
                changed = True
    return changed


@numba.njit(cache=True, nogil=True)
def _advance_agent_routes(ids, state, active, waypoints, leg, finished, consts):
    """The agents' route progress at their current positions (:func:`marinetraffic.gnc.route.advance_one` with the
    rule ``consts[5]``, the waypoint and success radii ``consts[3]`` and ``consts[4]``); retired agents keep theirs.
    ``ids`` and ``consts`` as in :func:`_world_step`."""
    n_agents = leg.shape[0]
    n_mmg = state.shape[0]
    n_ap = (ids.shape[0] - 2 * n_agents - n_mmg) // 2
    mmg_ids = ids[n_agents + n_ap:n_agents + n_ap + n_mmg]
    count = ids[n_agents + 2 * n_ap + n_mmg:]
    rule = int(consts[5])
    for k in range(n_agents):
        row = ids[k]
        if not active[mmg_ids[row]]:
            continue
        leg[k], finished[k] = route.advance_one(rule, waypoints, count, k, leg[k], finished[k],
                                                state[row, dynamics.S_X], state[row, dynamics.S_Y], consts[3], consts[4])


@numba.njit(cache=True, nogil=True)
def constant_poses(ids, start, velocity, active, t_s, position, velocity_out):
    """Positions (start + v t) and velocities over ground at ``t_s`` of the active constant-velocity ships ``ids``
    (rows of ``start`` and ``velocity``); the world and the batched env (:mod:`marinetraffic.envs.vector`) both
    move them with this."""
    for k in range(ids.shape[0]):
        i = ids[k]
        if not active[i]:
            continue
        position[i, 0] = start[k, 0] + velocity[k, 0] * t_s
        position[i, 1] = start[k, 1] + velocity[k, 1] * t_s
        velocity_out[i, 0] = velocity[k, 0]
        velocity_out[i, 1] = velocity[k, 1]


@numba.njit(cache=True, nogil=True)
def _refresh_mmg(state, mmg_ids, active, current, position, velocity, heading):
    """Poses and velocities over ground of the active MMG ships from their dynamics state."""
    for row in range(mmg_ids.shape[0]):
        i = mmg_ids[row]
        if not active[i]:
            continue
        psi = state[row, 2]
        u = state[row, 3]
        v = state[row, 4]
        c = math.cos(psi)
        s = math.sin(psi)
        position[i, 0] = state[row, 0]
        position[i, 1] = state[row, 1]
        velocity[i, 0] = u * c - v * s + current[0]
        velocity[i, 1] = u * s + v * c + current[1]
        heading[i] = psi
