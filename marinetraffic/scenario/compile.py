"""Validated scenario file -> :class:`~marinetraffic.scenario.compiled.ScenarioInstance` (SI, fully sampled).

Randomness: ``numpy.random.SeedSequence(seed)`` is spawned into four children, one for the file's own distributions
(drawn in document order: time, termination, environment, obstacles, vessels, rewards, sensing), one for the
built-in generator, one for the wind's gust phases and one for the wave phases, so that the same seed gives the same
instance in any process (the first two are the children a spawn of two gives, so files without weather sample as
before).  A file without randomness draws its weather seeds from seed 0.

Weather bounds (physical, not a model's validity): mean wind at most ``MAX_WIND_MPS`` (hurricane force is 32.7
m/s); significant height at most ``MAX_HS_M``, peak period in ``PEAK_PERIOD_RANGE_S``, and the sea-state
steepness 2 pi Hs / (g Tp^2) at most ``MAX_STEEPNESS`` (1/15, the limit of DNV-RP-C205 sec. 3.5.5 for short
periods; steeper seas break).  Waves give a peak period or a steepness (which sets the period from the drawn Hs, so
that a training distribution of Hs never draws a breaking sea).

Every quantity is held to the hard bounds of :mod:`.bounds` (coordinates, distances, speeds, angles, time step and
sub-steps, rewards, noise, track origins), on every sample, so that what validates runs without NaN, hang or crash.

Checks that need numbers (and so run on every sample): waypoints closer than the success or waypoint radius to the
previous waypoint or the start, waypoints inside obstacles or land or outside the boundary, invalid polygons, and
overlapping start positions (hull outlines from :func:`marinetraffic.geometry.hull_outline`, or circles of the
ship's ``radius``, against each other, static obstacles and land; and starts outside the boundary).  The pair tests
go through shapely STR trees (a broad phase), so a fleet of n ships costs about n log n, not n^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import geometry
from ..sim.vessels import CATALOGUE
from . import bounds
from . import compiled as c
from . import generate
from .errors import Problem, ScenarioError, format_field
from .quantities import Expr, QuantityError, Reference, check_sign
from .schema import HeadingExpr, PointExpr, ScenarioFile
from .tracks import RawTrack, pose_at, to_local

DEFAULT_MAX_STEPS = 160  # the paper's episode limit
MAX_WIND_MPS = 50.0
MAX_HS_M = 20.0
PEAK_PERIOD_RANGE_S = (2.0, 30.0)
MAX_STEEPNESS = 1.0 / 15.0


@dataclass
class _Context:
    ref: Reference
    rng: np.random.Generator | None
    locate: object  # loc -> (line, column)
    path: object
    seed: int | None
    problems: list

    def fail(self, loc, message: str) -> None:
        line, column = self.locate(loc)
        suffix = f" (sample with seed {self.seed})" if self.seed is not None and self.rng is not None else ""
        self.problems.append(Problem(message + suffix, self.path, line, column, format_field(loc)))

    def q(self, expr: Expr, loc, sign: str | None = None, high: float | None = None, what: str = "",
          unit: str = "", low: float | None = None) -> float:
        """The SI value of ``expr``; ``sign`` and the bounds [``low``, ``high``] (:mod:`.bounds`) are checked on the
        value drawn, so a distribution cannot draw past them either."""
        try:
            value = expr.resolve(self.ref, self.rng)
            if not math.isfinite(value):
                raise QuantityError(f"the value is not finite ({value})")
            check_sign(value, sign, f"{value:.6g} (SI) drawn from {type(expr).__name__.lower()}")
        except (QuantityError, OverflowError, ValueError) as exc:
            self.fail(loc, str(exc))
            return math.nan
        if high is not None and value > high or low is not None and value < low:
            limits = f"[{low:g}, {high:g}]" if low is not None and high is not None else (
                f"at most {high:g}" if high is not None else f"at least {low:g}")
            self.fail(loc, f"{what or 'the value'} {value:.6g}{unit and ' ' + unit} is out of bounds: "
                           f"{limits}{unit and ' ' + unit} (marinetraffic.scenario.bounds)")
            return math.nan
        return value

    def coordinate(self, expr: Expr, loc) -> float:
        return self.q(expr, loc, None, bounds.MAX_COORDINATE_M, "coordinate", "m", -bounds.MAX_COORDINATE_M)

    def distance(self, expr: Expr, loc, sign: str = "nonnegative", high: float = bounds.MAX_DISTANCE_M,
                 what: str = "distance") -> float:
        return self.q(expr, loc, sign, high, what, "m")

    def angle(self, expr: Expr, loc, limit_deg: float = bounds.MAX_ANGLE_DEG, what: str = "angle") -> float:
        value = self.q(expr, loc)
        if math.isfinite(value) and abs(value) > math.radians(limit_deg):
            self.fail(loc, f"{what} {math.degrees(value):.6g} deg is out of bounds: [{-limit_deg:g}, {limit_deg:g}] "
                           "deg (marinetraffic.scenario.bounds)")
            return math.nan
        return value

    def point(self, p: PointExpr, loc) -> tuple[float, float]:
        if p.kind == "xy":
            return self.coordinate(p.a, loc), self.coordinate(p.b, loc)
        r, b = self.distance(p.a, loc, high=bounds.MAX_COORDINATE_M, what="range"), self.angle(p.b, loc)
        return r * math.cos(b), r * math.sin(b)

    def heading(self, h: HeadingExpr, loc, x: float, y: float) -> float:
        if h.angle is not None:
            return float(geometry.ssa(self.angle(h.angle, loc)))
        tx, ty = self.point(h.towards, loc + ("towards",))
        if math.hypot(tx - x, ty - y) == 0.0:
            self.fail(loc, "heading towards the ship's own position is undefined")
            return 0.0
        return math.atan2(ty - y, tx - x)


def compile_instance(spec: ScenarioFile, *, scenario_id: str, family: str, content_hash: str,
                     reference_ship: str, tracks: dict[int, RawTrack], seed: int | None, random: bool, locate,
                     path) -> c.ScenarioInstance:
    """Sample and compile; raise :class:`ScenarioError` listing every problem found in this sample."""
    ref_vessel = CATALOGUE[reference_ship]
    ref = Reference(ref_vessel.length_m, ref_vessel.design_speed_mps)
    if random:
        file_seq, generator_seq, wind_seq, waves_seq = np.random.SeedSequence(seed).spawn(4)
        file_rng, generator_rng = np.random.default_rng(file_seq), np.random.default_rng(generator_seq)
    else:
        file_rng = generator_rng = None
        wind_seq, waves_seq = np.random.SeedSequence(0).spawn(4)[2:]
    ctx = _Context(ref, file_rng, locate, path, seed, [])

    dt_s = ctx.q(spec.time.step, ("time", "step"), "positive", bounds.MAX_STEP_S, "time step", "s")
    max_substep_s = ctx.q(spec.time.max_substep, ("time", "max_substep"), "positive",
                          bounds.MAX_SUBSTEP_ND * ref_vessel.time_scale_s, "largest sub-step", "s")
    _check_substeps(ctx, spec, dt_s, max_substep_s / ref_vessel.time_scale_s)

    t = spec.termination
    success_m = ctx.distance(t.success_radius, ("termination", "success_radius"), "positive", what="radius")
    waypoint_m = (ctx.distance(t.waypoint_radius, ("termination", "waypoint_radius"), "positive", what="radius")
                  if t.waypoint_radius is not None else success_m)
    safety_m = ctx.distance(t.safety_radius, ("termination", "safety_radius"), what="radius")
    if t.time_limit is not None:
        limit_s = ctx.q(t.time_limit, ("termination", "time_limit"), "positive")
        steps = limit_s / dt_s
        if math.isfinite(steps) and steps > bounds.MAX_EPISODE_STEPS:
            ctx.fail(("termination", "time_limit"), f"time limit {limit_s:.6g} s is {steps:.6g} steps of "
                                                    f"{dt_s:.6g} s, above {bounds.MAX_EPISODE_STEPS} steps")
        max_steps = max(1, math.ceil(steps - 1e-9)) if math.isfinite(steps) and steps <= bounds.MAX_EPISODE_STEPS \
            else 1
    else:
        max_steps = t.max_steps if t.max_steps is not None else DEFAULT_MAX_STEPS
    acceptance = t.waypoint_acceptance or ("paper" if spec.format_version == 1 else "along-track")
    termination = c.Termination(success_m, waypoint_m, safety_m, t.wandering, int(max_steps), acceptance)

    env = spec.environment
    current = (0.0, 0.0)
    if env.current is not None:
        speed = ctx.q(env.current.speed, ("environment", "current", "speed"), "nonnegative",
                      bounds.MAX_CURRENT_MPS, "current", "m/s")
        towards = ctx.angle(env.current.towards, ("environment", "current", "towards"))
        current = (speed * math.cos(towards), speed * math.sin(towards))
    wind = waves = None
    if env.wind is not None:
        loc = ("environment", "wind")
        speed = ctx.q(env.wind.speed, loc + ("speed",), "nonnegative")
        if speed > MAX_WIND_MPS:
            ctx.fail(loc + ("speed",), f"mean wind {speed:.4g} m/s is above {MAX_WIND_MPS:g} m/s")
        wind = c.WindSpec(speed, float(geometry.ssa(ctx.angle(env.wind.from_, loc + ("from",)))), bool(env.wind.gusts),
                          _child_seed(wind_seq))
    if env.waves is not None:
        loc = ("environment", "waves")
        hs = ctx.q(env.waves.significant_height, loc + ("significant_height",), "nonnegative")
        lo, hi = PEAK_PERIOD_RANGE_S
        if env.waves.steepness is not None:
            tp = _period_of_steepness(ctx, hs, env.waves.steepness, loc + ("steepness",))
        else:
            tp = ctx.q(env.waves.peak_period, loc + ("peak_period",), "positive")
        if hs > MAX_HS_M:
            ctx.fail(loc + ("significant_height",), f"significant height {hs:.4g} m is above {MAX_HS_M:g} m")
        if not lo <= tp <= hi:
            where = "steepness" if env.waves.steepness is not None else "peak_period"
            ctx.fail(loc + (where,), f"peak period {tp:.4g} s is outside [{lo:g}, {hi:g}] s")
        elif 2.0 * math.pi * hs / (9.81 * tp * tp) > MAX_STEEPNESS * (1.0 + 1e-12):  # round-off of a steepness
            ctx.fail(loc + ("significant_height",),
                     f"sea state too steep: 2 pi Hs / (g Tp^2) = {2.0 * math.pi * hs / (9.81 * tp * tp):.3g} is above "
                     f"1/15 (Hs {hs:.3g} m needs a peak period of at least "
                     f"{math.sqrt(2.0 * math.pi * hs / (9.81 * MAX_STEEPNESS)):.3g} s)")
        waves = c.WavesSpec(hs, tp, float(geometry.ssa(ctx.angle(env.waves.from_, loc + ("from",)))),
                            _child_seed(waves_seq))
    boundary = None
    if env.boundary is not None:
        boundary = c.PolygonObstacle(_polygon(ctx, env.boundary, ("environment", "boundary")))
    land = tuple(c.PolygonObstacle(_polygon(ctx, item.polygon, ("environment", "land", i, "polygon")),
                                   getattr(item, "name", None) or "")
                 for i, item in enumerate(env.land))

    circles, polygons, circle_locs, polygon_locs = [], [], [], []
    for i, ob in enumerate(spec.obstacles):
        loc = ("obstacles", i)
        if ob.circle is not None:
            x, y = ctx.point(ob.circle.centre, loc + ("circle", "centre"))
            r = ctx.distance(ob.circle.radius, loc + ("circle", "radius"), "positive", what="radius")
            circles.append(c.CircleObstacle(x, y, r, ob.name or ""))
            circle_locs.append(loc)
        else:
            polygons.append(c.PolygonObstacle(_polygon(ctx, ob.polygon, loc + ("polygon",)), ob.name or ""))
            polygon_locs.append(loc)

    vessels, vessel_locs = [], []
    chosen = spec.generator.chosen() if spec.generator is not None else None
    if chosen is not None:
        key, params = chosen
        try:
            generated = _run_generator(key, params, ref, success_m, generator_rng)
        except generate.GeneratorError as exc:
            ctx.fail(("generator", key), str(exc))
        else:
            vessels.extend(generated.vessels)
            vessel_locs.extend([("generator", key)] * len(generated.vessels))
            circles[:0] = generated.circles
            circle_locs[:0] = [("generator", key)] * len(generated.circles)

    for i, v in enumerate(spec.vessels):
        loc = ("vessels", i)
        vessels.append(_vessel(ctx, v, loc, tracks.get(i), spec.format_version))
        vessel_locs.append(loc)

    rewards = c.Rewards(**{name: _reward(ctx, name, getattr(spec.rewards, name))
                           for name in type(spec.rewards).model_fields})
    s = spec.sensing
    sensing = c.Sensing(
        detection_range_m=(ctx.distance(s.detection_range, ("sensing", "detection_range"), "positive",
                                        what="detection range")
                           if s.detection_range is not None else math.inf),
        position_noise_m=ctx.distance(s.position_noise, ("sensing", "position_noise"),
                                      high=bounds.MAX_POSITION_NOISE_M, what="position noise"),
        velocity_noise_mps=ctx.q(s.velocity_noise, ("sensing", "velocity_noise"), "nonnegative",
                                 bounds.MAX_VELOCITY_NOISE_MPS, "velocity noise", "m/s"),
    )

    if not ctx.problems:
        _check_geometry(ctx, vessels, vessel_locs, circles, circle_locs, polygons, polygon_locs, land, boundary,
                        termination, spec)
    if ctx.problems:
        raise ScenarioError(problems=ctx.problems)

    return c.ScenarioInstance(
        id=scenario_id, family=family, description=spec.description, content_hash=content_hash,
        seed=seed, dt_s=dt_s, max_substep_nd=max_substep_s / ref_vessel.time_scale_s,
        reference_length_m=ref.length_m, reference_speed_mps=ref.speed_mps, current_mps=current,
        vessels=tuple(vessels), circles=tuple(circles), polygons=tuple(polygons), land=land, boundary=boundary,
        termination=termination, rewards=rewards, sensing=sensing, tags=tuple(spec.tags),
        reference_ship=reference_ship, wind=wind, waves=waves,
    )


_DIVISORS = ("cross_track_scale_L2", "distance_divisor_L")


def _reward(ctx: _Context, name: str, expr: Expr) -> float:
    loc = ("rewards", name)
    if name in _DIVISORS:  # divides a distance: a zero made a ZeroDivisionError at reset
        return ctx.q(expr, loc, "positive", bounds.MAX_REWARD, name, "", bounds.MIN_DIVISOR)
    if name == "course_gain":  # an exponent's gain: negative or huge overflows exp()
        return ctx.q(expr, loc, "nonnegative", bounds.MAX_COURSE_GAIN, name)
    return ctx.q(expr, loc, None, bounds.MAX_REWARD, name, "", -bounds.MAX_REWARD)


def _check_substeps(ctx: _Context, spec: ScenarioFile, dt_s: float, max_substep_nd: float) -> None:
    """Each ship is sub-stepped at most max_substep_nd of its *own* L/U: the shortest time scale among the ship types
    the file can use sets the most sub-steps per decision step."""
    if not (math.isfinite(dt_s) and math.isfinite(max_substep_nd) and max_substep_nd > 0):
        return
    types = {v.type for v in spec.vessels}
    chosen = spec.generator.chosen() if spec.generator is not None else None
    if chosen is not None:
        types |= {getattr(chosen[1], k, "kcs") for k in ("type", "obstacle_type", "target_type")}
    scale_s = min(CATALOGUE[name].time_scale_s for name in types) if types else ctx.ref.length_m / ctx.ref.speed_mps
    substeps = dt_s / (max_substep_nd * scale_s)
    if substeps > bounds.MAX_SUBSTEPS_PER_STEP:
        ctx.fail(("time", "max_substep"), f"a {dt_s:.6g} s step in sub-steps of at most {max_substep_nd:.3g} L/U is "
                                          f"{math.ceil(substeps - 1e-9)} sub-steps per step, above "
                                          f"{bounds.MAX_SUBSTEPS_PER_STEP}: raise max_substep or shorten the step")


def _speed(ctx: _Context, expr: Expr, loc, vessel_type: str, control: str) -> float:
    """A start speed: MMG ships up to MAX_SHIP_SPEED_U of their own design speed, kinematic ones up to
    MAX_KINEMATIC_SPEED_MPS."""
    if control in (c.CONTROL_AGENT, c.CONTROL_AUTOPILOT):
        design = CATALOGUE[vessel_type].design_speed_mps
        return ctx.q(expr, loc, "nonnegative", bounds.MAX_SHIP_SPEED_U * design,
                     f"speed (at most {bounds.MAX_SHIP_SPEED_U:g} x the {vessel_type} design speed)", "m/s")
    return ctx.q(expr, loc, "nonnegative", bounds.MAX_KINEMATIC_SPEED_MPS, "speed", "m/s")


def _child_seed(seq: np.random.SeedSequence) -> int:
    """A 63-bit integer seed from a spawned child (what the weather's own generators take)."""
    return int(seq.generate_state(1, np.uint64)[0] >> np.uint64(1))


def _polygon(ctx: _Context, points, loc) -> np.ndarray:
    vertices = np.array([ctx.point(p, loc + (k,)) for k, p in enumerate(points)], dtype=float).reshape(-1, 2)
    if np.all(np.isfinite(vertices)):
        from shapely.geometry import Polygon

        shape = Polygon(vertices)
        if not shape.is_valid or shape.area <= 0.0:
            from shapely.validation import explain_validity

            ctx.fail(loc, f"not a simple polygon ({explain_validity(shape)}); list the corners in order around it")
    return c._frozen_array(vertices, (2,))


def _avoid_model(avoid, spec_format: int) -> str:
    """The encounter behaviour a ship's ``avoid`` stands for: ``true`` is the planner of the file's format (format 1
    files keep the version-1 planner, bit for bit), ``false`` or absent holds course and speed."""
    if avoid is None or avoid is False:
        return "none"
    if avoid is True:
        return "sbmpc-v1" if spec_format == 1 else "sbmpc"
    return avoid.model


def _vessel(ctx: _Context, v, loc, track: RawTrack | None, spec_format: int) -> c.VesselSpec:
    if v.control == c.CONTROL_REPLAY:
        origin = None
        if v.track.origin is not None:
            origin = (ctx.angle(v.track.origin.lat, loc + ("track", "origin", "lat"), bounds.MAX_ORIGIN_LATITUDE_DEG,
                                "origin latitude"),
                      ctx.angle(v.track.origin.lon, loc + ("track", "origin", "lon"),
                                bounds.MAX_ORIGIN_LONGITUDE_DEG, "origin longitude"))
        start_s = ctx.q(v.track.start, loc + ("track", "start"), None, bounds.MAX_TRACK_START_S, "track start", "s",
                        -bounds.MAX_TRACK_START_S)
        if not math.isfinite(start_s):
            start_s = 0.0  # already reported
        if origin is not None and not all(map(math.isfinite, origin)):
            origin = (0.0, 0.0)  # already reported; keep going to find further problems
        x_m, y_m = to_local(track, origin)
        reach = bounds.MAX_TRACK_RANGE_M if track.kind == "latlon" else bounds.MAX_COORDINATE_M
        far = float(max(np.max(np.abs(x_m)), np.max(np.abs(y_m))))
        if not far <= reach:
            ctx.fail(loc + ("track",), f"the track reaches {far:.4g} m from the frame's origin, beyond "
                                       f"{reach:g} m" + (" (is the origin right?)" if track.kind == "latlon" else ""))
            x_m, y_m = np.zeros_like(x_m), np.zeros_like(y_m)
        t_s = track.t_s - start_s
        x, y, course, speed = pose_at(t_s, x_m, y_m, 0.0)
        radius = ctx.distance(v.radius, loc + ("radius",), what="radius") if v.radius is not None else None
        replay = c.ReplayTrack(c._frozen_array(t_s), c._frozen_array(x_m), c._frozen_array(y_m))
        return c.VesselSpec(name=v.name, type=v.type, control=v.control, x_m=x, y_m=y, psi_rad=course,
                            speed_mps=speed, route_m=c._frozen_array([], (2,)), radius_m=radius, replay=replay)
    x, y = ctx.point(v.position, loc + ("position",))
    psi = ctx.heading(v.heading, loc + ("heading",), x, y)
    speed = _speed(ctx, v.speed, loc + ("speed",), v.type, v.control)
    route = [ctx.point(p, loc + ("route", k)) for k, p in enumerate(v.route)]
    radius = ctx.distance(v.radius, loc + ("radius",), what="radius") if v.radius is not None else None
    return c.VesselSpec(name=v.name, type=v.type, control=v.control, x_m=x, y_m=y, psi_rad=psi, speed_mps=speed,
                        route_m=c._frozen_array(route, (2,)), avoid_model=_avoid_model(v.avoid, spec_format),
                        radius_m=radius)


def _angle_pair(r, ref: Reference, what: str) -> tuple[float, float]:
    """A generator's angle range (deg in YAML) in rad: low end first, both within half a turn either way."""
    low, high = r[0].resolve(ref, None), r[1].resolve(ref, None)
    if low > high:
        raise generate.GeneratorError(f"{what} [{r[0]}, {r[1]}] has its low end above its high end")
    if low < -math.pi or high > math.pi:
        raise generate.GeneratorError(f"{what} [{r[0]}, {r[1]}] must lie within -180 deg and 180 deg")
    return (low, high)


def _run_generator(key: str, params, ref: Reference, success_m: float, rng) -> generate.Generated:
    L, U = ref.length_m, ref.speed_mps
    D = bounds.MAX_DISTANCE_M

    def si(expr, high: float, what: str, unit: str):
        value = expr.resolve(ref, None)
        if not value <= high:
            raise generate.GeneratorError(f"{what} {expr} ({value:.6g} {unit}) is above the bound {high:.6g} {unit} "
                                          "(marinetraffic.scenario.bounds)")
        return value

    def pair(r, high: float = D, what: str = "distance", unit: str = "m"):
        low, high_end = si(r[0], high, what, unit), si(r[1], high, what, unit)
        if low > high_end:
            raise generate.GeneratorError(f"range [{r[0]}, {r[1]}] has its low end above its high end")
        return (low, high_end)

    def ship_speed(vessel_type: str) -> float:
        return bounds.MAX_SHIP_SPEED_U * CATALOGUE[vessel_type].design_speed_mps

    if key == "paper-static":
        p = generate.PaperStatic(
            length_m=L, name=params.name, type=params.type,
            speed_mps=si(params.speed, ship_speed(params.type), "speed", "m/s"),
            distance_m=pair(params.distance), on_line_probability=params.on_line_probability,
            line_fraction=pair(params.line_fraction, 1.0, "fraction", ""),
            circle_fraction=pair(params.circle_fraction, 1.0, "fraction", ""),
            obstacle_radius_m=pair(params.obstacle_radius), start_clearance_m=si(params.start_clearance, D,
                                                                                   "clearance", "m"),
            success_radius_m=success_m, free_water_probability=params.free_water_probability,
            free_water_distance_m=(pair(params.free_water_distance) if params.free_water_distance is not None
                                   else None))
        return generate.paper_static(rng, p)
    if key == "paper-dynamic":
        if params.count[0] > params.count[1]:
            raise generate.GeneratorError(f"count {params.count} has its low end above its high end")
        p = generate.PaperDynamic(
            length_m=L, name=params.name, type=params.type,
            speed_mps=si(params.speed, ship_speed(params.type), "speed", "m/s"),
            distance_m=pair(params.distance), count=tuple(params.count),
            obstacle_distance_m=pair(params.obstacle_distance),
            obstacle_speed_mps=pair(params.obstacle_speed, bounds.MAX_KINEMATIC_SPEED_MPS, "obstacle speed", "m/s"),
            obstacle_radius_m=pair(params.obstacle_radius), obstacle_type=params.obstacle_type,
            separation_m=si(params.separation, D, "separation", "m"))
        return generate.paper_dynamic(rng, p)
    if key == "encounter-dynamic":
        if params.count[0] > params.count[1]:
            raise generate.GeneratorError(f"count {params.count} has its low end above its high end")
        p = generate.EncounterDynamic(
            length_m=L, name=params.name, type=params.type,
            speed_mps=si(params.speed, ship_speed(params.type), "speed", "m/s"),
            distance_m=pair(params.distance), count=tuple(params.count),
            free_water_probability=params.free_water_probability,
            meeting_fraction=pair(params.meeting_fraction, 1.0, "fraction", ""),
            meeting_gap_m=si(params.meeting_gap, D, "meeting gap", "m"),
            turn_time_s=si(params.turn_time, bounds.MAX_TIME_S, "turn time", "s"),
            timing_spread=params.timing_spread,
            obstacle_speed_mps=pair(params.obstacle_speed, bounds.MAX_KINEMATIC_SPEED_MPS, "obstacle speed", "m/s"),
            obstacle_radius_m=pair(params.obstacle_radius), aim_offset_m=si(params.aim_offset, D, "aim offset", "m"),
            start_range_m=si(params.start_range, D, "start range", "m"),
            separation_m=si(params.separation, D, "separation", "m"), obstacle_type=params.obstacle_type)
        if p.speed_mps <= 0.0:
            raise generate.GeneratorError("speed must be positive (the meeting times divide by it)")
        return generate.encounter_dynamic(rng, p)
    if key == "colregs-encounter":
        p = generate.ColregsEncounter(
            length_m=L, name=params.name, type=params.type,
            speed_mps=si(params.speed, ship_speed(params.type), "speed", "m/s"),
            route_length_m=si(params.route_length, D, "route length", "m"), target_name=params.target_name,
            target_type=params.target_type, situations=tuple(params.situations),
            meeting_distance_m=pair(params.meeting_distance), aim_offset_m=si(params.aim_offset, D, "aim offset", "m"),
            run_on_m=si(params.run_on, D, "run on", "m"), target_avoid=tuple(params.target_avoid),
            target_avoid_weights=(tuple(float(w) for w in params.target_avoid_weights)
                                  if params.target_avoid_weights is not None else (1.0,) * len(params.target_avoid)),
            start_separation_m=si(params.start_separation, D, "start separation", "m"))
        if len(p.target_avoid_weights) != len(p.target_avoid):
            raise generate.GeneratorError(f"target_avoid_weights has {len(p.target_avoid_weights)} entries for "
                                          f"{len(p.target_avoid)} target_avoid models")
        if p.speed_mps <= 0.0:
            raise generate.GeneratorError("speed must be positive (the meeting times divide by it)")
        fastest = max(generate.SITUATION_GEOMETRY[s][1][1] for s in p.situations) * p.speed_mps
        if fastest > ship_speed(p.target_type):
            raise generate.GeneratorError(f"the fastest target ({fastest:.4g} m/s) is above {bounds.MAX_SHIP_SPEED_U:g}"
                                          f" x the {p.target_type} design speed; lower the own ship's speed")
        return generate.colregs_encounter(rng, p)
    if key == "static-legs":
        if params.legs[0] > params.legs[1]:
            raise generate.GeneratorError(f"legs {params.legs} has its low end above its high end")
        p = generate.StaticLegs(
            length_m=L, name=params.name, type=params.type,
            speed_mps=si(params.speed, ship_speed(params.type), "speed", "m/s"), legs=tuple(params.legs),
            leg_length_m=pair(params.leg_length),
            first_course_rad=_angle_pair(params.first_course, ref, "first_course"),
            turn_rad=_angle_pair(params.turn, ref, "turn"), obstacle_probability=params.obstacle_probability,
            leg_fraction=pair(params.leg_fraction, 1.0, "fraction", ""),
            lateral_offset_m=pair(params.lateral_offset), obstacle_radius_m=pair(params.obstacle_radius),
            clearance_m=si(params.clearance, D, "clearance", "m"), success_radius_m=success_m)
        if p.leg_length_m[0] <= 0.0:
            raise generate.GeneratorError("leg_length must be positive")
        return generate.static_legs(rng, p)
    p = generate.MultiCrossing(
        length_m=L, count=params.count, type=params.type, name_prefix=params.name_prefix,
        speed_mps=pair(params.speed, ship_speed(params.type), "speed", "m/s"),
        arrival_time_s=pair(params.arrival_time, bounds.MAX_TIME_S, "arrival time", "s"),
        timing_spread=params.timing_spread, course_jitter=params.course_jitter,
        aim_spread_m=si(params.aim_spread, D, "aim spread", "m"),
        min_separation_m=si(params.min_separation, D, "separation", "m"), agents=params.agents,
        target_avoid=tuple(params.target_avoid),
        target_avoid_weights=(tuple(float(w) for w in params.target_avoid_weights)
                              if params.target_avoid_weights is not None else (1.0,) * len(params.target_avoid)))
    return generate.multi_crossing(rng, p)


def vessel_shape(v: c.VesselSpec):
    """The start shape used for overlap checks: the hull outline, or the circle of the ship's radius."""
    from shapely.geometry import Point, Polygon

    if v.radius_m is not None:
        point = Point(v.x_m, v.y_m)
        return point.buffer(v.radius_m, quad_segs=32) if v.radius_m > 0 else point
    hull = CATALOGUE[v.type]
    return Polygon(geometry.hull_outline(hull.length_m, hull.beam_m, v.x_m, v.y_m, v.psi_rad))


def _shown_L(d_m: float, ref: Reference) -> str:
    return f"{d_m / ref.length_m:.3g} L"


def _check_geometry(ctx, vessels, vessel_locs, circles, circle_locs, polygons, polygon_locs, land, boundary,
                    termination, spec) -> None:
    from shapely.geometry import Point, Polygon

    ref = ctx.ref
    obstacle_shapes = ([(Point(o.x_m, o.y_m).buffer(o.radius_m, quad_segs=32), f"circle obstacle {loc_name}", loc)
                        for o, loc, loc_name in zip(circles, circle_locs,
                                                    [format_field(loc) for loc in circle_locs])]
                       + [(Polygon(p.vertices_m), f"polygon obstacle {format_field(loc)}", loc)
                          for p, loc in zip(polygons, polygon_locs)]
                       + [(Polygon(p.vertices_m), f"land environment.land[{i}]", ("environment", "land", i))
                          for i, p in enumerate(land)])
    area = Polygon(boundary.vertices_m) if boundary is not None else None

    # Broad phase (issue 15: a 10 000-ship file took 23 s with every pair tested): an STR tree over the obstacles
    # and one over the start shapes, so that only shapes whose bounding boxes meet are tested exactly.
    # Small scenes (the paper's: one ship, one obstacle, reset thousands of times in training) test directly: a
    # tree's build and query cost more than the few exact tests.
    obstacle_tree = _Index([shape for shape, _, _ in obstacle_shapes])

    # Routes: every leg longer than the radius that ends it, waypoints in open water.
    for v, loc in zip(vessels, vessel_locs):
        if v.control not in (c.CONTROL_AGENT, c.CONTROL_AUTOPILOT):
            continue
        previous, previous_name = (v.x_m, v.y_m), "the start"
        last = len(v.route_m) - 1
        for k, (wx, wy) in enumerate(v.route_m):
            wloc = loc + ("route", k) if loc[0] == "vessels" else loc
            radius, which = ((termination.success_radius_m, "success radius") if k == last
                             else (termination.waypoint_radius_m, "waypoint radius"))
            gap = math.hypot(wx - previous[0], wy - previous[1])
            if gap <= radius:
                ctx.fail(wloc, f"waypoint {k} of '{v.name}' is {_shown_L(gap, ref)} from {previous_name}, within "
                               f"the {which} ({_shown_L(radius, ref)})")
            point = Point(wx, wy)
            for j in obstacle_tree.query(point, predicate="within"):
                ctx.fail(wloc, f"waypoint {k} of '{v.name}' lies inside {obstacle_shapes[j][1]}")
            if area is not None and not area.contains(point):
                ctx.fail(wloc, f"waypoint {k} of '{v.name}' lies outside the boundary")
            previous, previous_name = (wx, wy), f"waypoint {k}"

    # Start positions: no ship touches another ship, an obstacle or land; all inside the boundary.
    shapes = [vessel_shape(v) for v in vessels]
    earlier: dict[int, list[int]] = {}
    for i, j in _Index(shapes).touching_pairs():
        earlier.setdefault(i, []).append(j)
    for i, (v, loc, shape) in enumerate(zip(vessels, vessel_locs, shapes)):
        ploc = loc + ("position",) if loc[0] == "vessels" and v.control != c.CONTROL_REPLAY else loc
        for j in sorted(earlier.get(i, ())):
            ctx.fail(ploc, f"the start of '{v.name}' overlaps the start of '{vessels[j].name}' "
                           f"({_shown_L(math.hypot(v.x_m - vessels[j].x_m, v.y_m - vessels[j].y_m), ref)} "
                           "apart, hull outlines or radii intersect)")
        for j in obstacle_tree.query(shape, predicate="intersects"):
            ctx.fail(ploc, f"the start of '{v.name}' overlaps {obstacle_shapes[j][1]}")
        if area is not None and not area.contains(shape):
            ctx.fail(ploc, f"the start of '{v.name}' is not inside the boundary")


def _period_of_steepness(ctx, hs: float, steepness_expr, loc) -> float:
    """The peak period of a sea of significant height ``hs`` and steepness s = 2 pi Hs / (g Tp^2): Tp =
    sqrt(2 pi Hs / (g s)), raised to the shortest period allowed (:data:`PEAK_PERIOD_RANGE_S`) for a low sea (which
    is then less steep than asked, never more)."""
    s = ctx.q(steepness_expr, loc, "nonnegative")
    if not 0.0 < s <= MAX_STEEPNESS:
        ctx.fail(loc, f"steepness {s:.4g} is outside (0, 1/15] (steeper seas break)")
        return PEAK_PERIOD_RANGE_S[0]
    if not hs > 0.0:
        return PEAK_PERIOD_RANGE_S[0]  # calm: no waves are built
    return max(math.sqrt(2.0 * math.pi * hs / (9.81 * s)), PEAK_PERIOD_RANGE_S[0])


class _Index:
    """Which of a list of shapes a shape meets: an STR tree (shapely) for many, direct tests for a few (the results
    are the same; the exact predicate decides either way)."""

    DIRECT = 24  # at most this many shapes: test each one

    def __init__(self, shapes):
        self.shapes = shapes
        self.tree = None
        if len(shapes) > self.DIRECT:
            from shapely import STRtree

            self.tree = STRtree(shapes)

    def query(self, shape, predicate: str) -> list[int]:
        """Indices k (ascending) with ``predicate(shape, shapes[k])``: "intersects" or "within"."""
        if self.tree is not None:
            return sorted(self.tree.query(shape, predicate=predicate).tolist())
        if predicate == "within":
            return [k for k, other in enumerate(self.shapes) if other.contains(shape)]
        return [k for k, other in enumerate(self.shapes) if shape.intersects(other)]

    def touching_pairs(self) -> list[tuple[int, int]]:
        """Every pair (i, j), j < i, of shapes that intersect, in order of i then j."""
        if self.tree is None:
            return [(i, j) for i in range(len(self.shapes)) for j in range(i)
                    if self.shapes[i].intersects(self.shapes[j])]
        pairs = self.tree.query(self.shapes, predicate="intersects")  # (2, k): shapes [0][m] and [1][m] touch
        return sorted((i, j) for i, j in zip(pairs[0].tolist(), pairs[1].tolist()) if j < i)
