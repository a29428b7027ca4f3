"""Built-in random scenario generators: the seed paper's training distributions and multi-ship encounters.

The paper's training set-ups (Alam, Ramkumar Sudha & Somayajula, "AI on the Water", Section 3.4) tie random values
together (the obstacle lies on the line to a random destination), so they cannot be written as independent
distributions in YAML.  A scenario file names a generator and its parameters instead::

    generator:
      paper-static: {distance: [8 L, 18 L], on_line_probability: 0.6}

Each generator is a pure function of a ``numpy.random.Generator`` and parameters in SI; the same rng state gives
the same ships and obstacles.  Rejection sampling (bounded, deterministic given the rng) removes draws that would
start a ship inside an obstacle.

``paper_static`` (Section 3.4, static obstacle environment)
    Own ship at the origin heading north (+x, psi = 0) at 1 U.  Destination at a distance uniform in [8 L, 18 L] and
    a bearing uniform in [-180, 180) deg (as in the paper group's code).  One circular obstacle: with probability
    0.6 on the line to the destination at a fraction uniform in [0.25, 0.75] of the distance; otherwise uniformly
    (by area) inside a circle about the origin whose radius is a fraction uniform in [0.25, 0.75] of the distance.
    The paper gives no size for static obstacles; we draw the radius uniform in [0.25 L, 1.0 L]: the paper's
    dynamic-obstacle size range (0-1 L, read as a radius), bounded away from a point.  Off-line obstacles closer
    than ``start_clearance`` (1 L) from the ship's midship to their edge, or covering the destination's success
    circle, are redrawn (on-line obstacles never need it: 0.25 x 8 L - 1 L = 1 L).
    Option ``free_water_probability`` (ours, default 0: the paper's draw, bit for bit, since nothing extra is drawn):
    with that probability an episode has no obstacle and its destination distance is drawn from
    ``free_water_distance`` (default: ``distance``), so that a policy sees "nothing in view" and learns to hold its
    track (the paper's networks never see it and weave in open water).
``paper_dynamic`` (Section 3.4, dynamic obstacle environment)
    Same ship and destination.  The number of obstacles is not given in the paper; we draw it uniform in {1..4}.
    Each obstacle starts at a distance uniform in [5 L, 20 L] from the origin at a uniform bearing, moves at constant
    velocity with a speed uniform in [0, 1.67 U] and a uniform heading, and has a radius (the paper's size S_obs)
    uniform in [0, 1 L].  Obstacles overlapping another obstacle (with ``separation``) are redrawn.
``multi_crossing`` (ours, for multi-agent training)
    ``count`` agent ships converge on a crossing point near the origin (offset up to ``aim_spread``).  Their
    approach bearings are evenly spaced from a random start angle, each jittered by up to ``course_jitter`` of the
    spacing; speeds uniform in the ``speed`` range; all reach the crossing point near a common random time in the
    ``arrival_time`` range (each +- ``timing_spread``), and sail on to a destination as far beyond it as they
    started before it.  Draws with two ships closer than ``min_separation`` at the start are redrawn.
    Option ``agents`` (default: all ``count`` ships): only the first ``agents`` ships are agents; the others are
    scripted autopilot ships on the same crossing paths, each with an avoid model drawn from ``target_avoid``
    (weights ``target_avoid_weights``), so that a single-agent learner meets several ships at once.  The draw of
    the models comes after the geometry and only when some ship is scripted, so the all-agent episodes are
    unchanged.
``static_legs`` (ours, for training on routes that turn)
    Own ship at the origin heading north at 1 U, on a route of ``legs`` legs (a count uniform in the range, each leg
    ``leg_length`` long); the first leg's course is drawn from ``first_course`` (deg from north), and at each later
    waypoint the route turns by a magnitude drawn from ``turn``, to starboard or port with equal chance.  Each leg
    holds one circular obstacle with probability ``obstacle_probability``, at a fraction of the leg drawn from
    ``leg_fraction`` and off its line by a distance drawn from ``lateral_offset`` (either side), radius from
    ``obstacle_radius``.  An obstacle is redrawn while its edge lies within ``clearance`` of the start, of any
    waypoint (or within the success radius of one), of another leg's line or of another obstacle's edge: so each leg's
    obstacle is met on its own leg, after a turn, as in the seed paper's square test (Fig. 7), which has one route
    of this kind and a fixed geometry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .compiled import CONTROL_AGENT, CONTROL_AUTOPILOT, CONTROL_CONSTANT, CircleObstacle, VesselSpec, _frozen_array

MAX_TRIES = 1000


class GeneratorError(ValueError):
    """Parameters for which the generator cannot place its objects."""


@dataclass(frozen=True)
class Generated:
    vessels: tuple[VesselSpec, ...]
    circles: tuple[CircleObstacle, ...] = ()
    notes: dict = field(default_factory=dict)  # how the draw went (e.g. the static obstacle's placement)


@dataclass(frozen=True)
class PaperStatic:
    """Parameters in SI (see the module docstring)."""

    length_m: float  # reference ship length (for the hull clearance)
    name: str = "own"
    type: str = "kcs"
    speed_mps: float = 12.35
    distance_m: tuple[float, float] = (8 * 230.0, 18 * 230.0)
    on_line_probability: float = 0.6
    line_fraction: tuple[float, float] = (0.25, 0.75)
    circle_fraction: tuple[float, float] = (0.25, 0.75)
    obstacle_radius_m: tuple[float, float] = (0.25 * 230.0, 1.0 * 230.0)
    start_clearance_m: float = 230.0
    success_radius_m: float = 115.0
    free_water_probability: float = 0.0
    free_water_distance_m: tuple[float, float] | None = None  # None: distance_m


@dataclass(frozen=True)
class PaperDynamic:
    length_m: float
    name: str = "own"
    type: str = "kcs"
    speed_mps: float = 12.35
    distance_m: tuple[float, float] = (8 * 230.0, 18 * 230.0)
    count: tuple[int, int] = (1, 4)
    obstacle_distance_m: tuple[float, float] = (5 * 230.0, 20 * 230.0)
    obstacle_speed_mps: tuple[float, float] = (0.0, 1.67 * 12.35)
    obstacle_radius_m: tuple[float, float] = (0.0, 230.0)
    obstacle_type: str = "kcs"
    separation_m: float = 115.0


@dataclass(frozen=True)
class MultiCrossing:
    length_m: float
    count: int = 4
    type: str = "kcs"
    name_prefix: str = "ship"
    speed_mps: tuple[float, float] = (0.7 * 12.35, 12.35)
    arrival_time_s: tuple[float, float] = (12 * 18.63, 20 * 18.63)
    timing_spread: float = 0.15
    course_jitter: float = 0.25
    aim_spread_m: float = 460.0
    min_separation_m: float = 690.0
    agents: int | None = None  # None: every ship is an agent
    target_avoid: tuple[str, ...] = ("none",)
    target_avoid_weights: tuple[float, ...] = (1.0,)


@dataclass(frozen=True)
class EncounterDynamic:
    length_m: float
    name: str = "own"
    type: str = "kcs"
    speed_mps: float = 12.35
    distance_m: tuple[float, float] = (8 * 230.0, 18 * 230.0)
    count: tuple[int, int] = (1, 3)
    free_water_probability: float = 0.15
    meeting_fraction: tuple[float, float] = (0.3, 0.8)
    meeting_gap_m: float = 3 * 230.0
    turn_time_s: float = 18.63  # per radian of the initial turn onto the route (1 L/U)
    timing_spread: float = 0.1
    obstacle_speed_mps: tuple[float, float] = (0.2 * 12.35, 1.67 * 12.35)
    obstacle_radius_m: tuple[float, float] = (0.0, 230.0)
    aim_offset_m: float = 0.5 * 230.0
    start_range_m: float = 3 * 230.0
    separation_m: float = 115.0
    obstacle_type: str = "kcs"


@dataclass(frozen=True)
class StaticLegs:
    length_m: float
    name: str = "own"
    type: str = "kcs"
    speed_mps: float = 12.35
    legs: tuple[int, int] = (2, 4)
    leg_length_m: tuple[float, float] = (8 * 230.0, 16 * 230.0)
    first_course_rad: tuple[float, float] = (-math.pi / 4, math.pi / 4)
    turn_rad: tuple[float, float] = (math.pi / 4, 2 * math.pi / 3)
    obstacle_probability: float = 0.8
    leg_fraction: tuple[float, float] = (0.3, 0.6)
    lateral_offset_m: tuple[float, float] = (0.0, 230.0)
    obstacle_radius_m: tuple[float, float] = (0.25 * 230.0, 230.0)
    clearance_m: float = 230.0
    success_radius_m: float = 115.0


SITUATIONS = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken")
"""The encounter families of ``colregs_encounter`` (named as :mod:`marinetraffic.gnc.colregs` names situations, from
the own ship's side)."""

SITUATION_GEOMETRY: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    # situation: (target course relative to the own ship's, deg), (target speed / own speed)
    "head-on": ((174.0, 186.0), (0.7, 1.1)),             # within Rule 14's "nearly reciprocal"
    "crossing-give-way": ((-135.0, -45.0), (0.6, 1.2)),  # heading west-ish: comes from starboard (Rule 15)
    "crossing-stand-on": ((45.0, 135.0), (0.6, 1.2)),    # heading east-ish: comes from port (Rule 17)
    "overtaking": ((-10.0, 10.0), (0.3, 0.6)),           # slower, ahead, same way (Rule 13, own overtakes)
    # Nearly parallel (+-3 deg): the target closes at 0.15-0.3 U, so a small error in its speed moves the meeting
    # far along the route; on parallel courses it still passes within the aim offset.
    "being-overtaken": ((-3.0, 3.0), (1.15, 1.3)),       # faster, astern (kcs-mmg-standard is valid to 1.3 U0)
}


