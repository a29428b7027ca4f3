"""The trajectory log: a plain CSV of every ship's timed poses, written from an episode record and read from any
source (another simulator, a sea trial, AIS) into the :class:`~.tracks.ShipTrack` s a COLREG judgement takes.

CSV format (marinetraffic trajectory log, version 1)
---------------------------------------------------
* UTF-8 text, comma separated.  Lines starting with ``#`` are comments; blank lines are skipped.  The first other
  line is the header; every other line is one sample of one ship, in any order of ships.
* Columns (each at most once, no others; a misspelt column is an error, not silently ignored):

  ===============  ============================================================================================
  ``t_s``          time in seconds, any origin (e.g. Unix time); each ship's times must increase strictly
  ``ship``         the ship's name (printable, at most 64 characters)
  ``x_m, y_m``     position in metres, x north, y east, of a local flat frame
  ``lat_deg,       or instead: WGS 84 latitude and longitude in degrees, with an origin (``--origin LAT,LON``),
  lon_deg``        mapped to the local plane as replay tracks are (:func:`~marinetraffic.scenario.tracks.
                   geodetic_to_local`: within 1 m up to about 10 km from the origin at mid latitudes)
  ``heading_deg``  heading in degrees, clockwise from north (any range: 350 then 10 is a 20-degree turn)
  ``speed_mps``    speed over ground (m/s, >= 0); its median per ship is the ship's reference speed U, which sets
                   the judgement's time scale L/U (a ship mostly at rest: the median of its moving samples; one
                   that never moves: the median U of the others; both noted)
  ``length_m``     optional: length overall (m, > 0, the same on every row of a ship; an empty cell = unknown).
                   A ship without one is assumed to be :data:`DEFAULT_LENGTH_M` long, and the reader says so in
                   :attr:`TrackLog.notes` (the judge prints it): clearances in L and the passing bands depend on it.
  ===============  ============================================================================================

Resampling.  Ships may be sampled irregularly and each at its own times.  The shared time base is the union of
every ship's sample times (nothing is invented or dropped: a log whose ships share one clock, as marinetraffic's own
do, is read back on exactly its own times).  A ship is present from its first to its last sample and absent
outside (``present`` False; its pose held at the nearer end, velocity 0, as a record keeps a retired ship); between
its own samples its position and heading are interpolated linearly, across any gap.  Headings are unwrapped first
and stay continuous, as the simulator's are (350 then 10 deg is a 20-degree turn through north, to 370 deg; a ship
that circles twice ends near 720 deg), so that turns and circling can be counted.  Velocities come from the positions, not from the heading and speed columns,
so that drift and leeway count in the CPA predictions: second-order differences on the ship's own samples
(``numpy.gradient``), interpolated linearly onto the time base.

Writing.  :func:`write_tracklog` writes every ship of an :class:`~.record.EpisodeRecord` except the paper's
abstract circular obstacles (not ships: the rules do not speak of them, and the log has no way to mark them), at
every sample it is in the water plus the sample at which it left (its final pose: where it reached its goal or
collided; its speed there the one it arrived with), all values in full precision (``repr``), headings in
[0, 360).

Errors.  A file that cannot be read raises :class:`TrackLogError` naming the file, line and column (1-based, as
editors count), quoting at most the offending cell (40 printable characters), never a line of the file.  Refused:
anything but a regular file, files over :data:`MAX_BYTES` or :data:`MAX_ROWS` samples, text that is not UTF-8,
duplicate, unknown, missing or mixed (``x_m`` with ``lat_deg``) columns, rows of the wrong width, cells that are not
finite numbers or are out of range, a ship's time not increasing, a ship's length changing, a ship with fewer than
two samples.
"""

from __future__ import annotations

import csv
import difflib
import io
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import geometry
from ..confined import ConfinedError, read_regular, shown_cell
from ..files import atomic_write_text
from ..scenario.tracks import geodetic_to_local
from ..sim.vessels import KCS
from .tracks import ShipTrack

