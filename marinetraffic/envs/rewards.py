"""The paper's reward and its wandering ending (Sections 3.3-3.4, eqs. 9-11): the step terms and the wandering
test as numba functions (:func:`score_kernel`, which the environment runs once per step for every live agent, on the
errors its sensing kernel wrote), and the terminal rewards of every ending (:func:`reward`).

Per step, from the current leg: r1 = 2 exp(-d_c^2 / 12.5) - 1 (d_c in L), r2 = 1.3 exp(-10 |chi_e|) - 0.3,
r3 = -d_wp / 4 (d_wp in L), r_t = r1 + r2 + r3.  On the step that ends an episode the terminal reward replaces the
step reward, as in the paper group's code: +20 on reaching the destination, -100 on a collision with a static body,
-200 with a moving one.  Wandering (eq. 11) ends the episode with the step reward plus ``Rewards.wandering`` (0: the
paper names no penalty).

Eq. 11 reads: v1 . v2 < 0 and U . v2 < 0, with v1 the current leg (from its start to the waypoint), v2 the vector
from the ship to the waypoint and U the ship's velocity over ground.  The first says the ship is past the waypoint
along the leg, the second that it is moving away from it: it can no longer reach the waypoint without turning back.  The test runs on the world's current leg under either
waypoint rule (:mod:`marinetraffic.gnc.route`); under ``along-track`` acceptance a ship past an intermediate
waypoint's perpendicular is already on the next leg, so the test can hold on the last leg only: wandering is judged
against the destination alone.
"""

from __future__ import annotations

import math

import numba

from ..gnc import route
from ..scenario.compiled import Rewards

_jit = numba.njit(cache=True, nogil=True)

END_GOAL = "goal"
END_COLLISION = "collision"
END_WANDERING = "wandering"
END_TIME = "time_limit"
ENDINGS = (END_GOAL, END_COLLISION, END_WANDERING, END_TIME)
"""The ways an agent's episode ends (``infos[agent]["end"]``); the first three terminate it, the time limit
truncates it."""


@_jit
def step_terms(d_c_L, chi_e_rad, d_wp_L, cross_track_scale_L2, course_gain, course_amplitude, course_offset,
               distance_divisor_L):
    """(r1, r2, r3) of one agent at one step (paper eq. 9)."""
    r1 = 2.0 * math.exp(-d_c_L * d_c_L / cross_track_scale_L2) - 1.0
    r2 = course_amplitude * math.exp(-course_gain * abs(chi_e_rad)) - course_offset
    r3 = -d_wp_L / distance_divisor_L
    return r1, r2, r3


@_jit
def wandering(px, py, vx, vy, sx, sy, ex, ey):
    """The paper's eq. 11 for a ship at (px, py) moving (vx, vy) on the leg (sx, sy) -> (ex, ey)."""
    to_x = ex - px
    to_y = ey - py
    past = (ex - sx) * to_x + (ey - sy) * to_y < 0.0
    leaving = vx * to_x + vy * to_y < 0.0
    return past and leaving


@_jit
def score_kernel(active, ship, count, waypoints, leg, pos, vel, errors, constants, terms, wander):
    """Step terms (r1, r2, r3) into ``terms`` (A, 3) and the wandering test into ``wander`` (A,; bool, or 1.0 / 0.0
    in a float array) of every agent a whose ship ``ship[a]`` is active (other rows untouched): ``errors[a]`` =
    (d_c, chi_e, d_wp) in the agent's own units (the sensing kernel's own-state columns), ``constants`` as
    :func:`reward_constants`, the leg from the world's route state."""
    for a in range(ship.shape[0]):
        i = ship[a]
        if not active[i]:
            continue
        terms[a, 0], terms[a, 1], terms[a, 2] = step_terms(errors[a, 0], errors[a, 1], errors[a, 2], constants[0],
                                                           constants[1], constants[2], constants[3], constants[4])
        sx, sy, ex, ey = route.leg_points(waypoints, count, a, leg[a])
        wander[a] = wandering(pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], sx, sy, ex, ey)


def reward(rewards: Rewards, ending: str | None, r1: float, r2: float, r3: float, moving: bool = False
           ) -> tuple[float, float]:
    """(reward, terminal reward) of one agent's step that ended with ``ending`` (None: the episode goes on;
    ``moving``: a collision's other party moves).  A goal or a collision replaces the step reward with its
    terminal reward; wandering adds its own to the step reward; the time limit adds nothing."""
    step = r1 + r2 + r3
    if ending == END_COLLISION:
        terminal = rewards.collision_moving if moving else rewards.collision_static
        return terminal, terminal
    if ending == END_GOAL:
        return rewards.goal, rewards.goal
    if ending == END_WANDERING:
        return step + rewards.wandering, rewards.wandering
    return step, 0.0


def reward_constants(rewards: Rewards) -> tuple[float, float, float, float, float]:
    """The per-step constants of a scenario's :class:`Rewards`, in the order :func:`step_terms` takes them."""
    return (rewards.cross_track_scale_L2, rewards.course_gain, rewards.course_amplitude, rewards.course_offset,
            rewards.distance_divisor_L)