@dataclass(frozen=True)
class ColregsEncounter:
    length_m: float
    name: str = "own"
    type: str = "kcs-mmg-standard"
    speed_mps: float = 12.35
    route_length_m: float = 30 * 230.0
    target_name: str = "target"
    target_type: str = "kcs-mmg-standard"
    situations: tuple[str, ...] = SITUATIONS
    meeting_distance_m: tuple[float, float] = (10 * 230.0, 18 * 230.0)
    aim_offset_m: float = 0.5 * 230.0
    run_on_m: float = 15 * 230.0
    target_avoid: tuple[str, ...] = ("none",)
    target_avoid_weights: tuple[float, ...] = (1.0,)
    start_separation_m: float = 3 * 230.0


def _ship(name, type_, control, x, y, psi, speed, route=(), radius=None) -> VesselSpec:
    return VesselSpec(name=name, type=type_, control=control, x_m=float(x), y_m=float(y), psi_rad=float(psi),
                      speed_mps=float(speed), route_m=_frozen_array(list(route), (2,)), radius_m=radius)


def _destination(rng: np.random.Generator, distance_m: tuple[float, float]) -> tuple[float, float, float]:
    distance = rng.uniform(*distance_m)
    bearing = rng.uniform(-math.pi, math.pi)
    return distance, distance * math.cos(bearing), distance * math.sin(bearing)


