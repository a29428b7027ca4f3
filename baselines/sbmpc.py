"""The COLREG-aware classical avoider: scenario-based MPC on top of LOS-PID, in two versions.

``sbmpc`` (version "2.4", :class:`SbMpcV2Avoider`): SB-MPC v2 (:mod:`marinetraffic.gnc.sbmpc`; Johansen et al. 2016,
Hagen et al. 2018): roles from the judge's COLREG classifier, course offsets relative to the path angle, keep /
slow / stop alternatives, Hagen's transitional cost, and a grounding cost from the scenario's chart (land, static
polygons and circles, the area boundary: ``infos[agent]["nav"].chart``).  Static bodies are costed by the chart
with their exact shapes, so only moving bodies are targets.  Action mode ``rudder+speed``: the planner's speed
factor is sent as the speed command.

``sbmpc-v1`` (version "1", :class:`SbMpcAvoider`): the version-0.1 planner (:mod:`marinetraffic.gnc.avoidance`),
bit-identical: 13 course offsets from -90 to +90 deg added to the LOS course, predicted with the LOS loop, static
polygons seen as circles.

The loop is LOS-PID's (:class:`~.los_pid.LosPid`); these classes only supply :meth:`course_offset`.  Privileged:
they read the navigation state, every visible body and the chart from ``infos[agent]["nav"]``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from marinetraffic.geometry import ssa_one
from marinetraffic.gnc import avoidance, guidance, route
from marinetraffic.gnc import sbmpc as sbmpc_v2

from .los_pid import AgentMemory, LosPid


def _path(nav, memory: AgentMemory) -> avoidance.PathRef:
    routes = route.Routes(np.array([[nav.leg_start_m, nav.leg_end_m]]), np.array([2]))
    return avoidance.PathRef(*guidance.leg_reference(memory.los_gains, memory.los_state, routes))


class SbMpcAvoider(LosPid):
    """LOS-PID with the SB-MPC v1 course offset (policy ``sbmpc-v1``)."""

    name = "sbmpc-v1"
    version = "1"

    def __init__(self, *, params: avoidance.SbMpcParams | None = None, **los_pid_options):
        self.planner = avoidance.SbMpc(params)
        super().__init__(**los_pid_options)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self._plans: dict[str, avoidance.SbMpcState] = {}

    def course_offset(self, agent: str, nav, memory: AgentMemory, psi_los: float) -> float:
        """The planner's offset for this decision, predicted along the leg the LOS law is steering on."""
        obstacles = nav.obstacles
        targets = avoidance.Targets(obstacles["position_m"], obstacles["velocity_mps"], obstacles["size_m"])
        state = self._plans.get(agent)
        if state is None:
            state = self.planner.initial_state(1, targets.m)
        path = _path(nav, memory)
        offset, self._plans[agent] = self.planner.plan(
            state, nav.position_m[None, :], nav.velocity_mps[None, :], np.array([psi_los]),
            np.array([nav.length_m]), np.array([nav.design_speed_mps]), targets, path=path,
            own_radius_m=np.array([nav.size_m]))
        return float(offset[0])


