"""Replay tracks: timed positions from an AIS-like CSV file, in the scenario's local frame.

CSV format (marinetraffic track, version 1)
-------------------------------------------
* Lines starting with ``#`` are comments; blank lines are skipped.  The first other line is the header.
* Time: a column ``t_s`` (seconds, any origin) or ``timestamp`` (ISO 8601, e.g. ``2024-05-01T12:00:10Z``, as AIS
  exports write ``BaseDateTime``).  Times must increase strictly.
* Position: columns ``lat_deg`` and ``lon_deg`` (WGS 84 degrees; the scenario states the local frame's ``origin``)
  or ``x_m`` and ``y_m`` (metres north and east in the scenario frame).
* Any other columns (``mmsi``, ``sog_kn``, ``cog_deg``, ...) are ignored, so AIS exports can be used after renaming
  the columns.  At least two rows.

Latitude/longitude are mapped to the local tangent plane about the origin with the WGS 84 radii of curvature at the
origin's latitude: x = M (lat - lat0), y = N cos(lat0) (lon - lon0) (M meridional, N prime vertical radius;
e.g. Hofmann-Wellenhof et al., GNSS, Section 10.2.1).  The error stays below 1 m within about 10 km of the origin at
mid latitudes, far less than a ship's length: keep the origin near the scene.

The ship follows the track by linear interpolation in time and is held at the last position afterwards.

Reading (issue 15): the file's real path must lie inside the scenario's folder or the scenario library, it must be a
regular file of at most ``MAX_BYTES`` (:mod:`marinetraffic.confined`), and errors quote at most the offending cell
(:func:`marinetraffic.confined.shown_cell`), never a line: a scenario is untrusted input and its track could be a
link to a file with secrets in it.
"""

from __future__ import annotations

import csv
import hashlib
import io
import math
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ..confined import ConfinedError, read_confined, shown_cell

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
MAX_ROWS = 1_000_000
MAX_BYTES = 64 * 1024 * 1024  # a million rows of about 60 characters
MAX_LINE_CHARS = 4096
MAX_VALUE = 1e12  # |seconds| and |metres|; far beyond any real track, far below float overflow


class TrackError(ValueError):
    """A track file that cannot be read; the loader adds the scenario file's position."""


@dataclass(frozen=True)
class RawTrack:
    t_s: np.ndarray  # strictly increasing, first row at 0
    kind: str  # "latlon" (a = lat rad, b = lon rad) or "xy" (a = x_m, b = y_m)
    a: np.ndarray
    b: np.ndarray
    sha256: str


def geodetic_to_local(lat_rad, lon_rad, lat0_rad: float, lon0_rad: float):
    """(x north, y east) in metres of geodetic positions about an origin (local tangent plane)."""
    e2 = WGS84_F * (2.0 - WGS84_F)
    s2 = math.sin(lat0_rad) ** 2
    meridional_m = WGS84_A_M * (1.0 - e2) / (1.0 - e2 * s2) ** 1.5
    prime_vertical_m = WGS84_A_M / math.sqrt(1.0 - e2 * s2)
    dlon = np.mod(np.asarray(lon_rad) - lon0_rad + math.pi, 2.0 * math.pi) - math.pi
    x = meridional_m * (np.asarray(lat_rad) - lat0_rad)
    y = prime_vertical_m * math.cos(lat0_rad) * dlon
    return x, y


def _parse_time(text: str) -> float:
    text = text.strip()
    if text.endswith("Z"):
        text = text[:-1] + "+00:00"
    stamp = datetime.fromisoformat(text)
    if stamp.tzinfo is None:
        stamp = stamp.replace(tzinfo=timezone.utc)
    return stamp.timestamp()


