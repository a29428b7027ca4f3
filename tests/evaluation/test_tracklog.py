"""The trajectory log (marinetraffic.evaluation.tracklog): records written and read back against their own arrays,
lat/lon logs, irregular and per-ship sampling, and every refused file with its line and column."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from marinetraffic import geometry
from marinetraffic.evaluation import tracklog
from marinetraffic.evaluation.metrics import record_from_tracks
from marinetraffic.evaluation.record import run_episode
from marinetraffic.evaluation.tracklog import (DEFAULT_LENGTH_M, TrackLogError, load_tracklog, read_tracklog,
                                               write_tracklog)
from marinetraffic.policies import load_policy
from marinetraffic.sim.vessels import KCS

HEADER = "t_s,ship,x_m,y_m,heading_deg,speed_mps,length_m\n"


def write(tmp_path, text, name="log.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def same_angle(a, b):
    return np.abs(geometry.ssa(np.asarray(a) - np.asarray(b))).max()


# ---- round trips ----------------------------------------------------------------------------------------------------

def constructed_record():
    """Own ship turning through north (340 -> 20 deg) and leaving at step 7; a target crossing the whole time."""
    t = np.arange(11) * 6.0
    psi_own = np.radians(np.linspace(340.0, 380.0, 11))
    own = np.cumsum(np.stack([np.cos(psi_own), np.sin(psi_own)], axis=1) * 6.0 * 6.0, axis=0)
    target = np.stack([np.full(11, 800.0), 900.0 - 5.0 * t], axis=1)
    pos = np.stack([own, target], axis=1)
    psi = np.stack([psi_own, np.full(11, -np.pi / 2)], axis=1)
    return record_from_tracks(t_s=t, position_m=pos, heading_rad=psi, names=["own", "target"], agents=["own"],
                              routes_m={"own": [[0, 0], [2000, 0]]},
                              endings={"own": {"end": "goal", "step": 7, "collisions": []}})


def test_a_constructed_record_reads_back_as_its_own_arrays(tmp_path):
    record = constructed_record()
    path = write_tracklog(record, tmp_path / "sub" / "run.csv")
    tracks = read_tracklog(path)
    assert [t.name for t in tracks] == ["own", "target"]
    for i, track in enumerate(tracks):
        np.testing.assert_array_equal(track.t_s, record.t_s)  # one shared clock: the base is that clock
        assert track.length_m == record.meta["vessels"]["length_m"][i]
    own, target = tracks
    # Own left at step 7: in the water before, its final pose written at 7, absent after.
    np.testing.assert_array_equal(own.present, np.arange(11) <= 7)
    assert target.present.all()
    np.testing.assert_array_equal(own.pos_m[:8], record.position_m[:8, 0])
    np.testing.assert_array_equal(target.pos_m, record.position_m[:, 1])
    assert same_angle(own.heading_rad[:8], record.heading_rad[:8, 0]) < 1e-12
    assert same_angle(target.heading_rad, record.heading_rad[:, 1]) < 1e-12
    # Velocities are differences of the written positions: the record's own gradient where both see the same
    # neighbours (the record's default velocity is numpy.gradient of its positions), zero while absent.
    np.testing.assert_allclose(own.vel_mps[1:7], record.velocity_mps[1:7, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(target.vel_mps, record.velocity_mps[:, 1], rtol=0, atol=1e-9)
    assert not own.vel_mps[8:].any()
    # The reference speed is the median speed over ground of the log (the final row repeats the speed before).
    speeds = np.hypot(*record.velocity_mps[:7, 0].T)
    assert own.speed_mps == float(np.median(np.append(speeds, speeds[-1])))


def test_the_written_file_is_the_documented_csv(tmp_path):
    path = write_tracklog(constructed_record(), tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# marinetraffic trajectory log 1: scenario constructed seed 0")
    assert lines[1] == "t_s,ship,x_m,y_m,heading_deg,speed_mps,length_m"
    rows = [line.split(",") for line in lines[2:]]
    assert len(rows) == 8 + 11  # own: samples 0..7, target: 0..10
    assert all(0.0 <= float(r[4]) < 360.0 for r in rows)
    # Own ship's final row (step 7, where it left) carries the speed it arrived with, not the world's zero.
    own_rows = [r for r in rows if r[1] == "own"]
    assert float(own_rows[-1][0]) == 42.0 and float(own_rows[-1][5]) == pytest.approx(float(own_rows[-2][5]))
    assert float(own_rows[-1][5]) > 0.0
    assert {r[1] for r in rows} == {"own", "target"}
    assert not [p for p in os.listdir(tmp_path) if p != "run.csv"]  # the atomic write left no temporary file


def test_a_real_episode_reads_back_with_velocities_close_to_the_simulators(tmp_path):
    # hold-rudder at 20 deg circles: the hardest case for velocities from position differences.
    record = run_episode("overtaking-v1", load_policy("hold-rudder", rudder_deg=20), 0)
    tracks = read_tracklog(write_tracklog(record, tmp_path / "run.csv"))
    assert [t.name for t in tracks] == record.names
    for i, track in enumerate(tracks):
        active = record.active[:, i].astype(bool)
        np.testing.assert_array_equal(track.t_s, record.t_s)
        np.testing.assert_array_equal(track.present[active], True)
        m = track.present
        np.testing.assert_array_equal(track.pos_m[m], record.position_m[m, i])
        assert same_angle(track.heading_rad[m], record.heading_rad[m, i]) < 1e-12
        # A central difference over a turn shortens the speed by about (r dt)^2 / 6; 1 % of U bounds it here.
        design = record.meta["vessels"]["design_speed_mps"][i]
        error = np.hypot(*(track.vel_mps[active] - record.velocity_mps[active, i]).T)
        assert error.max() < 0.01 * design
    own = tracks[0]
    assert own.present.sum() == record.active[:, 0].sum() + (0 if record.active[-1, 0] else 1)


# ---- foreign logs -------------------------------------------------------------------------------------------------

def test_irregular_per_ship_sampling_shares_the_union_of_times(tmp_path):
    path = write(tmp_path, "# two ships, each on its own clock, in any order of rows\n"
                           "t_s,ship,x_m,y_m,heading_deg,speed_mps\n"
                           "0,A,0,0,350,5\n"
                           "5,B,1000,0,180,4\n"
                           "10,A,50,0,10,5\n"
                           "15,B,960,30,180,4\n"
                           "\n"
                           "25,A,125,0,30,5\n"
                           "30,B,900,75,180,4\n"
                           "40,A,200,0,30,5\n"
                           "50,B,820,135,180,4\n")
    a, b = read_tracklog(path)
    np.testing.assert_array_equal(a.t_s, [0, 5, 10, 15, 25, 30, 40, 50])
    np.testing.assert_array_equal(a.present, [1, 1, 1, 1, 1, 1, 1, 0])
    np.testing.assert_array_equal(b.present, [0, 1, 1, 1, 1, 1, 1, 1])
    # Linear between own samples; held (and still) outside the span.
    np.testing.assert_allclose(a.pos_m[1], [25, 0])
    np.testing.assert_allclose(a.pos_m[7], [200, 0])
    np.testing.assert_allclose(b.pos_m[0], [1000, 0])
    assert not a.vel_mps[7].any() and not b.vel_mps[0].any()
    # Headings unwrapped and continuous: 350 -> 10 deg passes through north (360), not south.
    np.testing.assert_allclose(np.degrees(a.heading_rad[:4]), [350, 360, 370, 370 + 20 / 3])
    # Velocities from the positions: B heads 180 but drifts east at 3 m/s (the speed column does not set them).
    assert b.vel_mps[3, 1] == pytest.approx(3.0)
    assert b.vel_mps[3, 0] == pytest.approx(-4.0)
    # numpy.gradient on A's uneven samples (10 s then 15 s): at t = 10 s, between 5 m/s and 5 m/s.
    assert a.vel_mps[2, 0] == pytest.approx(5.0)
    assert a.speed_mps == 5.0 and b.speed_mps == 4.0


def test_missing_lengths_are_assumed_and_said(tmp_path):
    log = load_tracklog(write(tmp_path, "t_s,ship,x_m,y_m,heading_deg,speed_mps,length_m\n"
                                        "0,A,0,0,0,5,120\n1,A,5,0,0,5,\n0,B,0,500,0,5,\n1,B,5,500,0,5,\n"))
    assert [t.length_m for t in log.tracks] == [120.0, DEFAULT_LENGTH_M]
    assert DEFAULT_LENGTH_M == KCS.length_m
    assert len(log.notes) == 1 and "ship(s) B" in log.notes[0] and "230 m" in log.notes[0]
    no_column = load_tracklog(write(tmp_path, "t_s,ship,x_m,y_m,heading_deg,speed_mps\n0,A,0,0,0,5\n1,A,5,0,0,5\n"))
    assert "every ship" in no_column.notes[0]


def test_lat_lon_logs_map_to_the_local_frame(tmp_path):
    # One minute of latitude at 45 deg N is 1852.2 m (meridional radius of curvature 6 367 381 m); one minute of
    # longitude there is N cos(45 deg) / 60 deg = 1314.1 m (prime vertical radius 6 388 838 m).
    path = write(tmp_path, "lat_deg,lon_deg,t_s,ship,heading_deg,speed_mps\n"
                           f"45,10,0,A,0,5\n{45 + 1 / 60!r},10,370,A,0,5\n"
                           f"45,{10 + 1 / 60!r},0,B,270,5\n45,10,263,B,270,5\n")
    log = load_tracklog(path, origin=(45.0, 10.0))
    a, b = log.tracks
    assert log.positions == "latlon" and any("45, 10" in n for n in log.notes)
    assert a.pos_m[0] == pytest.approx([0.0, 0.0], abs=1e-9)
    assert a.pos_m[-1, 0] == pytest.approx(1852.2, abs=0.1) and a.pos_m[-1, 1] == pytest.approx(0.0, abs=1e-9)
    assert b.pos_m[0, 1] == pytest.approx(1314.1, abs=0.1)
    assert a.vel_mps[0, 0] == pytest.approx(1852.2 / 370, abs=1e-3)


# ---- refused files --------------------------------------------------------------------------------------------------

ROW = "0,A,0,0,0,5,200\n1,A,5,0,0,5,200\n"
SECRET = "SECRETMARK"  # in a cell that is not the offending one: no message may quote it


@pytest.mark.parametrize("text, line, column, message", [
    ("", None, None, "empty: no header line"),
    ("# only a comment\n" + HEADER, 2, None, "no samples after the header"),
    ("t_s,ship,x_m,y_m,heading_deg,speed_mps,x_m\n" + ROW, 1, 7, "column 'x_m' appears twice (also column 3)"),
    ("t_s,ship,x_m,y_m,headng_deg,speed_mps\n", 1, 5, "unknown column 'headng_deg'; did you mean 'heading_deg'?"),
    ("t_s,ship,x_m,y_m,heading_deg\n", 1, None, "missing column 'speed_mps'"),
    ("t_s,ship,x_m,heading_deg,speed_mps\n", 1, None, "missing column 'y_m'"),
    ("t_s,ship,heading_deg,speed_mps\n", 1, None, "missing position columns"),
    ("t_s,ship,x_m,y_m,lat_deg,lon_deg,heading_deg,speed_mps\n", 1, 6, "either x_m, y_m or lat_deg, lon_deg"),
    ("t_s,ship,lat_deg,lon_deg,heading_deg,speed_mps\n", 1, 3, "need an origin"),
    ("t_s,,x_m,y_m,heading_deg,speed_mps\n", 1, 2, "empty column name"),
    (HEADER + "0,A,0,0,0,5\n", 2, 7, "6 field(s), the header has 7"),
    (HEADER + f"0,A,0,0,0,5,200,{SECRET}\n", 2, 8, "8 field(s), the header has 7"),
    (HEADER + f"0,A,nan,0,0,5,{SECRET}\n", 2, 3, "not a finite number: 'nan'"),
    (HEADER + f"0,A,0,inf,0,5,{SECRET}\n", 2, 4, "not a finite number: 'inf'"),
    (HEADER + f"0,A,0,0,north,5,{SECRET}\n", 2, 5, "not a finite number: 'north'"),
    (HEADER + f"0,A,0,0,0,-1,{SECRET}\n", 2, 6, "negative speed: '-1'"),
    (HEADER + "0,A,0,0,0,5,0\n", 2, 7, "a length must be positive: '0'"),
    (HEADER + f"0,,0,0,0,5,{SECRET}\n", 2, 2, "empty ship name"),
    (HEADER + ROW + "1,A,9,0,0,5,200\n", 4, 1, "time '1' does not come after this ship's previous sample (line 3)"),
    (HEADER + "5,A,0,0,0,5,200\n0,B,0,0,0,5,200\n2,A,0,0,0,5,200\n", 4, 1, "does not come after"),
    (HEADER + ROW + "0,B,0,0,0,5,200\n", 4, 2, "ship 'B' has only one sample; a track needs two"),
    (HEADER + "0,A,0,0,0,5,200\n1,A,5,0,0,5,210\n", 3, 7, "length '210' differs from this ship's length on line 2"),
    # An unclosed quote takes the rest of the line into one cell: a short row, and the cell is not quoted.
    (HEADER + f'0,"A,0,0,0,5,{SECRET}\n', 2, 3, "2 field(s), the header has 7"),
])
def test_bad_logs_are_refused_naming_line_and_column(tmp_path, text, line, column, message):
    path = write(tmp_path, text)
    with pytest.raises(TrackLogError) as caught:
        read_tracklog(path)
    error = caught.value
    assert (error.line, error.column) == (line, column)
    assert message in error.message
    where = str(path) + "".join(f":{n}" for n in (line, column) if n is not None)
    assert str(error) == f"{where}: {error.message}"
    assert SECRET not in str(error)


def test_quoted_cells_are_short_and_printable(tmp_path):
    long_cell = "9" * 30 + "x" * 60
    with pytest.raises(TrackLogError) as caught:
        read_tracklog(write(tmp_path, HEADER + f"0,A,{long_cell},0,0,5,200\n"))
    quoted = caught.value.message.split(": ", 1)[1]
    assert len(quoted) == 40 + 2 and quoted.endswith("...'")
    with pytest.raises(TrackLogError) as caught:
        read_tracklog(write(tmp_path, HEADER + "0,A\x1b[2J,0,0,0,5,200\n"))
    assert "\x1b" not in str(caught.value) and "'A?[2J'" in caught.value.message


def test_lat_lon_range_and_origin(tmp_path):
    geo = "t_s,ship,lat_deg,lon_deg,heading_deg,speed_mps\n"
    with pytest.raises(TrackLogError) as caught:
        read_tracklog(write(tmp_path, geo + "0,A,91,10,0,5\n1,A,45,10,0,5\n"), origin=(45, 10))
    assert (caught.value.line, caught.value.column) == (2, 3) and "latitude outside" in caught.value.message
    with pytest.raises(TrackLogError) as caught:
        read_tracklog(write(tmp_path, HEADER + ROW), origin=(45, 10))
    assert (caught.value.line, caught.value.column) == (1, 3) and "only for lat_deg" in caught.value.message
    with pytest.raises(ValueError, match="origin must be"):
        read_tracklog(write(tmp_path, geo + "0,A,45,10,0,5\n1,A,45,10,0,5\n"), origin=(95, 10))


def test_files_that_are_not_regular_text_are_refused(tmp_path, monkeypatch):
    with pytest.raises(TrackLogError, match="not a regular file") as caught:
        read_tracklog(tmp_path)
    assert caught.value.line is None
    with pytest.raises(TrackLogError, match="cannot read"):
        read_tracklog(tmp_path / "missing.csv")
    binary = tmp_path / "log.bin"
    binary.write_bytes(HEADER.encode() + b"0,A,0,0,0,5,\xff\n")
    with pytest.raises(TrackLogError, match="not UTF-8 text") as caught:
        read_tracklog(binary)
    assert caught.value.line == 2
    binary.write_bytes(HEADER.encode() + b"0,A,0\x00,0,0,5,1\n")
    with pytest.raises(TrackLogError, match="NUL byte"):
        read_tracklog(binary)
    if hasattr(os, "mkfifo"):
        fifo = tmp_path / "pipe.csv"
        os.mkfifo(fifo)
        with pytest.raises(TrackLogError, match="not a regular file"):
            read_tracklog(fifo)  # refused by its type (opened without blocking, never read)
    path = write(tmp_path, HEADER + ROW)
    monkeypatch.setattr(tracklog, "MAX_BYTES", 32)
    with pytest.raises(TrackLogError, match="larger than"):
        read_tracklog(path)
    monkeypatch.setattr(tracklog, "MAX_BYTES", 1 << 20)
    monkeypatch.setattr(tracklog, "MAX_ROWS", 1)
    with pytest.raises(TrackLogError, match="more than 1 samples") as caught:
        read_tracklog(path)
    assert caught.value.line == 3


def test_reference_speeds_of_ships_at_rest(tmp_path):
    # A ship stopped most of the time takes the median of its moving samples; one at anchor takes the others'.
    log = load_tracklog(write(tmp_path, "t_s,ship,x_m,y_m,heading_deg,speed_mps\n"
                                        "0,A,0,0,0,0\n10,A,0,0,0,0\n20,A,0,0,0,0\n30,A,0,0,0,3\n40,A,30,0,0,3\n"
                                        "0,B,500,0,0,0\n30,B,500,0,0,0\n"
                                        "0,C,900,0,0,6\n30,C,1080,0,0,6\n"))
    assert [t.speed_mps for t in log.tracks] == [3.0, 4.5, 6.0]
    assert any("ship(s) A, B" in n for n in log.notes)
    with pytest.raises(TrackLogError, match="no ship moves") as caught:
        read_tracklog(write(tmp_path, "t_s,ship,x_m,y_m,heading_deg,speed_mps\n0,A,0,0,0,0\n1,A,0,0,0,0\n"))
    assert caught.value.line == 2