def paper_static(rng: np.random.Generator, p: PaperStatic) -> Generated:
    """One episode of the paper's static-obstacle training distribution."""
    # Drawn only when asked for, so that the paper's distribution keeps its exact stream.
    if p.free_water_probability > 0.0 and rng.uniform() < p.free_water_probability:
        distance, gx, gy = _destination(rng, p.free_water_distance_m or p.distance_m)
        own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, [(gx, gy)])
        return Generated((own,), (), {"placement": "free-water", "distance_m": distance, "circle_radius_m": None})
    distance, gx, gy = _destination(rng, p.distance_m)
    own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, [(gx, gy)])
    on_line = bool(rng.uniform() < p.on_line_probability)
    for _ in range(MAX_TRIES):
        radius = rng.uniform(*p.obstacle_radius_m)
        if on_line:
            fraction = rng.uniform(*p.line_fraction)
            ox, oy = fraction * gx, fraction * gy
            circle_m = None
        else:
            circle_m = rng.uniform(*p.circle_fraction) * distance
            r = circle_m * math.sqrt(rng.uniform())  # uniform by area inside the circle
            theta = rng.uniform(-math.pi, math.pi)
            ox, oy = r * math.cos(theta), r * math.sin(theta)
        clear_start = math.hypot(ox, oy) - radius >= p.start_clearance_m
        clear_goal = math.hypot(ox - gx, oy - gy) - radius >= p.success_radius_m
        if clear_start and clear_goal:
            break
    else:
        raise GeneratorError("paper-static: no obstacle position clears the start and the destination; reduce "
                             "obstacle_radius or start_clearance")
    notes = {"placement": "line" if on_line else "circle", "distance_m": distance,
             "circle_radius_m": circle_m}
    return Generated((own,), (CircleObstacle(float(ox), float(oy), float(radius)),), notes)