def read_track(path: Path, roots=None) -> RawTrack:
    """Read and check a track CSV file (see the module docstring).  ``roots``: the folders the file's real path
    must lie in (:func:`marinetraffic.confined.read_confined`; default: the file's own folder).  Errors name the
    file and line and quote at most the offending cell, never a line of the file."""
    path = Path(path)
    try:
        data = read_confined(path, roots if roots is not None else [path.parent], MAX_BYTES, "track file")
    except ConfinedError as exc:
        raise TrackError(str(exc)) from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise TrackError(f"track file '{path.name}' is not UTF-8 text (byte {exc.start})") from None
    if "\x00" in text:
        raise TrackError(f"track file '{path.name}' holds NUL characters (a binary file?)")
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise TrackError(f"track file '{path.name}' has no header")
    if len(lines) - 1 > MAX_ROWS:
        raise TrackError(f"track file '{path.name}' has more than {MAX_ROWS} rows")
    header_no, header_line = lines[0]
    header = [h.strip() for h in _cells(path, header_no, header_line)]
    for k, name in enumerate(header):
        if name in header[:k]:
            raise TrackError(f"{path.name}:{header_no}: column {shown_cell(name)} appears twice in the header")
    if "t_s" in header:
        time_col, time_kind = header.index("t_s"), "seconds"
    elif "timestamp" in header:
        time_col, time_kind = header.index("timestamp"), "iso"
    else:
        raise TrackError(f"{path.name}:{header_no}: the header (of {len(header)} columns) needs a time column "
                         "'t_s' or 'timestamp'")
    if "lat_deg" in header and "lon_deg" in header:
        kind, cols = "latlon", (header.index("lat_deg"), header.index("lon_deg"))
    elif "x_m" in header and "y_m" in header:
        kind, cols = "xy", (header.index("x_m"), header.index("y_m"))
    else:
        raise TrackError(f"{path.name}:{header_no}: the header (of {len(header)} columns) needs position columns "
                         "lat_deg, lon_deg or x_m, y_m")
    names = ("time", header[cols[0]], header[cols[1]])
    times, first, second = [], [], []
    for line_no, line in lines[1:]:
        row = _cells(path, line_no, line)
        if len(row) != len(header):
            raise TrackError(f"{path.name}:{line_no}: expected {len(header)} columns, got {len(row)}")
        values = []
        for which, col in zip(names, (time_col, cols[0], cols[1])):
            cell = row[col]
            try:
                value = _parse_time(cell) if (col == time_col and time_kind == "iso") else float(cell)
            except (ValueError, OverflowError):
                raise TrackError(f"{path.name}:{line_no}: {which} {shown_cell(cell)} is not a "
                                 f"{'time' if col == time_col and time_kind == 'iso' else 'number'}") from None
            if not math.isfinite(value) or abs(value) > MAX_VALUE:
                raise TrackError(f"{path.name}:{line_no}: {which} {shown_cell(cell)} is non-finite or of "
                                 f"magnitude above {MAX_VALUE:g}")
            values.append(value)
        t, a, b = values
        if kind == "latlon" and not (-90.0 < a < 90.0 and -180.0 <= b <= 360.0):
            raise TrackError(f"{path.name}:{line_no}: latitude/longitude out of range: {a:.6g}, {b:.6g}")
        if times and t <= times[-1]:
            raise TrackError(f"{path.name}:{line_no}: times must increase strictly ({t:g} after {times[-1]:g})")
        times.append(t)
        first.append(a)
        second.append(b)
    if len(times) < 2:
        raise TrackError(f"track file '{path.name}' needs at least two rows, got {len(times)}")
    t = np.array(times) - times[0]
    a, b = np.array(first), np.array(second)
    if kind == "latlon":
        a, b = np.radians(a), np.radians(b)
    return RawTrack(t, kind, a, b, hashlib.sha256(data).hexdigest())


def _cells(path: Path, line_no: int, line: str) -> list[str]:
    """One CSV line's cells; a csv error becomes a TrackError naming the line (and not quoting it)."""
    if len(line) > MAX_LINE_CHARS:
        raise TrackError(f"{path.name}:{line_no}: the line is longer than {MAX_LINE_CHARS} characters")
    try:
        return next(csv.reader(io.StringIO(line)))
    except csv.Error as exc:
        raise TrackError(f"{path.name}:{line_no}: not a CSV line ({str(exc).split(':')[0][:60]})") from None


def to_local(track: RawTrack, origin_rad: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    if track.kind == "xy":
        return track.a.copy(), track.b.copy()
    assert origin_rad is not None
    return geodetic_to_local(track.a, track.b, origin_rad[0], origin_rad[1])


def pose_at(t_s: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, t: float) -> tuple[float, float, float, float]:
    """(x, y, course, speed) at time ``t`` from the piecewise-linear track (held at the ends)."""
    x = float(np.interp(t, t_s, x_m))
    y = float(np.interp(t, t_s, y_m))
    k = int(np.clip(np.searchsorted(t_s, t, side="right") - 1, 0, len(t_s) - 2))
    dx, dy, dt = x_m[k + 1] - x_m[k], y_m[k + 1] - y_m[k], t_s[k + 1] - t_s[k]
    if t > t_s[-1]:
        return x, y, math.atan2(dy, dx), 0.0
    return x, y, math.atan2(dy, dx), math.hypot(dx, dy) / dt