TRACKLOG_VERSION = "1"
COLUMNS = ("t_s", "ship", "x_m", "y_m", "heading_deg", "speed_mps", "length_m")
"""The columns :func:`write_tracklog` writes, in order."""
GEODETIC_COLUMNS = ("lat_deg", "lon_deg")
REQUIRED_COLUMNS = ("t_s", "ship", "heading_deg", "speed_mps")
KNOWN_COLUMNS = COLUMNS + GEODETIC_COLUMNS

DEFAULT_LENGTH_M = KCS.length_m
"""Length assumed for a ship the log gives none for: the benchmark's reference ship (KCS, 230 m), a large
container ship; an assumption the judge reports, since clearances in ship lengths scale with it."""
MAX_BYTES = 64 * 1024 * 1024
MAX_ROWS = 1_000_000
MAX_NAME_CHARS = 64
QUOTE_CHARS = 40


class TrackLogError(ValueError):
    """A trajectory log that cannot be read: ``path``, ``line`` and ``column`` (1-based, None when the problem is the
    whole file or line) and ``message``; ``str()`` is ``FILE:LINE:COL: message``."""

    def __init__(self, path: str, message: str, line: int | None = None, column: int | None = None):
        self.path, self.message, self.line, self.column = path, message, line, column
        where = path + "".join(f":{n}" for n in (line, column) if n is not None)
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True)
class TrackLog:
    """A read trajectory log: its ships' tracks on one time base, and what the reader had to assume."""

    tracks: tuple[ShipTrack, ...]
    positions: str            # "xy" or "latlon": the columns the positions came from
    rows: int                 # samples read
    notes: tuple[str, ...]    # what the reader assumed (lengths, reference speeds, frame), one sentence each

    @property
    def names(self) -> list[str]:
        return [t.name for t in self.tracks]


# ---- writing ------------------------------------------------------------------------------------------------------

def write_tracklog(record, path: str | os.PathLike) -> Path:
    """Write the trajectory log of every ship of ``record`` (an :class:`~.record.EpisodeRecord`) to ``path``,
    atomically; returns the path.  See the module docstring for what is written."""
    vessels = record.meta["vessels"]
    names = record.names
    circle = vessels.get("is_circle", [False] * len(names))
    ships = [i for i in range(len(names)) if not circle[i]]
    active = record.active.astype(bool)
    # In the water, or the first sample after: the record keeps a leaving ship's final pose there.
    written = active.copy()
    written[1:] |= active[:-1]
    speed = np.hypot(record.velocity_mps[..., 0], record.velocity_mps[..., 1])
    # The world zeroes a leaving ship's velocity (bookkeeping); its speed there is the one it arrived with.
    leaving = np.flatnonzero((written & ~active)[1:].ravel())
    rows_k, cols_i = np.unravel_index(leaving, active[1:].shape)
    speed[rows_k + 1, cols_i] = speed[rows_k, cols_i]
    heading_deg = np.degrees(geometry.wrap_2pi(record.heading_rad))
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    scenario = record.meta.get("scenario", {})
    policy = record.meta.get("policy", {})
    buffer.write(f"# marinetraffic trajectory log {TRACKLOG_VERSION}: scenario {scenario.get('id')} seed "
                 f"{scenario.get('seed')}, policy {policy.get('name')}; x north, y east (m), heading clockwise "
                 f"from north\n")
    writer.writerow(COLUMNS)
    for k in range(record.t_s.shape[0]):
        t = repr(float(record.t_s[k]))
        for i in ships:
            if written[k, i]:
                writer.writerow((t, names[i], repr(float(record.position_m[k, i, 0])),
                                 repr(float(record.position_m[k, i, 1])), repr(float(heading_deg[k, i])),
                                 repr(float(speed[k, i])), repr(float(vessels["length_m"][i]))))
    return atomic_write_text(path, buffer.getvalue())


# ---- reading ------------------------------------------------------------------------------------------------------