class SbMpcV2Avoider(LosPid):
    """LOS-PID with the SB-MPC v2 course and speed (policy ``sbmpc``; action ``rudder+speed``).

    The rudder is LOS-PID's towards the planned course; the speed command is the planned speed factor times the
    ship's *ordered* speed (its speed over ground at the first decision of the episode: what "keep" means),
    floored at the hull's lowest validated speed ("stop"), as a ``rudder+speed`` fraction through the hull's
    telegraph (``nav.telegraph``).  A ship that keeps its speed is commanded the fraction of its ordered speed
    (0 for a ship at its design speed: the design rpm it started with).
    """

    name = "sbmpc"
    # "2.4": turns to port measured from own course at the encounter's start, as the judge measures them: Rule 17(c)
    # along the prediction for a stand-on role (and for the crossing the judge opens when own ship returns across the
    # bow of a ship it has overtaken, its role held by Rule 13(d)), Rules 14/15 while a head-on or crossing ship is
    # closing; a stand-on ship acting for a crossing ship does not take nearly that ship's velocity (Rule 17(b)).
    # Also the return to the route: within the lookahead of its destination the ship steers for it, a return
    # deadline (k_return) charges holding off a leg it can no longer take back, and a prediction that arrives
    # carries no risk afterwards.  Then (issue 11, Imazu 17): for a ship that must arrive, a crossing ship with no
    # encounter open that will pass clear only after own ship's arrival is not an unresolved encounter, and the
    # return deadline is charged 1.5 L ahead along the prediction (was 0.5 L; tuned between measured failures).
    # "2.3": a commitment against chattering (Rule 8(b)): once a head-on or crossing give-way manoeuvre has been
    # readily apparent (or commanded), reducing the alteration costs k_commit while the role lasts and the reduction
    # brings that ship within commit_range_L (released for a stand-on or overtaking role, or when holding is itself
    # unsafe).  "2.2": with a stand-on and a give-way duty at once, the give-way action waits while the stand-on
    # role's give-way ship is in its early stage (Rule 17(a)(i) as the judge times it), unless the own Rule 16
    # deadline is near or comes before that ship fails; and a cost for leaving a ship abreast at its own speed (the
    # unresolved term nu_i).  "2.1": the COLREG costs as the judge reads them (Rules 8(b), 13(d), 14-16), a 50 L/U
    # horizon, the grounding cost ending at the leg's end (:func:`_leg_end`) and a steeper return to a destination
    # the ship would miss; "2" was the first version-2 planner of 0.2's development.
    version = "2.4"
    action = "rudder+speed"

    def __init__(self, *, params: sbmpc_v2.SbMpcV2Params | None = None, **los_pid_options):
        self.planner = sbmpc_v2.SbMpcV2(params)
        super().__init__(**los_pid_options)

    def reset(self, seed: int | None = None) -> None:
        super().reset(seed)
        self._plans: dict[str, sbmpc_v2.SbMpcV2State] = {}
        self._ordered_mps: dict[str, float] = {}
        self.last_speed_factor: dict[str, float] = {}

    def act(self, observations, infos):
        rudders = super().act(observations, infos)
        actions = {}
        for agent, rudder in rudders.items():
            nav = infos[agent]["nav"]
            speed = max(self.last_speed_factor.get(agent, 1.0) * self._ordered_mps[agent],
                        nav.telegraph.speed_low_mps)
            actions[agent] = np.array([float(rudder[0]) / 35.0, speed_fraction(nav.telegraph, speed)],
                                      dtype=np.float32)
        return actions

    def course_offset(self, agent: str, nav, memory: AgentMemory, psi_los: float) -> float:
        """The planner's course as an offset to the LOS course (0 when it keeps the nominal behaviour within the
        planner's return angle, so that LOS-PID's own guidance law steers then)."""
        obstacles = nav.obstacles
        moving = obstacles["moving"]
        targets = avoidance.Targets(obstacles["position_m"][moving], obstacles["velocity_mps"][moving],
                                    obstacles["size_m"][moving])
        state = self._plans.get(agent)
        if state is None:
            state = self.planner.initial_state(1, targets.m)
        path = _path(nav, memory)
        ordered = self._ordered_mps.setdefault(agent, float(np.hypot(*nav.velocity_mps)))
        offset, factor, state = self.planner.plan(
            state, nav.position_m[None, :], nav.velocity_mps[None, :], path.pi_p_rad,
            np.array([nav.length_m]), np.array([nav.design_speed_mps]), targets, path=path,
            own_radius_m=np.array([nav.size_m]), chart=nav.chart, nominal_speed_mps=np.array([ordered]),
            min_speed_mps=np.array([nav.telegraph.speed_low_mps]), leg_end_m=_leg_end(nav),
            arrive=np.array([len(nav.route_m) == 1]))
        self._plans[agent] = state
        self.last_speed_factor[agent] = float(factor[0])
        cap = math.radians(self.planner.params.return_angle_deg)
        if state.nominal[0] and abs(float(offset[0])) < cap - 1e-9 and not state.toward_destination[0]:
            return 0.0  # the nominal behaviour: LOS-PID's own guidance law
        return ssa_one(float(path.pi_p_rad[0]) + float(offset[0]) - psi_los)