def paper_dynamic(rng: np.random.Generator, p: PaperDynamic) -> Generated:
    """One episode of the paper's dynamic-obstacle training distribution."""
    distance, gx, gy = _destination(rng, p.distance_m)
    own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, [(gx, gy)])
    count = int(rng.integers(p.count[0], p.count[1], endpoint=True))
    half_length = 0.5 * p.length_m
    placed: list[tuple[float, float, float]] = []
    obstacles = []
    for index in range(count):
        for _ in range(MAX_TRIES):
            r = rng.uniform(*p.obstacle_distance_m)
            bearing = rng.uniform(-math.pi, math.pi)
            ox, oy = r * math.cos(bearing), r * math.sin(bearing)
            speed = rng.uniform(*p.obstacle_speed_mps)
            heading = rng.uniform(-math.pi, math.pi)
            radius = rng.uniform(*p.obstacle_radius_m)
            clear_own = math.hypot(ox, oy) - radius > half_length + p.separation_m
            clear_others = all(math.hypot(ox - x, oy - y) > radius + rr + p.separation_m for x, y, rr in placed)
            if clear_own and clear_others:
                break
        else:
            raise GeneratorError("paper-dynamic: cannot place the obstacles apart; reduce count or radius")
        placed.append((ox, oy, radius))
        obstacles.append(_ship(f"obstacle{index + 1}", p.obstacle_type, CONTROL_CONSTANT, ox, oy, heading, speed,
                               radius=float(radius)))
    return Generated((own, *obstacles), (), {"count": count, "distance_m": distance})