def _quote(cell: str) -> str:
    """The offending cell, made safe to print (:func:`marinetraffic.confined.shown_cell`)."""
    return shown_cell(cell, QUOTE_CHARS)


@dataclass
class _Samples:
    """One ship's rows as read, in file order."""

    first_line: int
    lines: list
    t: list
    a: list
    b: list
    heading_deg: list
    speed: list
    length_m: float | None = None
    length_line: int | None = None


class _Reader:
    def __init__(self, source: str, origin):
        self.source = source
        self.origin = origin

    def fail(self, message: str, line: int | None = None, column: int | None = None):
        raise TrackLogError(self.source, message, line, column)

    def text(self, path: Path) -> str:
        try:
            data = read_regular(path, MAX_BYTES, "trajectory log")
        except ConfinedError as exc:
            self.fail(exc.reason)
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            self.fail("not UTF-8 text", data[:exc.start].count(b"\n") + 1)
        if "\x00" in text:
            self.fail("not a text file (NUL byte)", text[:text.index("\x00")].count("\n") + 1)
        return text

    def split(self, line: str, number: int) -> list[str]:
        try:
            return [cell.strip() for cell in next(csv.reader([line]))]
        except csv.Error:
            self.fail("malformed CSV (quotes)", number)

    def header(self, cells: list[str], number: int) -> tuple[dict[str, int], str]:
        seen: dict[str, int] = {}
        for col, name in enumerate(cells, start=1):
            if not name:
                self.fail("empty column name", number, col)
            if name in seen:
                self.fail(f"column {_quote(name)} appears twice (also column {seen[name]})", number, col)
            if name not in KNOWN_COLUMNS:
                close = difflib.get_close_matches(name, KNOWN_COLUMNS, n=1)
                hint = f"; did you mean '{close[0]}'?" if close else f"; known columns: {', '.join(KNOWN_COLUMNS)}"
                self.fail(f"unknown column {_quote(name)}{hint}", number, col)
            seen[name] = col
        for name in REQUIRED_COLUMNS:
            if name not in seen:
                self.fail(f"missing column '{name}'", number)
        xy = [c for c in ("x_m", "y_m") if c in seen]
        geo = [c for c in GEODETIC_COLUMNS if c in seen]
        if xy and geo:
            self.fail("positions are either x_m, y_m or lat_deg, lon_deg, not both",
                      number, max(seen[c] for c in xy + geo))
        if not xy and not geo:
            self.fail("missing position columns: x_m, y_m (metres) or lat_deg, lon_deg (degrees)", number)
        pair = ("x_m", "y_m") if xy else GEODETIC_COLUMNS
        for name in pair:
            if name not in seen:
                self.fail(f"missing column '{name}' (positions need both {pair[0]} and {pair[1]})", number)
        positions = "xy" if xy else "latlon"
        if positions == "latlon" and self.origin is None:
            self.fail("lat_deg, lon_deg positions need an origin for the local frame (--origin LAT,LON)",
                      number, seen["lat_deg"])
        if positions == "xy" and self.origin is not None:
            self.fail("x_m, y_m are local metres already; an origin is only for lat_deg, lon_deg logs",
                      number, seen["x_m"])
        return {name: col - 1 for name, col in seen.items()}, positions

    def number(self, cells, index: int, number: int, low=None, high=None, what="") -> float:
        cell = cells[index]
        try:
            value = float(cell)
        except ValueError:
            value = None
        if value is None or not math.isfinite(value):
            self.fail(f"not a finite number: {_quote(cell)}", number, index + 1)
        if (low is not None and value < low) or (high is not None and value > high):
            self.fail(f"{what}: {_quote(cell)}", number, index + 1)
        return value

    def read(self, path: Path) -> TrackLog:
        lines = self.text(path).split("\n")
        columns = positions = None
        ships: dict[str, _Samples] = {}
        rows = 0
        header_line = None
        for number, raw in enumerate(lines, start=1):
            line = raw[:-1] if raw.endswith("\r") else raw
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            cells = self.split(line, number)
            if columns is None:
                columns, positions = self.header(cells, number)
                header_line = number
                continue
            if len(cells) != len(columns):
                self.fail(f"{len(cells)} field(s), the header has {len(columns)}", number,
                          min(len(cells), len(columns)) + 1)
            rows += 1
            if rows > MAX_ROWS:
                self.fail(f"more than {MAX_ROWS} samples", number)
            self.row(cells, number, columns, positions, ships)
        if columns is None:
            self.fail("empty: no header line")
        if not ships:
            self.fail("no samples after the header", header_line)
        for samples in ships.values():
            if len(samples.t) < 2:
                self.fail(f"ship {_quote(_name_of(ships, samples))} has only one sample; a track needs two",
                          samples.first_line, columns["ship"] + 1)
        return self.tracks(ships, positions, rows)

    def row(self, cells, number, columns, positions, ships) -> None:
        ship_col = columns["ship"]
        name = cells[ship_col]
        if not name:
            self.fail("empty ship name", number, ship_col + 1)
        if len(name) > MAX_NAME_CHARS or not name.isprintable():
            self.fail(f"a ship name is printable and at most {MAX_NAME_CHARS} characters: {_quote(name)}",
                      number, ship_col + 1)
        t = self.number(cells, columns["t_s"], number)
        if positions == "xy":
            a = self.number(cells, columns["x_m"], number)
            b = self.number(cells, columns["y_m"], number)
        else:
            a = self.number(cells, columns["lat_deg"], number, -90.0, 90.0, "latitude outside [-90, 90] deg")
            b = self.number(cells, columns["lon_deg"], number, -180.0, 360.0, "longitude outside [-180, 360] deg")
        heading = self.number(cells, columns["heading_deg"], number)
        speed = self.number(cells, columns["speed_mps"], number, 0.0, None, "negative speed")
        samples = ships.get(name)
        if samples is None:
            samples = ships[name] = _Samples(number, [], [], [], [], [], [])
        elif t <= samples.t[-1]:
            self.fail(f"time {_quote(cells[columns['t_s']])} does not come after this ship's previous sample "
                      f"(line {samples.lines[-1]}): each ship's times must increase", number, columns["t_s"] + 1)
        if "length_m" in columns and cells[columns["length_m"]]:
            length = self.number(cells, columns["length_m"], number, 0.0, None, "negative length")
            if length == 0.0:
                self.fail(f"a length must be positive: {_quote(cells[columns['length_m']])}", number,
                          columns["length_m"] + 1)
            if samples.length_m is None:
                samples.length_m, samples.length_line = length, number
            elif length != samples.length_m:
                self.fail(f"length {_quote(cells[columns['length_m']])} differs from this ship's length on line "
                          f"{samples.length_line}", number, columns["length_m"] + 1)
        samples.lines.append(number)
        samples.t.append(t)
        samples.a.append(a)
        samples.b.append(b)
        samples.heading_deg.append(heading)
        samples.speed.append(speed)

    def tracks(self, ships: dict[str, _Samples], positions: str, rows: int) -> TrackLog:
        base = np.unique(np.concatenate([np.asarray(s.t) for s in ships.values()]))
        notes = []
        unknown = [name for name, s in ships.items() if s.length_m is None]
        if unknown:
            which = "every ship" if len(unknown) == len(ships) else "ship(s) " + ", ".join(unknown)
            notes.append(f"no length_m for {which}: assumed {DEFAULT_LENGTH_M:g} m (the reference KCS); "
                         f"clearances in ship lengths scale with it")
        if positions == "latlon":
            notes.append(f"lat/lon mapped to a local flat frame about {self.origin[0]:g}, {self.origin[1]:g} deg")
        speeds = self.reference_speeds(ships)
        still = [name for name, s in ships.items() if not np.median(s.speed) > 0.0]
        if still:
            notes.append(f"median speed over ground 0 for ship(s) {', '.join(still)}: their reference speed is "
                         f"that of their moving samples, or else the median of the other ships'")
        tracks = []
        for name, s in ships.items():
            t = np.asarray(s.t)
            if positions == "xy":
                pos = np.column_stack([s.a, s.b])
            else:
                x, y = geodetic_to_local(np.radians(s.a), np.radians(s.b), math.radians(self.origin[0]),
                                         math.radians(self.origin[1]))
                pos = np.column_stack([x, y])
            tracks.append(_resample(name, t, pos, np.radians(s.heading_deg), speeds[name],
                                    s.length_m if s.length_m is not None else DEFAULT_LENGTH_M, base))
        return TrackLog(tuple(tracks), positions, rows, tuple(notes))

    def reference_speeds(self, ships: dict[str, _Samples]) -> dict[str, float]:
        """Each ship's reference speed U (positive, as a ShipTrack's must be): the median of its speed column; for a
        ship mostly at rest, the median over its moving samples; for one that never moves (a ship at anchor: U is
        own ship's time scale, and a ship that never moves is only ever a target), the median of the others' U."""
        speeds = {}
        for name, s in ships.items():
            v = np.asarray(s.speed)
            moving = v[v > 0.0]
            speeds[name] = (float(np.median(v)) if np.median(v) > 0.0 else
                            float(np.median(moving)) if moving.size else 0.0)
        others = [u for u in speeds.values() if u > 0.0]
        if not others:
            first = next(iter(ships.values()))
            self.fail("no ship moves (every speed_mps is 0): nothing to judge", first.first_line)
        fallback = float(np.median(others))
        return {name: u if u > 0.0 else fallback for name, u in speeds.items()}