ADVANCE_L = 3.0
"""How far (ship lengths) beyond a waypoint where the route turns the straight prediction still counts for land:
about a KCS turning circle's advance, the distance a ship runs on before its turn takes hold."""

ROUTE_TURN_DEG = 5.0
"""A route turning at a waypoint by more than this ends the straight prediction there (:func:`_leg_end`)."""


def _leg_end(nav) -> np.ndarray:
    """The planner's ``leg_end_m`` (1, 2): the destination on the last leg; :data:`ADVANCE_L` beyond a waypoint
    where the route turns by more than :data:`ROUTE_TURN_DEG`; else NaN (the route goes straight on).  Measured: at
    the waypoint itself (no advance), a ship avoiding traffic in channel-bend-v1 sailed onto the outer bank just
    beyond the bend (public-v3 seeds 1000002 and 1000004); without any end, every full-speed behaviour ran onto
    that bank within the horizon and the ship crept through the bend at half speed."""
    end = np.asarray(nav.leg_end_m, dtype=float)
    if len(nav.route_m) == 1:
        return end[None, :]
    a = end - np.asarray(nav.leg_start_m, dtype=float)
    b = np.asarray(nav.route_m[1], dtype=float) - end
    turn = abs(ssa_one(math.atan2(b[1], b[0]) - math.atan2(a[1], a[0])))
    if turn > math.radians(ROUTE_TURN_DEG):
        return (end + ADVANCE_L * nav.length_m * a / np.hypot(*a))[None, :]
    return np.full((1, 2), np.nan)


def speed_fraction(telegraph, speed_mps: float) -> float:
    """The ``rudder+speed`` speed fraction that commands ``speed_mps`` through ``telegraph`` (the inverse of
    :meth:`marinetraffic.sim.telegraph.Telegraph.speed_mps`), clipped to [-1, 1]."""
    u0 = telegraph.speed_design_mps
    if speed_mps >= u0:
        span = telegraph.speed_high_mps - u0
    else:
        span = u0 - telegraph.speed_low_mps
    fraction = (speed_mps - u0) / span if span > 0.0 else 0.0
    return min(max(fraction, -1.0), 1.0)


def _with_planner_fields(options: dict, params_type, default):
    fields = {f.name for f in dataclasses.fields(params_type)}
    planner = {k: options.pop(k) for k in list(options) if k in fields}
    if planner:
        for k, v in planner.items():
            if isinstance(v, list):
                planner[k] = tuple(v)
        base = options.pop("params", None) or default()
        options["params"] = dataclasses.replace(base, **planner)
    return options


def make_policy(**options) -> SbMpcV2Avoider:
    """Entry point ``sbmpc``: LOS-PID options plus ``params`` (a :class:`~marinetraffic.gnc.sbmpc.SbMpcV2Params`)
    or any of its fields by name (``safety_distance_L=4``: what ``--policy-option`` passes), which then replace the
    defaults'."""
    return SbMpcV2Avoider(**_with_planner_fields(options, sbmpc_v2.SbMpcV2Params, sbmpc_v2.SbMpcV2Params))


def make_policy_v1(**options) -> SbMpcAvoider:
    """Entry point ``sbmpc-v1``: LOS-PID options plus ``params`` (an
    :class:`~marinetraffic.gnc.avoidance.SbMpcParams`) or any of its fields by name, which then replace the
    defaults'."""
    return SbMpcAvoider(**_with_planner_fields(options, avoidance.SbMpcParams, avoidance.SbMpcParams))
