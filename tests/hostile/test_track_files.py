"""Item 1 of issue 15: replay track files are read only inside the scenario's folder or the library, only regular
files of bounded size, and errors never echo the file's content (a line of /proc/self/environ leaked the salt)."""

from __future__ import annotations

import os

import pytest

from marinetraffic.confined import MAX_SHOWN
from marinetraffic.scenario import ScenarioError, load, loads
from marinetraffic.scenario.tracks import MAX_BYTES

SECRET = "hostile-secret-marker-7f3a9c"
GOOD = "t_s,x_m,y_m\n0,5000,0\n60,5000,100\n"


def _yaml(track: str) -> str:
    return ("format_version: 1\nid: rp-v1\ndescription: replay\nvessels:\n"
            "  - {name: own, control: agent, position: [0 L, 0 L], heading: 0 deg, speed: 1 U, route: [[20 L, 0 L]]}\n"
            f"  - name: r\n    control: replay\n    track:\n      file: '{track}'\n")


def _refused(folder, track: str, *fragments: str) -> str:
    with pytest.raises(ScenarioError) as info:
        loads(_yaml(track), folder / "rp-v1.yaml")
    text = str(info.value)
    assert info.value.field == "vessels[1].track.file", text
    for fragment in fragments:
        assert fragment in text, text
    assert SECRET not in text
    return text


@pytest.fixture
def scene(tmp_path):
    folder = tmp_path / "scene"
    folder.mkdir()
    return folder


def test_a_plain_track_beside_the_scenario_and_the_library_track_still_load(scene):
    (scene / "t.csv").write_text(GOOD)
    (scene / "sub").mkdir()
    (scene / "sub" / "t.csv").write_text(GOOD)
    os.symlink(scene / "t.csv", scene / "link.csv")  # a symlink that stays inside the folder is fine
    for track in ("t.csv", "sub/t.csv", "link.csv", str(scene / "t.csv")):
        assert loads(_yaml(track), scene / "rp-v1.yaml").sample().vessels[1].replay is not None
    assert load("replay-crossing-v1").sample().vessels[1].replay is not None  # ../tracks/ferry-crossing.csv


@pytest.mark.parametrize("target", ["/proc/self/environ", "/etc/passwd", "/dev/zero", "/dev/null"])
def test_symlinks_out_of_the_folder_are_refused_without_reading(scene, target, monkeypatch):
    monkeypatch.setenv("MARINETRAFFIC_HOSTILE_PROBE", SECRET)
    if not os.path.exists(target):
        pytest.skip(f"{target} missing on this system")
    os.symlink(target, scene / "evil.csv")
    _refused(scene, "evil.csv", "outside the folders")


def test_absolute_and_parent_paths_out_of_the_folder_are_refused(scene):
    outside = scene.parent / "outside.csv"
    outside.write_text(GOOD)
    _refused(scene, "../outside.csv", "outside the folders")
    _refused(scene, str(outside), "outside the folders")
    _refused(scene, "/etc/../etc/passwd.csv", "no such file")


def test_a_symlinked_folder_pointing_out_is_refused(scene):
    elsewhere = scene.parent / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "t.csv").write_text(GOOD)
    os.symlink(elsewhere, scene / "linked")
    _refused(scene, "linked/t.csv", "outside the folders")


def test_a_fifo_does_not_hang_and_a_device_is_refused(scene):
    os.mkfifo(scene / "pipe.csv")
    _refused(scene, "pipe.csv", "not a regular file")
    (scene / "dir.csv").mkdir()
    _refused(scene, "dir.csv", "not a regular file")


def test_a_file_above_the_size_limit_is_refused_before_reading(scene):
    big = scene / "big.csv"
    with open(big, "wb") as fh:  # sparse: 300 MB on paper, nothing on disk
        fh.truncate(300 * 1024 * 1024)
    assert MAX_BYTES < 300 * 1024 * 1024
    _refused(scene, "big.csv", "above the limit")


def test_errors_quote_at_most_one_cell(scene):
    line = f"0,{SECRET}{'x' * 200},1"
    (scene / "cell.csv").write_text(f"t_s,x_m,y_m\n{line}\n60,1,1\n")
    with pytest.raises(ScenarioError) as info:
        loads(_yaml("cell.csv"), scene / "rp-v1.yaml")
    text = str(info.value)
    assert "cell.csv:2" in text and "is not a number" in text
    quoted = text.split(" is not a number")[0].split(" x_m ")[1]
    assert len(quoted) == MAX_SHOWN + 2 and quoted.endswith("...'")  # one cell, cut to 40 characters
    assert line not in text and "x" * 50 not in text
    (scene / "header.csv").write_text(f"{SECRET},b,c\n0,1,1\n60,1,1\n")
    _refused(scene, "header.csv", "needs a time column")
    (scene / "noposition.csv").write_text(f"t_s,{SECRET}\n0,1\n60,1\n")
    _refused(scene, "noposition.csv", "needs position columns")
    (scene / "secret-row.csv").write_text(f"t_s,x_m,y_m\n0,1,1\n{SECRET},1,1,9\n")
    _refused(scene, "secret-row.csv", "expected 3 columns, got 4")
    (scene / "binary.csv").write_bytes(b"t_s,x_m,y_m\n\x00" + SECRET.encode() + b"\n")
    _refused(scene, "binary.csv", "NUL")
    (scene / "latin.csv").write_bytes(b"t_s,x_m,y_m\n\xff" + SECRET.encode() + b"\n")
    _refused(scene, "latin.csv", "not UTF-8")


def test_long_lines_and_huge_cells_are_clean_errors(scene):
    (scene / "wide.csv").write_text("t_s,x_m,y_m\n0," + "9" * 200_000 + ",1\n60,1,1\n")
    _refused(scene, "wide.csv", "wide.csv:2", "longer than")


def test_control_characters_in_a_cell_are_not_echoed(scene):
    (scene / "ctl.csv").write_text("t_s,x_m,y_m\n0,\x1b[31mred\x07,1\n60,1,1\n")
    text = _refused(scene, "ctl.csv", "'?[31mred?'")
    assert "\x1b" not in text and "\x07" not in text


def test_duplicate_columns_are_refused(scene):
    (scene / "dup.csv").write_text("t_s,x_m,y_m,x_m\n0,1,1,9\n60,1,1,9\n")
    _refused(scene, "dup.csv", "appears twice")


@pytest.mark.parametrize("cell", ["nan", "inf", "-inf", "1e400", "1e13"])
def test_non_finite_and_huge_numbers_are_refused(scene, cell):
    (scene / "n.csv").write_text(f"t_s,x_m,y_m\n0,{cell},1\n60,1,1\n")
    _refused(scene, "n.csv", "non-finite or of magnitude above")