def _name_of(ships: dict[str, _Samples], samples: _Samples) -> str:
    return next(name for name, s in ships.items() if s is samples)


def _resample(name: str, t: np.ndarray, pos: np.ndarray, heading_rad: np.ndarray, speed_mps: float,
              length_m: float, base: np.ndarray) -> ShipTrack:
    """One ship's samples on the shared time base (module docstring, "Resampling")."""
    present = (base >= t[0]) & (base <= t[-1])
    # np.interp holds the end values outside [t[0], t[-1]]: the held pose of an absent ship.
    pos_b = np.column_stack([np.interp(base, t, pos[:, 0]), np.interp(base, t, pos[:, 1])])
    vel = np.gradient(pos, t, axis=0)
    vel_b = np.column_stack([np.interp(base, t, vel[:, 0]), np.interp(base, t, vel[:, 1])])
    vel_b[~present] = 0.0
    heading_b = np.interp(base, t, np.unwrap(heading_rad))
    return ShipTrack(name=name, length_m=float(length_m), speed_mps=speed_mps, t_s=base.copy(),
                     pos_m=pos_b, vel_mps=vel_b, heading_rad=heading_b, present=present)


def load_tracklog(path: str | os.PathLike, origin: tuple[float, float] | None = None) -> TrackLog:
    """Read a trajectory log (module docstring) with what the reader assumed; ``origin`` = (lat, lon) in degrees,
    required for ``lat_deg, lon_deg`` logs and refused for ``x_m, y_m`` ones.  Raises :class:`TrackLogError`."""
    if origin is not None:
        lat, lon = (float(v) for v in origin)
        if not (math.isfinite(lat) and math.isfinite(lon) and -90.0 < lat < 90.0 and -180.0 <= lon <= 360.0):
            raise ValueError(f"origin must be (lat, lon) in degrees with -90 < lat < 90 and -180 <= lon <= 360, "
                             f"got {origin!r}")
        origin = (lat, lon)
    return _Reader(str(path), origin).read(Path(path))


def read_tracklog(path: str | os.PathLike, origin: tuple[float, float] | None = None) -> list[ShipTrack]:
    """The ships of a trajectory log as :class:`~.tracks.ShipTrack` s on one shared time base (module docstring),
    in the order of their first sample in the file.  Raises :class:`TrackLogError`."""
    return list(load_tracklog(path, origin).tracks)
