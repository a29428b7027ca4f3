"""Salted variants of a compiled scenario: the held-out suite's way of asking a fixed scenario a question the
public suite has not already answered.

A fixed scenario (an Imazu case, a COLREG encounter, a paper figure) is the same episode on every seed, so on a
held-out split it would add nothing a policy tuned to the public suite has not seen.  A *variant* is the same
encounter moved in ways that leave its character alone:

* **a rotation of the whole scene** about the centroid of the ships' starts, by an angle drawn uniformly from
  [0, 360) deg: every ship's start position, heading, route and replayed track, every static circle and polygon,
  land, the area boundary, the current vector and the directions the wind and the waves come from.  Nothing a ship
  can sense depends on where north is, so a policy that reads only relative quantities meets the same episode
  rotated (tests: a rotated episode equals the original rotated, in calm water and in current and wind);
* **speed and start perturbations**, drawn before the rotation.  Each moving ship's initial speed (which an MMG
  ship's propeller then holds) is multiplied by a factor k drawn uniformly from [1 - :data:`SPEED_FACTOR_SPAN`,
  1 + :data:`SPEED_FACTOR_SPAN`] (+-5 %).  A ship with a risk of collision at t = 0 has its start moved along its
  heading by (1 - k) v T*, T* the earliest time to CPA of the scene's risky pairs, so that sailing straight it is
  where it was at T* (an Imazu case still meets at its point: the encounter's geometry is kept, only the approach
  differs, by at most 5 % of the distance run to it).  A ship in no risky pair (an agent among static obstacles)
  has its start moved by an offset drawn uniformly from a disc of radius :data:`START_OFFSET_L` (0.5 reference
  ship lengths) instead.  Routes stay where they are (the task is unchanged); replayed ships keep their recorded
  track and timing.

No mirroring: a reflection turns a starboard crossing into a port one and so swaps give-way and stand-on.  A draw
is kept only if the starts stay valid (no start overlaps another ship, an obstacle or land; inside the boundary; each
first waypoint beyond its switching radius) and the COLREG situation of every ordered pair of ships at t = 0, with
its risk-of-collision gate, is the one of the original scene (:func:`situations`); otherwise it is redrawn, up to
:data:`MAX_DRAWS` times, and then the rotation alone is used (a rigid motion keeps the starts valid; its angle is
redrawn while round-off on a sector edge changes a situation).

Determinism: everything is drawn from ``numpy.random.default_rng([VARIANT_STREAM, key])`` (PCG64), so the same
key gives the same variant in any process.  The held-out suite's key is the episode's salted seed,
``sha256(salt | suite | scenario | index)`` (:func:`marinetraffic.evaluation.suites.heldout_seed`), so a variant
follows from (salt, suite, scenario, index) and from nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .. import geometry
from . import compiled as c

VARIANT_STREAM = 0x7661726961  # "varia": keeps this stream apart from any other use of the same integer key
START_OFFSET_L = 0.5
"""Largest start displacement, in reference ship lengths."""
SPEED_FACTOR_SPAN = 0.05
"""Initial speeds are multiplied by a factor in [1 - span, 1 + span]."""
MAX_DRAWS = 64


@dataclass(frozen=True)
class Variant:
    """What was drawn: the rotation (angle clockwise, as headings turn, about ``pivot_m``), the start offsets
    (metres, per ship, in the original frame), the speed factors (per ship), the ships with a risk of collision at
    t = 0 and the encounter time T* their starts keep; ``perturbed`` is False when only the rotation could be
    used."""

    key: int
    angle_rad: float
    pivot_m: tuple[float, float]
    offsets_m: tuple[tuple[float, float], ...]
    speed_factors: tuple[float, ...]
    perturbed: bool
    risky: frozenset = frozenset()
    encounter_time_s: float = 0.0


# ---- the transformations (pure) -----------------------------------------------------------------------------------

def _rotator(angle_rad: float, pivot_m):
    cos, sin = math.cos(angle_rad), math.sin(angle_rad)
    px, py = float(pivot_m[0]), float(pivot_m[1])

    def points(xy) -> np.ndarray:
        a = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        dx, dy = a[:, 0] - px, a[:, 1] - py
        # x north, y east, angles clockwise from north: a bearing atan2(y, x) grows by the angle
        out = np.stack([px + dx * cos - dy * sin, py + dx * sin + dy * cos], axis=1)
        return c._frozen_array(out, (2,))

    def point(x: float, y: float) -> tuple[float, float]:
        dx, dy = x - px, y - py
        return px + dx * cos - dy * sin, py + dx * sin + dy * cos

    def vector(vx: float, vy: float) -> tuple[float, float]:
        return vx * cos - vy * sin, vx * sin + vy * cos

    return points, point, vector


def rotate(instance: c.ScenarioInstance, angle_rad: float, pivot_m=(0.0, 0.0)) -> c.ScenarioInstance:
    """The whole scene turned clockwise by ``angle_rad`` about ``pivot_m``: everything with a position or a
    direction (module docstring).  Times, speeds, sizes and seeds are unchanged."""
    points, point, vector = _rotator(angle_rad, pivot_m)

    def heading(psi: float) -> float:
        return float(geometry.ssa(psi + angle_rad))

    vessels = []
    for v in instance.vessels:
        x, y = point(v.x_m, v.y_m)
        track = v.replay
        if track is not None:
            xy = points(np.stack([track.x_m, track.y_m], axis=1))
            track = c.ReplayTrack(track.t_s, c._frozen_array(xy[:, 0]), c._frozen_array(xy[:, 1]))
        vessels.append(replace(v, x_m=x, y_m=y, psi_rad=heading(v.psi_rad), route_m=points(v.route_m),
                               replay=track))
    circles = tuple(replace(o, x_m=point(o.x_m, o.y_m)[0], y_m=point(o.x_m, o.y_m)[1]) for o in instance.circles)
    polygons = tuple(replace(p, vertices_m=points(p.vertices_m)) for p in instance.polygons)
    land = tuple(replace(p, vertices_m=points(p.vertices_m)) for p in instance.land)
    boundary = (None if instance.boundary is None
                else replace(instance.boundary, vertices_m=points(instance.boundary.vertices_m)))
    wind = None if instance.wind is None else replace(instance.wind, from_rad=heading(instance.wind.from_rad))
    waves = None if instance.waves is None else replace(instance.waves, from_rad=heading(instance.waves.from_rad))
    return replace(instance, vessels=tuple(vessels), circles=circles, polygons=polygons, land=land,
                   boundary=boundary, current_mps=vector(*instance.current_mps), wind=wind, waves=waves)


def perturb(instance: c.ScenarioInstance, offsets_m, speed_factors) -> c.ScenarioInstance:
    """Each ship's start moved by its offset (a replayed ship's whole track with it) and its initial speed scaled by
    its factor (replayed ships excepted: their speed is the record's)."""
    vessels = []
    for v, (dx, dy), k in zip(instance.vessels, offsets_m, speed_factors, strict=True):
        track = v.replay
        if track is not None:
            track = c.ReplayTrack(track.t_s, c._frozen_array(track.x_m + dx), c._frozen_array(track.y_m + dy))
            vessels.append(replace(v, x_m=v.x_m + dx, y_m=v.y_m + dy, replay=track))
        else:
            vessels.append(replace(v, x_m=v.x_m + dx, y_m=v.y_m + dy, speed_mps=v.speed_mps * k))
    return replace(instance, vessels=tuple(vessels))


# ---- what must not change -----------------------------------------------------------------------------------------

def situations(instance: c.ScenarioInstance) -> dict[tuple[str, str], tuple[int, bool]]:
    """The COLREG situation of every ordered pair of ships at t = 0 (own ship, target) -> (situation code, risk
    gate), from the package's classifier with each own ship's length and design speed as units."""
    return {pair: (code, risk) for pair, (code, risk, _) in _classified(instance).items()}


def _classified(instance: c.ScenarioInstance) -> dict[tuple[str, str], tuple[int, bool, float]]:
    """(situation code, risk gate, time to CPA in s) of every ordered pair of ships at t = 0."""
    from ..gnc import colregs
    from ..sim.vessels import CATALOGUE

    ships = instance.vessels
    if len(ships) < 2:
        return {}
    pos = np.array([(v.x_m, v.y_m) for v in ships], dtype=np.float64)
    psi = np.array([v.psi_rad for v in ships], dtype=np.float64)
    vel = np.stack([np.array([v.speed_mps for v in ships]) * np.cos(psi),
                    np.array([v.speed_mps for v in ships]) * np.sin(psi)], axis=1)
    out = {}
    for i, own in enumerate(ships):
        hull = CATALOGUE[own.type]
        others = [j for j in range(len(ships)) if j != i]
        found = colregs.classify_many(pos[i], vel[i], psi[i], pos[others], vel[others], psi[others],
                                      length_m=hull.length_m, speed_mps=hull.design_speed_mps)
        for k, j in enumerate(others):
            out[(own.name, ships[j].name)] = (int(found.code[k]), bool(found.risk[k]), float(found.tcpa_s[k]))
    return out


def starts_valid(instance: c.ScenarioInstance) -> bool:
    """The start checks of the compiler, on numbers: no start overlaps another ship, a static body or land; every
    start inside the boundary; every ship's first waypoint beyond the radius that ends its first leg."""
    from shapely.geometry import Point, Polygon

    from .compile import vessel_shape

    term = instance.termination
    shapes = [vessel_shape(v) for v in instance.vessels]
    bodies = ([Point(o.x_m, o.y_m).buffer(o.radius_m, quad_segs=32) for o in instance.circles]
              + [Polygon(p.vertices_m) for p in instance.polygons] + [Polygon(p.vertices_m) for p in instance.land])
    area = Polygon(instance.boundary.vertices_m) if instance.boundary is not None else None
    for i, (v, shape) in enumerate(zip(instance.vessels, shapes)):
        if any(shape.intersects(shapes[j]) for j in range(i)) or any(shape.intersects(b) for b in bodies):
            return False
        if area is not None and not area.contains(shape):
            return False
        if v.control in (c.CONTROL_AGENT, c.CONTROL_AUTOPILOT) and len(v.route_m):
            radius = term.success_radius_m if len(v.route_m) == 1 else term.waypoint_radius_m
            if math.hypot(v.route_m[0][0] - v.x_m, v.route_m[0][1] - v.y_m) <= radius:
                return False
    return True


# ---- drawing a variant --------------------------------------------------------------------------------------------

def _pivot(instance: c.ScenarioInstance) -> tuple[float, float]:
    xy = np.array([(v.x_m, v.y_m) for v in instance.vessels], dtype=np.float64)
    return float(xy[:, 0].mean()), float(xy[:, 1].mean())


def draw(instance: c.ScenarioInstance, key: int) -> tuple[c.ScenarioInstance, Variant]:
    """The variant of ``instance`` for ``key`` (a non-negative integer) and what was drawn (module docstring)."""
    if isinstance(key, bool) or not isinstance(key, (int, np.integer)) or key < 0:
        raise ValueError(f"a variant key is a non-negative integer, got {key!r}")
    rng = np.random.default_rng([VARIANT_STREAM, int(key)])
    pivot = _pivot(instance)
    classified = _classified(instance)
    reference = {pair: (code, risk) for pair, (code, risk, _) in classified.items()}
    risky = {name for pair, (_, risk, _) in classified.items() if risk for name in pair}
    t_star = min((tcpa for _, risk, tcpa in classified.values() if risk), default=0.0)
    ships = instance.vessels
    n = len(ships)
    radius_m = START_OFFSET_L * instance.reference_length_m
    for _ in range(MAX_DRAWS):
        angle = float(rng.uniform(0.0, 2.0 * math.pi))
        r = radius_m * np.sqrt(rng.uniform(0.0, 1.0, n))  # uniform over the disc
        bearing = rng.uniform(0.0, 2.0 * math.pi, n)
        drawn_k = rng.uniform(1.0 - SPEED_FACTOR_SPAN, 1.0 + SPEED_FACTOR_SPAN, n)
        offsets, factors = [], []
        for i, v in enumerate(ships):
            k = 1.0 if v.replay is not None or v.speed_mps == 0.0 else float(drawn_k[i])
            if v.name in risky:
                if v.replay is not None:
                    offsets.append((0.0, 0.0))  # its recorded track meets the others as recorded
                else:  # along the heading: at T*, sailing straight, where it was
                    back = (1.0 - k) * v.speed_mps * t_star
                    offsets.append((back * math.cos(v.psi_rad), back * math.sin(v.psi_rad)))
            else:
                offsets.append((float(r[i] * math.cos(bearing[i])), float(r[i] * math.sin(bearing[i]))))
            factors.append(k)
        offsets, factors = tuple(offsets), tuple(factors)
        moved = perturb(instance, offsets, factors)
        if not starts_valid(moved) or situations(moved) != reference:
            continue
        turned = rotate(moved, angle, pivot)
        if situations(turned) == reference:
            return turned, Variant(int(key), angle, pivot, offsets, factors, True, frozenset(risky), t_star)
    still = ((0.0, 0.0),) * n
    for _ in range(MAX_DRAWS):
        angle = float(rng.uniform(0.0, 2.0 * math.pi))
        turned = rotate(instance, angle, pivot)
        if situations(turned) == reference:
            return turned, Variant(int(key), angle, pivot, still, (1.0,) * n, False, frozenset(risky), t_star)
    raise ValueError(f"scenario {instance.id}: no rotation of the scene keeps its COLREG situations "
                     f"({MAX_DRAWS} angles tried)")


class VariantScenario:
    """A loaded scenario seen through one variant: ``sample(seed)`` is the base scenario's instance for ``seed``,
    rotated and perturbed by the variant of ``key``.  Anything the env takes as a scenario (``sample``, ``id``,
    ``eval_seeds``) it has."""

    def __init__(self, base, key: int):
        self.base = base
        self.key = int(key)
        self.id = base.id
        self.family = base.family
        self.content_hash = base.content_hash
        self.eval_seeds = ()
        self.is_random = base.is_random
        self.agents = base.agents
        self._cache: dict = {}

    def sample(self, seed: int | None = None) -> c.ScenarioInstance:
        instance = self.base.sample(seed)
        if instance.seed not in self._cache:
            self._cache = {instance.seed: draw(instance, self.key)[0]}  # one seed at a time: fixed scenarios
        return self._cache[instance.seed]
