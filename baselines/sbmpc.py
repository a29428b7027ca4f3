"""The COLREG-aware classical avoider: scenario-based MPC (Johansen, Perez & Cristofaro 2016) on top of LOS-PID.

Every decision step the SB-MPC planner (:mod:`marinetraffic.gnc.avoidance`, the same one scripted ``avoid: true``
traffic uses) chooses a course offset among 13 values from -90 to +90 deg by predicting the own ship (with the LOS
loop) and every visible body in straight lines over the horizon, minimising collision risk, COLREG violations,
deviation and changes of mind; the offset is added to the LOS course and the PID autopilot steers to it.  The loop
is LOS-PID's (:class:`~.los_pid.LosPid`); this class only supplies :meth:`SbMpcAvoider.course_offset`.

Privileged: it reads the navigation state and every visible body from ``infos[agent]["nav"]``.
"""

from __future__ import annotations

import numpy as np

from marinetraffic.gnc import avoidance, guidance, route

from .los_pid import AgentMemory, LosPid


class SbMpcAvoider(LosPid):
    """LOS-PID with the SB-MPC course offset."""

    name = "sbmpc"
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
        routes = route.Routes(np.array([[nav.leg_start_m, nav.leg_end_m]]), np.array([2]))
        path = avoidance.PathRef(*guidance.leg_reference(memory.los_gains, memory.los_state, routes))
        offset, self._plans[agent] = self.planner.plan(
            state, nav.position_m[None, :], nav.velocity_mps[None, :], np.array([psi_los]),
            np.array([nav.length_m]), np.array([nav.design_speed_mps]), targets, path=path,
            own_radius_m=np.array([nav.size_m]))
        return float(offset[0])


def make_policy(**options) -> SbMpcAvoider:
    """Entry point ``sbmpc``: LOS-PID options plus ``params`` (an :class:`~marinetraffic.gnc.avoidance.SbMpcParams`)
    or any of its fields by name (``safety_distance_L=3``: what ``--policy-option`` passes), which then replace the
    defaults'."""
    import dataclasses

    fields = {f.name for f in dataclasses.fields(avoidance.SbMpcParams)}
    planner = {k: options.pop(k) for k in list(options) if k in fields}
    if planner:
        base = options.pop("params", None) or avoidance.SbMpcParams()
        options["params"] = dataclasses.replace(base, **planner)
    return SbMpcAvoider(**options)