def multi_crossing(rng: np.random.Generator, p: MultiCrossing) -> Generated:
    """Several agent ships converging on one crossing point."""
    spacing = 2.0 * math.pi / p.count
    for _ in range(MAX_TRIES):
        base = rng.uniform(-math.pi, math.pi)
        arrival = rng.uniform(*p.arrival_time_s)
        ships = []
        for i in range(p.count):
            approach = base + i * spacing + rng.uniform(-1.0, 1.0) * p.course_jitter * spacing
            speed = rng.uniform(*p.speed_mps)
            time_s = arrival * (1.0 + rng.uniform(-p.timing_spread, p.timing_spread))
            aim_r = p.aim_spread_m * math.sqrt(rng.uniform())
            aim_t = rng.uniform(-math.pi, math.pi)
            ax, ay = aim_r * math.cos(aim_t), aim_r * math.sin(aim_t)
            run = speed * time_s
            # The ship comes from the approach bearing (seen from the aim point) and heads across it.
            sx, sy = ax + run * math.cos(approach), ay + run * math.sin(approach)
            heading = approach + math.pi
            gx, gy = ax - run * math.cos(approach), ay - run * math.sin(approach)
            ships.append((sx, sy, heading, speed, gx, gy))
        starts = np.array([(s[0], s[1]) for s in ships])
        gaps = np.hypot(*(starts[:, None, :] - starts[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(gaps, np.inf)
        if gaps.min() >= p.min_separation_m:
            break
    else:
        raise GeneratorError("multi-crossing: cannot keep the ships apart at the start; lower min_separation")
    agents = p.count if p.agents is None else p.agents
    models = ["none"] * p.count
    if agents < p.count:
        weights = np.asarray(p.target_avoid_weights, dtype=float)
        for i in range(agents, p.count):
            models[i] = p.target_avoid[int(rng.choice(len(p.target_avoid), p=weights / weights.sum()))]
    vessels = []
    for i, (sx, sy, h, v, gx, gy) in enumerate(ships):
        psi = math.atan2(math.sin(h), math.cos(h))
        if i < agents:
            vessels.append(_ship(f"{p.name_prefix}{i + 1}", p.type, CONTROL_AGENT, sx, sy, psi, v, [(gx, gy)]))
        else:
            vessels.append(VesselSpec(name=f"{p.name_prefix}{i + 1}", type=p.type, control=CONTROL_AUTOPILOT,
                                      x_m=float(sx), y_m=float(sy), psi_rad=float(psi), speed_mps=float(v),
                                      route_m=_frozen_array([(gx, gy)], (2,)), avoid_model=models[i]))
    notes = {"arrival_time_s": arrival}
    if agents < p.count:
        notes["target_avoid"] = tuple(models[agents:])
    return Generated(tuple(vessels), (), notes)


def own_arrival_time(route_distance_m: float, turn_rad: float, speed_mps: float, turn_time_s: float) -> float:
    """When a ship starting on a heading ``turn_rad`` off its route reaches ``route_distance_m`` along it: sailing
    the distance at its speed, plus ``turn_time_s`` per radian of the initial turn (the turn costs time before the
    ship makes way along the route)."""
    return route_distance_m / speed_mps + abs(turn_rad) * turn_time_s


def _meeting_fractions(rng: np.random.Generator, count: int, distance: float, p: EncounterDynamic) -> list[float]:
    """``count`` meeting fractions in ``meeting_fraction``, at least ``meeting_gap`` apart along the route (fewer
    when the route is too short to hold them all), uniform over the spacings that keep the gap: sorted uniform
    draws on the span less the gaps, each then moved on by the gaps before it."""
    lo, hi = p.meeting_fraction
    span = (hi - lo) * distance
    fits = 1 + int(span // p.meeting_gap_m) if p.meeting_gap_m > 0 else count
    count = min(count, fits)
    free = span - (count - 1) * p.meeting_gap_m
    starts = np.sort(rng.uniform(0.0, free, count))
    return [lo + (float(x) + i * p.meeting_gap_m) / distance for i, x in enumerate(starts)]


def encounter_dynamic(rng: np.random.Generator, p: EncounterDynamic) -> Generated:
    """One episode of the encounter-rich dynamic distribution (moving circles drawn to meet the own ship)."""
    distance, gx, gy = _destination(rng, p.distance_m)
    own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, [(gx, gy)])
    if rng.uniform() < p.free_water_probability:
        return Generated((own,), (), {"count": 0, "distance_m": distance, "meetings": []})
    route_angle = math.atan2(gy, gx)
    ux, uy = gx / distance, gy / distance
    wanted = int(rng.integers(p.count[0], p.count[1], endpoint=True))
    fractions = _meeting_fractions(rng, wanted, distance, p)
    half_length = 0.5 * p.length_m
    placed: list[tuple[float, float, float]] = []
    obstacles, meetings = [], []
    for index, fraction in enumerate(fractions):
        mx, my = fraction * distance * ux, fraction * distance * uy
        nominal = own_arrival_time(fraction * distance, route_angle, p.speed_mps, p.turn_time_s)
        for _ in range(MAX_TRIES):
            t = nominal * (1.0 + rng.uniform(-p.timing_spread, p.timing_spread))
            course = route_angle + rng.uniform(-math.pi, math.pi)
            speed = rng.uniform(*p.obstacle_speed_mps)
            radius = rng.uniform(*p.obstacle_radius_m)
            offset = rng.uniform(-p.aim_offset_m, p.aim_offset_m)
            cx, cy = math.cos(course), math.sin(course)
            # At time t the obstacle is at the meeting point shifted `offset` across its own course.
            ax, ay = mx - offset * cy, my + offset * cx
            ox, oy = ax - speed * t * cx, ay - speed * t * cy
            clear_own = math.hypot(ox, oy) - radius >= max(p.start_range_m, half_length + p.separation_m)
            clear_others = all(math.hypot(ox - x, oy - y) > radius + rr + p.separation_m for x, y, rr in placed)
            if clear_own and clear_others:
                break
        else:
            raise GeneratorError("encounter-dynamic: cannot place an obstacle clear of the ship and the others; "
                                 "reduce start_range, separation or obstacle_radius")
        placed.append((ox, oy, radius))
        obstacles.append(_ship(f"obstacle{index + 1}", p.obstacle_type, CONTROL_CONSTANT, ox, oy,
                               math.atan2(cy, cx), speed, radius=float(radius)))
        meetings.append({"point_m": (mx, my), "time_s": t, "offset_m": offset})
    return Generated((own, *obstacles), (), {"count": len(obstacles), "distance_m": distance, "meetings": meetings})


def colregs_encounter(rng: np.random.Generator, p: ColregsEncounter) -> Generated:
    """One own ship and one scripted hull ship in a random COLREG situation."""
    own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, [(p.route_length_m, 0.0)])
    situation = p.situations[int(rng.integers(len(p.situations)))]
    weights = np.asarray(p.target_avoid_weights, dtype=float)
    model = p.target_avoid[int(rng.choice(len(p.target_avoid), p=weights / weights.sum()))]
    (course_lo, course_hi), (speed_lo, speed_hi) = SITUATION_GEOMETRY[situation]
    for _ in range(MAX_TRIES):
        meet = rng.uniform(*p.meeting_distance_m)
        t = meet / p.speed_mps
        course = math.radians(rng.uniform(course_lo, course_hi))
        speed = rng.uniform(speed_lo, speed_hi) * p.speed_mps
        offset = rng.uniform(-p.aim_offset_m, p.aim_offset_m)
        cx, cy = math.cos(course), math.sin(course)
        ax, ay = meet - offset * cy, offset * cx
        sx, sy = ax - speed * t * cx, ay - speed * t * cy
        if math.hypot(sx, sy) >= p.start_separation_m:
            break
    else:
        raise GeneratorError(f"colregs-encounter: cannot start the {situation} target {p.start_separation_m:g} m "
                             "from the own ship; lower start_separation or lengthen meeting_distance")
    ex, ey = ax + p.run_on_m * cx, ay + p.run_on_m * cy
    target = VesselSpec(name=p.target_name, type=p.target_type, control=CONTROL_AUTOPILOT, x_m=float(sx),
                        y_m=float(sy), psi_rad=float(math.atan2(cy, cx)), speed_mps=float(speed),
                        route_m=_frozen_array([(ex, ey)], (2,)), avoid_model=model)
    notes = {"situation": situation, "target_avoid": model, "meeting_point_m": (meet, 0.0), "time_s": t,
             "offset_m": offset}
    return Generated((own, target), (), notes)


def _segment_distance(px: float, py: float, a: tuple[float, float], b: tuple[float, float]) -> float:
    """Distance from point (px, py) to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = ((px - a[0]) * dx + (py - a[1]) * dy) / (dx * dx + dy * dy)
    t = min(max(t, 0.0), 1.0)
    return math.hypot(px - a[0] - t * dx, py - a[1] - t * dy)


def static_legs(rng: np.random.Generator, p: StaticLegs) -> Generated:
    """One episode of a multi-leg route with static obstacles on its legs (module docstring)."""
    count = int(rng.integers(p.legs[0], p.legs[1] + 1))
    course = rng.uniform(*p.first_course_rad)
    points = [(0.0, 0.0)]
    turns = []
    for k in range(count):
        if k > 0:
            turn = rng.uniform(*p.turn_rad) * (1.0 if rng.uniform() < 0.5 else -1.0)
            turns.append(turn)
            course += turn
        leg = rng.uniform(*p.leg_length_m)
        x, y = points[-1]
        points.append((x + leg * math.cos(course), y + leg * math.sin(course)))
    circles: list[CircleObstacle] = []
    legs_with_obstacle = []
    for k in range(count):
        if not rng.uniform() < p.obstacle_probability:
            continue
        (ax, ay), (bx, by) = points[k], points[k + 1]
        leg = math.hypot(bx - ax, by - ay)
        nx, ny = -(by - ay) / leg, (bx - ax) / leg  # the leg's left normal
        for _ in range(MAX_TRIES):
            fraction = rng.uniform(*p.leg_fraction)
            offset = rng.uniform(*p.lateral_offset_m) * (1.0 if rng.uniform() < 0.5 else -1.0)
            radius = rng.uniform(*p.obstacle_radius_m)
            ox = ax + fraction * (bx - ax) + offset * nx
            oy = ay + fraction * (by - ay) + offset * ny
            edge = p.clearance_m + radius
            fits = all(math.hypot(ox - wx, oy - wy) >= max(edge, p.success_radius_m + radius) for wx, wy in points)
            fits = fits and all(_segment_distance(ox, oy, points[j], points[j + 1]) >= edge
                                for j in range(count) if j != k)
            fits = fits and all(math.hypot(ox - c.x_m, oy - c.y_m) >= edge + c.radius_m for c in circles)
            if fits:
                break
        else:
            raise GeneratorError(f"static-legs: no obstacle position on leg {k + 1} clears the start, the waypoints, "
                                 "the other legs and obstacles; reduce obstacle_radius, lateral_offset or clearance")
        circles.append(CircleObstacle(float(ox), float(oy), float(radius)))
        legs_with_obstacle.append(k)
    own = _ship(p.name, p.type, CONTROL_AGENT, 0.0, 0.0, 0.0, p.speed_mps, points[1:])
    notes = {"legs": count, "turns_deg": [math.degrees(t) for t in turns], "obstacle_legs": legs_with_obstacle}
    return Generated((own,), tuple(circles), notes)


def agent_names(generator: str, params) -> tuple[str, ...]:
    """The agents a generator creates (known before sampling)."""
    if generator == "multi-crossing":
        agents = params.count if params.agents is None else params.agents
        return tuple(f"{params.name_prefix}{i + 1}" for i in range(agents))
    return (params.name,)


def vessel_names(generator: str, params) -> tuple[str, ...]:
    """Every vessel name a generator may create."""
    if generator in ("paper-dynamic", "encounter-dynamic"):
        return (params.name, *(f"obstacle{i + 1}" for i in range(max(params.count))))
    if generator == "colregs-encounter":
        return (params.name, params.target_name)
    return agent_names(generator, params)
