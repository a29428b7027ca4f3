"""Quantities with units, and distributions over them, as written in scenario files.

A quantity is a number and a unit in one string: ``15 L``, ``2.5 nmi``, ``12 kn``, ``30 deg``, ``0.3 L/U``.  A bare
number is accepted only where the file declares a default unit for that dimension (``units: {length: L}``).  Any
quantity may instead be a distribution, sampled from the reset seed:

* ``{uniform: [8 L, 18 L]}`` -- uniform on [low, high];
* ``{normal: [1 U, 0.1 U]}`` -- mean and standard deviation, optional ``clip: [low, high]``;
* ``{choice: [0 deg, 90 deg, 180 deg]}`` -- one of the options, optional ``weights: [...]`` (normalised).

Distributions nest (``{uniform: [{choice: [...]}, 10 L]}``) and may mix units.

Units and their SI values (the constants come from :mod:`marinetraffic.units`):

======== =========================================================================================
length   ``m``, ``km``, ``nmi`` (also ``NM``; 1852 m), ``L`` (ship lengths of the reference ship)
speed    ``kn`` (1852/3600 m/s), ``mps`` (also ``m/s``), ``U`` (design speed of the *reference* ship)
angle    ``deg`` (degrees are the only angle unit in YAML; compiled to radians)
time     ``s``, ``min``, ``h``, ``L/U`` (the reference ship's length over its design speed: 18.63 s for KCS)
number   plain numbers (rewards, probabilities, fractions)
======== =========================================================================================

``L`` and ``U`` always refer to the scenario's reference ship (the first ``agent`` vessel, or ``reference_ship``),
never to the vessel a value belongs to: "0.7 U" is the same speed for every ship in a file, as the Imazu cases need.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .. import units
from .bounds import MAX_MAGNITUDE

DIMENSIONS = ("length", "speed", "angle", "time", "number")

UNITS: dict[str, tuple[str, float | None]] = {
    "m": ("length", 1.0),
    "km": ("length", 1000.0),
    "nmi": ("length", units.NMI_M),
    "NM": ("length", units.NMI_M),
    "L": ("length", None),
    "kn": ("speed", units.KNOT_MPS),
    "mps": ("speed", 1.0),
    "m/s": ("speed", 1.0),
    "U": ("speed", None),
    "deg": ("angle", units.deg_to_rad(1.0)),
    "s": ("time", 1.0),
    "min": ("time", 60.0),
    "h": ("time", 3600.0),
    "L/U": ("time", None),
}
"""Unit symbol -> (dimension, SI factor); ``None`` for units of the reference ship."""

EXAMPLES = {"length": "15 L", "speed": "12 kn", "angle": "30 deg", "time": "0.3 L/U", "number": "0.5"}
ARTICLE = {"length": "a length", "speed": "a speed", "angle": "an angle", "time": "a time", "number": "a number"}

_QUANTITY = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-z/']+)?\s*$")
_DISTRIBUTIONS = ("uniform", "normal", "choice")
_YAML11_EXPONENT = re.compile(r"^[+-]?(?:\d+|\d*\.\d+|\d+\.)[eE][+-]?\d+$")  # a float to YAML 1.2, text to 1.1


class QuantityError(ValueError):
    """A value that is not a valid quantity; the loader adds file, line and field."""


@dataclass(frozen=True)
class Reference:
    """What ``L`` and ``U`` mean in one scenario."""

    length_m: float
    speed_mps: float

    def factor(self, unit: str) -> float:
        dimension, factor = UNITS[unit]
        if factor is not None:
            return factor
        if unit == "L":
            return self.length_m
        if unit == "U":
            return self.speed_mps
        return self.length_m / self.speed_mps  # L/U


def units_for(dimension: str) -> list[str]:
    return [u for u, (d, _) in UNITS.items() if d == dimension]


class Expr:
    """A quantity or distribution; ``resolve`` gives its SI value, drawing from ``rng`` when random."""

    dimension: str

    @property
    def is_random(self) -> bool:
        raise NotImplementedError

    def resolve(self, ref: Reference, rng: np.random.Generator | None) -> float:
        raise NotImplementedError


@dataclass(frozen=True)
class Fixed(Expr):
    value: float
    unit: str | None  # None for plain numbers
    dimension: str

    @property
    def is_random(self) -> bool:
        return False

    def resolve(self, ref, rng=None) -> float:
        return self.value if self.unit is None else self.value * ref.factor(self.unit)

    def __str__(self) -> str:
        return f"{self.value:g}" + (f" {self.unit}" if self.unit else "")


@dataclass(frozen=True)
class Uniform(Expr):
    low: Expr
    high: Expr
    dimension: str

    @property
    def is_random(self) -> bool:
        return True

    def resolve(self, ref, rng) -> float:
        low, high = self.low.resolve(ref, rng), self.high.resolve(ref, rng)
        if low > high:
            raise QuantityError(f"uniform: the low end {self.low} is above the high end {self.high}")
        return float(rng.uniform(low, high))


@dataclass(frozen=True)
class Normal(Expr):
    mean: Expr
    std: Expr
    clip: tuple[Expr, Expr] | None
    dimension: str

    @property
    def is_random(self) -> bool:
        return True

    def resolve(self, ref, rng) -> float:
        mean, std = self.mean.resolve(ref, rng), self.std.resolve(ref, rng)
        if std < 0:
            raise QuantityError(f"normal: the standard deviation {self.std} is negative")
        value = float(rng.normal(mean, std))
        if self.clip is not None:
            low, high = self.clip[0].resolve(ref, rng), self.clip[1].resolve(ref, rng)
            if low > high:
                raise QuantityError(f"normal: clip low {self.clip[0]} is above clip high {self.clip[1]}")
            value = min(max(value, low), high)
        return value


@dataclass(frozen=True)
class Choice(Expr):
    options: tuple[Expr, ...]
    weights: tuple[float, ...] | None
    dimension: str

    @property
    def is_random(self) -> bool:
        return True

    def resolve(self, ref, rng) -> float:
        p = None
        if self.weights is not None:
            w = np.asarray(self.weights, dtype=float)
            p = w / w.sum()
        index = int(rng.choice(len(self.options), p=p))
        return self.options[index].resolve(ref, rng)


def _shown(value) -> str:
    text = repr(value) if not isinstance(value, str) else f"'{value}'"
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        text = f"'{value}'"
    return text if len(text) <= 60 else text[:57] + "..."


def parse_quantity(raw, dimension: str, default_unit: str | None = None, *, sign: str | None = None) -> Expr:
    """Parse a quantity or distribution of ``dimension``; ``sign`` is None, ``"nonnegative"`` or ``"positive"``
    (checked here for fixed values, after sampling for distributions)."""
    expr = _parse(raw, dimension, default_unit)
    if sign is not None and isinstance(expr, Fixed):
        check_sign(expr.value, sign, str(expr))
    if sign is not None and isinstance(expr, Uniform):
        for end in (expr.low, expr.high):
            if isinstance(end, Fixed):
                check_sign(end.value, sign, f"uniform end {end}")
    return expr


def check_sign(value: float, sign: str | None, shown: str) -> None:
    if sign == "positive" and not value > 0:
        raise QuantityError(f"expected a positive value, got {shown}")
    if sign == "nonnegative" and not value >= 0:
        raise QuantityError(f"expected a value >= 0, got {shown}")


def _expected(dimension: str) -> str:
    if dimension == "number":
        return "expected a number or a distribution ({uniform: [0.2, 0.8]})"
    return f"expected {ARTICLE[dimension]} with a unit ('{EXAMPLES[dimension]}')"


def _parse(raw, dimension: str, default_unit: str | None) -> Expr:
    if isinstance(raw, bool) or raw is None:
        raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)}")
    if isinstance(raw, (int, float)):
        if not math.isfinite(raw):
            raise QuantityError(f"{_expected(dimension)}, got a non-finite number {raw}")
        _check_magnitude(raw, _shown(raw))
        if dimension == "number":
            return Fixed(float(raw), None, dimension)
        if default_unit is None:
            raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)}")
        return Fixed(float(raw), default_unit, dimension)
    if isinstance(raw, str):
        match = _QUANTITY.match(raw)
        if match is None:
            raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)}")
        value, unit = float(match.group(1)), match.group(2)
        if not math.isfinite(value):
            raise QuantityError(f"{_expected(dimension)}, got a non-finite number in {_shown(raw)}")
        _check_magnitude(value, _shown(raw))
        if dimension == "number":
            if unit is not None:
                raise QuantityError(f"expected a plain number, got {_shown(raw)}")
            if _YAML11_EXPONENT.match(raw):
                # YAML 1.1 (PyYAML's safe loader) reads 1e3 as text: a float needs a '.' and a signed exponent.
                raise QuantityError(f"expected a number, got {_shown(raw)}, which YAML reads as text; write it "
                                    f"as {value:.6g} or in the form 1.0e+3")
            raise QuantityError(f"expected a number, got the string {_shown(raw)} (remove the quotes)")
        if unit is None:
            if default_unit is None:
                raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)}")
            unit = default_unit
        if unit not in UNITS:
            raise QuantityError(f"unknown unit '{unit}' in {_shown(raw)}; {ARTICLE[dimension]} takes "
                                f"{', '.join(units_for(dimension))}")
        if UNITS[unit][0] != dimension:
            raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)} ({ARTICLE[UNITS[unit][0]]})")
        return Fixed(value, unit, dimension)
    if isinstance(raw, dict):
        keys = set(raw)
        kinds = [k for k in _DISTRIBUTIONS if k in keys]
        if len(kinds) != 1:
            raise QuantityError(f"{_expected(dimension)}, or a distribution with exactly one of "
                                f"{', '.join(_DISTRIBUTIONS)}; got keys {sorted(map(str, keys))}")
        kind = kinds[0]
        allowed = {"uniform": set(), "normal": {"clip"}, "choice": {"weights"}}[kind] | {kind}
        unknown = keys - allowed
        if unknown:
            raise QuantityError(f"unknown key(s) {sorted(map(str, unknown))} in a {kind} distribution "
                                f"(allowed: {', '.join(sorted(allowed))})")
        args = raw[kind]
        if kind == "uniform":
            pair = _pair(args, "uniform: [low, high]", dimension, default_unit)
            return Uniform(pair[0], pair[1], dimension)
        if kind == "normal":
            pair = _pair(args, "normal: [mean, std]", dimension, default_unit)
            clip = _pair(raw["clip"], "clip: [low, high]", dimension, default_unit) if "clip" in raw else None
            return Normal(pair[0], pair[1], clip, dimension)
        if not isinstance(args, list) or not args:
            raise QuantityError(f"choice: expected a non-empty list of options, got {_shown(args)}")
        options = tuple(_parse(a, dimension, default_unit) for a in args)
        weights = None
        if "weights" in raw:
            w = raw["weights"]
            if (not isinstance(w, list) or len(w) != len(options)
                    or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                               and 0 <= x <= MAX_MAGNITUDE for x in w) or sum(w) <= 0):
                raise QuantityError(f"choice: weights must be {len(options)} numbers in [0, {MAX_MAGNITUDE:g}] "
                                    f"with a positive sum, got {_shown(w)}")
            weights = tuple(float(x) for x in w)
        return Choice(options, weights, dimension)
    if isinstance(raw, list):
        raise QuantityError(f"{_expected(dimension)}, got a list; write a range as {{uniform: [low, high]}}")
    raise QuantityError(f"{_expected(dimension)}, got {_shown(raw)}")


def _check_magnitude(value: float, shown: str) -> None:
    if abs(value) > MAX_MAGNITUDE:
        raise QuantityError(f"{shown} is too large: numbers in a scenario file are at most {MAX_MAGNITUDE:g} in "
                            "magnitude (see marinetraffic.scenario.bounds)")


def _pair(args, form: str, dimension: str, default_unit: str | None) -> tuple[Expr, Expr]:
    if not isinstance(args, list) or len(args) != 2:
        raise QuantityError(f"expected {form} (two values), got {_shown(args)}")
    return _parse(args[0], dimension, default_unit), _parse(args[1], dimension, default_unit)


def parse_range(raw, dimension: str, default_unit: str | None = None, *, sign: str | None = None
                ) -> tuple[Fixed, Fixed]:
    """A generator parameter range ``[8 L, 18 L]``: two fixed quantities (no distributions)."""
    if not isinstance(raw, list) or len(raw) != 2:
        raise QuantityError(f"expected a range [low, high] of {ARTICLE[dimension]}s "
                            f"(e.g. [{EXAMPLES[dimension]}, {EXAMPLES[dimension]}]), got {_shown(raw)}")
    ends = []
    for end in raw:
        expr = _parse(end, dimension, default_unit)
        if not isinstance(expr, Fixed):
            raise QuantityError("a range's ends must be fixed values, not distributions")
        check_sign(expr.value, sign, str(expr))
        ends.append(expr)
    return ends[0], ends[1]
