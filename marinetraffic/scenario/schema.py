"""The closed schema of a scenario file (pydantic, ``extra="forbid"``), format version 1.

Values keep their units here (:class:`~marinetraffic.scenario.quantities.Expr`); :mod:`.compile` turns a validated
file into SI numbers once the reference ship is known.  Defaults are the seed paper's values (Alam, Ramkumar Sudha
& Somayajula, "AI on the Water", Sections 3.3-3.4): decision interval 0.3 L/U, 160 steps, success radius 0.5 L,
rewards of eq. (9) and Section 3.4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, ValidationInfo, field_validator, model_validator

from ..sim.vessels import CATALOGUE
from .quantities import Expr, Fixed, QuantityError, parse_quantity, parse_range

FORMAT_VERSION = 2
"""The newest scenario format.  Format 1 files keep their old meaning exactly (the paper's waypoint rule, and
``avoid: true`` as the version-1 SB-MPC planner); format 2 changes only defaults (along-track waypoint acceptance,
``avoid: true`` as SB-MPC v2), so no existing file changes behaviour silently."""
SUPPORTED_FORMATS = (1, 2)
AVOID_MODELS = ("sbmpc", "sbmpc-v1", "none", "port-turn")
WAYPOINT_ACCEPTANCE = ("paper", "along-track")


def _default_unit(info: ValidationInfo, dimension: str) -> str | None:
    context = info.context or {}
    return (context.get("units") or {}).get(dimension)


def _quantity(dimension: str, sign: str | None = None):
    def validate(value, info: ValidationInfo) -> Expr:
        try:
            return parse_quantity(value, dimension, _default_unit(info, dimension), sign=sign)
        except QuantityError as exc:
            raise ValueError(str(exc)) from None

    return Annotated[Expr, PlainValidator(validate)]


def _range(dimension: str, sign: str | None = None):
    def validate(value, info: ValidationInfo):
        try:
            return parse_range(value, dimension, _default_unit(info, dimension), sign=sign)
        except QuantityError as exc:
            raise ValueError(str(exc)) from None

    return Annotated[tuple, PlainValidator(validate)]


Length = _quantity("length")
PositiveLength = _quantity("length", "positive")
NonNegativeLength = _quantity("length", "nonnegative")
Speed = _quantity("speed", "nonnegative")
Angle = _quantity("angle")
PositiveTime = _quantity("time", "positive")
NonNegativeTime = _quantity("time", "nonnegative")
Time = _quantity("time")
Number = _quantity("number")
Probability = _quantity("number", "nonnegative")
LengthRange = _range("length", "nonnegative")
SpeedRange = _range("speed", "nonnegative")
TimeRange = _range("time", "positive")
NumberRange = _range("number", "nonnegative")
AngleRange = _range("angle")
NonNegativeAngleRange = _range("angle", "nonnegative")


@dataclass(frozen=True)
class PointExpr:
    """A position: ``[x, y]`` (x north, y east) or ``{range: r, bearing: b}`` about the origin."""

    kind: str  # "xy" or "polar"
    a: Expr
    b: Expr

    @property
    def is_random(self) -> bool:
        return self.a.is_random or self.b.is_random


def _parse_point(value, info: ValidationInfo) -> PointExpr:
    length_unit = _default_unit(info, "length")
    try:
        if isinstance(value, list):
            if len(value) != 2:
                raise QuantityError(f"expected a position [x north, y east], e.g. [10 L, 0 L], got a list of "
                                    f"{len(value)}")
            return PointExpr("xy", parse_quantity(value[0], "length", length_unit),
                             parse_quantity(value[1], "length", length_unit))
        if isinstance(value, dict):
            if set(value) != {"range", "bearing"}:
                raise QuantityError(f"expected a position [x, y] or {{range: .., bearing: ..}}, got keys "
                                    f"{sorted(map(str, value))}")
            return PointExpr("polar", parse_quantity(value["range"], "length", length_unit, sign="nonnegative"),
                             parse_quantity(value["bearing"], "angle", _default_unit(info, "angle")))
    except QuantityError as exc:
        raise ValueError(str(exc)) from None
    raise ValueError(f"expected a position [x north, y east] (e.g. [10 L, 0 L]) or {{range: .., bearing: ..}}, "
                     f"got {value!r:.60}")


Point = Annotated[PointExpr, PlainValidator(_parse_point)]


@dataclass(frozen=True)
class HeadingExpr:
    """A heading: an angle clockwise from north, or ``{towards: point}``."""

    angle: Expr | None = None
    towards: PointExpr | None = None

    @property
    def is_random(self) -> bool:
        return self.angle.is_random if self.angle is not None else self.towards.is_random


def _parse_heading(value, info: ValidationInfo) -> HeadingExpr:
    if isinstance(value, dict) and "towards" in value:
        if set(value) != {"towards"}:
            raise ValueError(f"expected {{towards: [x, y]}}, got keys {sorted(map(str, value))}")
        return HeadingExpr(towards=_parse_point(value["towards"], info))
    try:
        return HeadingExpr(angle=parse_quantity(value, "angle", _default_unit(info, "angle")))
    except QuantityError as exc:
        raise ValueError(f"{exc} (or {{towards: [x, y]}})") from None


Heading = Annotated[HeadingExpr, PlainValidator(_parse_heading)]

Name = Annotated[str, Field(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")]


class Closed(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=True, strict=False)


def _check_unit(dimension: str, unit: str | None) -> str | None:
    from .quantities import UNITS, units_for

    if unit is not None and (unit not in UNITS or UNITS[unit][0] != dimension):
        raise ValueError(f"unknown {dimension} unit '{unit}'; use one of {', '.join(units_for(dimension))}")
    return unit


class UnitsSpec(Closed):
    """File-level default units for bare numbers."""

    length: str | None = None
    speed: str | None = None
    angle: str | None = None
    time: str | None = None

    @field_validator("length", "speed", "angle", "time")
    @classmethod
    def _known(cls, unit, info):
        return _check_unit(info.field_name, unit)


class TimeSpec(Closed):
    step: PositiveTime = Fixed(0.3, "L/U", "time")  # the paper's decision interval
    max_substep: PositiveTime = Fixed(0.1, "L/U", "time")


class CurrentSpec(Closed):
    speed: Speed
    towards: Angle  # the direction the current sets towards, clockwise from north


class WindSpec(Closed):
    speed: Speed  # mean wind at 10 m
    from_: Angle = Field(alias="from")  # the direction the wind comes FROM, clockwise from north
    gusts: bool = False  # NPD gust spectrum, seeded from the episode seed


class WavesSpec(Closed):
    significant_height: NonNegativeLength
    # Exactly one of the two (checked by the loader): the peak period, or the sea-state steepness 2 pi Hs / (g Tp^2)
    # that sets it, so that a drawn Hs always comes with a period it can have (training distributions).
    peak_period: PositiveTime | None = None
    steepness: Probability | None = None
    from_: Angle = Field(alias="from")  # the direction the waves come FROM, clockwise from north


class LandSpec(Closed):
    name: Name | None = None
    polygon: list[Point] = Field(min_length=3)


class EnvironmentSpec(Closed):
    boundary: list[Point] | None = Field(default=None, min_length=3)
    land: list[LandSpec] = []
    current: CurrentSpec | None = None
    wind: WindSpec | None = None
    waves: WavesSpec | None = None


class CircleSpec(Closed):
    centre: Point
    radius: PositiveLength


class ObstacleSpec(Closed):
    """A static obstacle: exactly one of ``circle`` or ``polygon``."""

    name: Name | None = None
    circle: CircleSpec | None = None
    polygon: list[Point] | None = Field(default=None, min_length=3)


class OriginSpec(Closed):
    lat: Angle
    lon: Angle


class TrackSpec(Closed):
    file: str = Field(min_length=1)  # a CSV file, relative to the scenario file
    origin: OriginSpec | None = None  # required for lat/lon tracks: the local frame's origin
    start: Time = Fixed(0.0, "s", "time")  # track time (after its first row) at which the episode starts


class AvoidSpec(Closed):
    """How a scripted (autopilot) ship behaves in an encounter: ``sbmpc`` follows the rules (what ``avoid: true``
    means in format 2), ``sbmpc-v1`` is the version-1 planner (``avoid: true`` in format 1), ``none`` holds course
    and speed (tests an agent's Rule 17 duties; as ``avoid: false``), ``port-turn`` is a documented non-compliant
    ship that turns to port."""

    model: Literal["sbmpc", "sbmpc-v1", "none", "port-turn"]


class VesselModel(Closed):
    name: Name
    type: str = "kcs"
    control: Literal["agent", "autopilot", "constant", "replay"]
    position: Point | None = None
    heading: Heading | None = None
    speed: Speed | None = None
    route: list[Point] = []
    avoid: bool | AvoidSpec | None = None
    radius: NonNegativeLength | None = None
    track: TrackSpec | None = None

    @field_validator("type")
    @classmethod
    def _catalogue(cls, name):
        return _check_type(name)


def _check_type(name: str) -> str:
    if name not in CATALOGUE:
        import difflib

        close = difflib.get_close_matches(name, list(CATALOGUE), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ValueError(f"unknown vessel type '{name}'{hint}; known types: {', '.join(sorted(CATALOGUE))}")
    return name


class TerminationSpec(Closed):
    success_radius: PositiveLength = Fixed(0.5, "L", "length")  # paper: 0.5 L of the destination
    waypoint_radius: PositiveLength | None = None  # default: the success radius
    safety_radius: NonNegativeLength = Fixed(0.0, "m", "length")  # 0: collision is hull contact
    wandering: bool = True  # the paper's eq. (11)
    # agents' leg switching and wandering: default "paper" in format 1, "along-track" in format 2
    waypoint_acceptance: Literal["paper", "along-track"] | None = None
    # strict: `max_steps: true` was a 1-step episode, 2.5 was 2
    max_steps: Annotated[int, Field(strict=True, ge=1, le=1_000_000)] | None = None
    time_limit: PositiveTime | None = None  # alternative to max_steps: ceil(time_limit / step)


class RewardsSpec(Closed):
    """Every constant of :class:`marinetraffic.scenario.compiled.Rewards`; defaults are the paper's."""

    cross_track_scale_L2: Number = Fixed(12.5, None, "number")
    course_gain: Number = Fixed(10.0, None, "number")
    course_amplitude: Number = Fixed(1.3, None, "number")
    course_offset: Number = Fixed(0.3, None, "number")
    distance_divisor_L: Number = Fixed(4.0, None, "number")
    goal: Number = Fixed(20.0, None, "number")
    collision_static: Number = Fixed(-100.0, None, "number")
    collision_moving: Number = Fixed(-200.0, None, "number")
    wandering: Number = Fixed(0.0, None, "number")


class SensingSpec(Closed):
    detection_range: PositiveLength | None = None  # None: unlimited
    position_noise: NonNegativeLength = Fixed(0.0, "m", "length")
    velocity_noise: Speed = Fixed(0.0, "mps", "speed")


# Generators (see generate.py for what each parameter means and why the defaults).

class _ShipParams(Closed):
    name: Name = "own"
    type: str = "kcs"
    speed: Speed = Fixed(1.0, "U", "speed")

    @field_validator("type")
    @classmethod
    def _catalogue(cls, name):
        return _check_type(name)


class PaperStaticParams(_ShipParams):
    distance: LengthRange = (Fixed(8.0, "L", "length"), Fixed(18.0, "L", "length"))
    on_line_probability: Annotated[float, Field(strict=True, ge=0.0, le=1.0)] = 0.6
    line_fraction: NumberRange = (Fixed(0.25, None, "number"), Fixed(0.75, None, "number"))
    circle_fraction: NumberRange = (Fixed(0.25, None, "number"), Fixed(0.75, None, "number"))
    obstacle_radius: LengthRange = (Fixed(0.25, "L", "length"), Fixed(1.0, "L", "length"))
    start_clearance: NonNegativeLength = Fixed(1.0, "L", "length")
    free_water_probability: Annotated[float, Field(strict=True, ge=0.0, le=1.0)] = 0.0  # ours; 0: the paper
    free_water_distance: LengthRange | None = None  # None: distance


class StaticLegsParams(_ShipParams):
    legs: Annotated[list[Annotated[int, Field(strict=True, ge=1, le=12)]], Field(min_length=2, max_length=2)] = [2, 4]
    leg_length: LengthRange = (Fixed(8.0, "L", "length"), Fixed(16.0, "L", "length"))
    first_course: AngleRange = (Fixed(-45.0, "deg", "angle"), Fixed(45.0, "deg", "angle"))
    turn: NonNegativeAngleRange = (Fixed(45.0, "deg", "angle"), Fixed(120.0, "deg", "angle"))
    obstacle_probability: Annotated[float, Field(strict=True, ge=0.0, le=1.0)] = 0.8
    leg_fraction: NumberRange = (Fixed(0.3, None, "number"), Fixed(0.6, None, "number"))
    lateral_offset: LengthRange = (Fixed(0.0, "L", "length"), Fixed(1.0, "L", "length"))
    obstacle_radius: LengthRange = (Fixed(0.25, "L", "length"), Fixed(1.0, "L", "length"))
    clearance: NonNegativeLength = Fixed(1.0, "L", "length")


class PaperDynamicParams(_ShipParams):
    distance: LengthRange = (Fixed(8.0, "L", "length"), Fixed(18.0, "L", "length"))
    count: Annotated[list[Annotated[int, Field(strict=True, ge=0, le=32)]], Field(min_length=2, max_length=2)] = [1, 4]
    obstacle_distance: LengthRange = (Fixed(5.0, "L", "length"), Fixed(20.0, "L", "length"))
    obstacle_speed: SpeedRange = (Fixed(0.0, "U", "speed"), Fixed(1.67, "U", "speed"))
    obstacle_radius: LengthRange = (Fixed(0.0, "L", "length"), Fixed(1.0, "L", "length"))
    obstacle_type: str = "kcs"
    separation: NonNegativeLength = Fixed(0.5, "L", "length")

    @field_validator("obstacle_type")
    @classmethod
    def _obstacle_catalogue(cls, name):
        return _check_type(name)


class EncounterDynamicParams(_ShipParams):
    distance: LengthRange = (Fixed(8.0, "L", "length"), Fixed(18.0, "L", "length"))
    count: Annotated[list[Annotated[int, Field(strict=True, ge=1, le=8)]], Field(min_length=2, max_length=2)] = [1, 3]
    free_water_probability: Annotated[float, Field(strict=True, ge=0.0, le=1.0)] = 0.15
    meeting_fraction: NumberRange = (Fixed(0.3, None, "number"), Fixed(0.8, None, "number"))
    meeting_gap: NonNegativeLength = Fixed(3.0, "L", "length")
    turn_time: NonNegativeTime = Fixed(1.0, "L/U", "time")  # per radian of the initial turn onto the route
    timing_spread: Annotated[float, Field(strict=True, ge=0.0, le=0.5)] = 0.1
    obstacle_speed: SpeedRange = (Fixed(0.2, "U", "speed"), Fixed(1.67, "U", "speed"))
    obstacle_radius: LengthRange = (Fixed(0.0, "L", "length"), Fixed(1.0, "L", "length"))
    aim_offset: NonNegativeLength = Fixed(0.5, "L", "length")
    start_range: NonNegativeLength = Fixed(3.0, "L", "length")
    separation: NonNegativeLength = Fixed(0.5, "L", "length")
    obstacle_type: str = "kcs"

    @field_validator("obstacle_type")
    @classmethod
    def _obstacle_catalogue(cls, name):
        return _check_type(name)


Situation = Literal["head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken"]
AvoidModel = Literal["sbmpc", "sbmpc-v1", "none", "port-turn"]


class ColregsEncounterParams(_ShipParams):
    type: str = "kcs-mmg-standard"
    route_length: PositiveLength = Fixed(30.0, "L", "length")
    target_name: Name = "target"
    target_type: str = "kcs-mmg-standard"
    situations: Annotated[list[Situation], Field(min_length=1, max_length=5)] = [
        "head-on", "crossing-give-way", "crossing-stand-on", "overtaking", "being-overtaken"]
    meeting_distance: LengthRange = (Fixed(10.0, "L", "length"), Fixed(18.0, "L", "length"))
    aim_offset: NonNegativeLength = Fixed(0.5, "L", "length")
    run_on: NonNegativeLength = Fixed(15.0, "L", "length")
    start_separation: NonNegativeLength = Fixed(3.0, "L", "length")
    target_avoid: Annotated[list[AvoidModel], Field(min_length=1, max_length=4)] = ["none"]
    target_avoid_weights: Annotated[list[Annotated[float, Field(strict=False, gt=0.0, le=1e6)]],
                                    Field(min_length=1, max_length=4)] | None = None  # None: equal

    @field_validator("target_type")
    @classmethod
    def _target_catalogue(cls, name):
        return _check_type(name)

    @field_validator("situations", "target_avoid")
    @classmethod
    def _distinct(cls, names):
        if len(set(names)) != len(names):
            raise ValueError("list each name once")
        return names


class MultiCrossingParams(Closed):
    count: Annotated[int, Field(strict=True, ge=2, le=12)] = 4
    type: str = "kcs"
    name_prefix: Name = "ship"
    speed: SpeedRange = (Fixed(0.7, "U", "speed"), Fixed(1.0, "U", "speed"))
    arrival_time: TimeRange = (Fixed(12.0, "L/U", "time"), Fixed(20.0, "L/U", "time"))
    timing_spread: Annotated[float, Field(strict=True, ge=0.0, le=0.5)] = 0.15
    course_jitter: Annotated[float, Field(strict=True, ge=0.0, le=0.5)] = 0.25
    aim_spread: NonNegativeLength = Fixed(2.0, "L", "length")
    min_separation: NonNegativeLength = Fixed(3.0, "L", "length")
    agents: Annotated[int, Field(strict=True, ge=1, le=12)] | None = None  # None: every ship is an agent
    target_avoid: Annotated[list[AvoidModel], Field(min_length=1, max_length=4)] = ["none"]
    target_avoid_weights: Annotated[list[Annotated[float, Field(strict=False, gt=0.0, le=1e6)]],
                                    Field(min_length=1, max_length=4)] | None = None  # None: equal

    @field_validator("type")
    @classmethod
    def _catalogue(cls, name):
        return _check_type(name)

    @field_validator("target_avoid")
    @classmethod
    def _distinct(cls, names):
        if len(set(names)) != len(names):
            raise ValueError("list each name once")
        return names

    @model_validator(mode="after")
    def _agents_within_count(self):
        if self.agents is not None and self.agents > self.count:
            raise ValueError(f"agents ({self.agents}) cannot exceed count ({self.count})")
        if self.target_avoid_weights is not None and len(self.target_avoid_weights) != len(self.target_avoid):
            raise ValueError(f"target_avoid_weights has {len(self.target_avoid_weights)} entries for "
                             f"{len(self.target_avoid)} target_avoid models")
        return self


class GeneratorSpec(Closed):
    """Exactly one built-in generator with its parameters."""

    paper_static: PaperStaticParams | None = Field(default=None, alias="paper-static")
    paper_dynamic: PaperDynamicParams | None = Field(default=None, alias="paper-dynamic")
    multi_crossing: MultiCrossingParams | None = Field(default=None, alias="multi-crossing")
    encounter_dynamic: EncounterDynamicParams | None = Field(default=None, alias="encounter-dynamic")
    colregs_encounter: ColregsEncounterParams | None = Field(default=None, alias="colregs-encounter")
    static_legs: StaticLegsParams | None = Field(default=None, alias="static-legs")

    def chosen(self) -> tuple[str, Closed] | None:
        for key, params in (("paper-static", self.paper_static), ("paper-dynamic", self.paper_dynamic),
                            ("multi-crossing", self.multi_crossing), ("encounter-dynamic", self.encounter_dynamic),
                            ("colregs-encounter", self.colregs_encounter), ("static-legs", self.static_legs)):
            if params is not None:
                return key, params
        return None


GENERATOR_NAMES = ("paper-static", "paper-dynamic", "multi-crossing", "encounter-dynamic", "colregs-encounter",
                   "static-legs")


class ScenarioFile(Closed):
    format_version: Literal[1, 2]
    id: str
    description: str = Field(min_length=1)
    family: Name | None = None
    tags: list[Name] = []
    units: UnitsSpec | None = None
    reference_ship: str | None = None
    eval_seeds: list[Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)]] = []
    time: TimeSpec = TimeSpec()
    environment: EnvironmentSpec = EnvironmentSpec()
    obstacles: list[ObstacleSpec] = []
    vessels: list[VesselModel] = []
    generator: GeneratorSpec | None = None
    termination: TerminationSpec = TerminationSpec()
    rewards: RewardsSpec = RewardsSpec()
    sensing: SensingSpec = SensingSpec()

    @field_validator("reference_ship")
    @classmethod
    def _reference(cls, name):
        return None if name is None else _check_type(name)


def model_at(loc: tuple) -> type[BaseModel] | None:
    """The model class that owns the last key of ``loc`` (for listing allowed keys in messages)."""
    import typing

    model: object = ScenarioFile
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            return None
        fields = model.model_fields
        field = fields.get(part) or next((f for f in fields.values() if f.alias == part), None)
        if field is None:
            return None
        model = _unwrap(field.annotation, typing)
    return model if isinstance(model, type) and issubclass(model, BaseModel) else None


def _unwrap(annotation, typing):
    for _ in range(6):
        args = typing.get_args(annotation)
        if not args:
            return annotation
        models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
        if models:
            return models[0]
        nested = [a for a in args if typing.get_args(a)]
        if not nested:
            return annotation
        annotation = nested[0]
    return annotation


def allowed_keys(model: type[BaseModel]) -> list[str]:
    return [f.alias or name for name, f in model.model_fields.items()]


def is_finite(x: float) -> bool:
    return math.isfinite(x)
