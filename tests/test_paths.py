import math
from pathlib import Path

import pytest

from rlsdrive.datatypes import Point, Pose
from rlsdrive.paths import (
    PathFileError,
    SegmentKind,
    WaypointPath,
    command_series,
    get_path,
    load_path,
    plan_leg,
    reference_poses,
    thesis_path,
)


def test_thesis_path_is_the_seeds() -> None:
    path = thesis_path()
    assert len(path.waypoints) == 15
    assert path.length == pytest.approx(7.0)
    assert path.waypoints[0] == Point(0.0, 0.0)
    assert path.waypoints[4] == Point(2.0, 0.0)
    assert path.waypoints[10] == Point(2.0, 3.0)
    assert path.waypoints[-1] == Point(0.0, 3.0)
    assert all(
        a.distance_to(b) == pytest.approx(0.5)
        for a, b in zip(path.waypoints, path.waypoints[1:], strict=False)
    )


def test_reference_poses_carry_the_arriving_heading() -> None:
    poses = reference_poses(thesis_path())
    assert poses[0] == Pose(0.0, 0.0, 0.0)
    assert poses[4].theta == 0.0
    assert poses[5].theta == pytest.approx(math.pi / 2)
    assert poses[10].theta == pytest.approx(math.pi / 2)
    assert poses[-1] == Pose(0.0, 3.0, math.pi)  # the seed's final pose ((0, 3), 180 deg)


def test_command_series_rotates_then_translates() -> None:
    series = command_series(thesis_path(), 0.5, math.pi)
    assert len(series) == 28
    assert [c.kind for c in series[:2]] == [SegmentKind.ROTATION, SegmentKind.TRANSLATION]
    rotations = [c for c in series if c.kind is SegmentKind.ROTATION and c.duration > 0]
    assert [c.target for c in rotations] == [5, 11]  # left turns at (2, 0) and (2, 3)
    for c in rotations:
        assert c.velocity.angular == pytest.approx(math.pi)
        assert c.duration == pytest.approx(0.5)  # 90 deg at pi rad/s, not truncated
    translations = [c for c in series if c.kind is SegmentKind.TRANSLATION]
    assert all(c.duration == pytest.approx(1.0) and c.velocity.linear == 0.5 for c in translations)


def test_plan_leg_turns_the_short_way() -> None:
    rotation, translation = plan_leg(Pose(0.0, 0.0, math.radians(170)), Point(-1.0, -0.1), 1, 0.5, math.pi)
    assert rotation.velocity.angular > 0  # 170 -> ~185.7 deg: a small CCW turn
    assert rotation.duration == pytest.approx(math.radians(185.71 - 170) / math.pi, abs=1e-3)
    assert translation.duration == pytest.approx(math.hypot(1.0, 0.1) / 0.5)


def test_path_rejects_bad_waypoints() -> None:
    with pytest.raises(ValueError, match="at least 2"):
        WaypointPath("p", (Point(0, 0),), 0.0)
    with pytest.raises(ValueError, match="repeats"):
        WaypointPath("p", (Point(0, 0), Point(1, 0), Point(1, 0)), 0.0)


def test_csv_path_file(tmp_path: Path) -> None:
    file = tmp_path / "square.csv"
    file.write_text("# a square\n# start_heading_deg = 90\nx,y\n0,0\n1,0\n1,1\n")
    path = load_path(file)
    assert path.name == "square"
    assert path.waypoints == (Point(0, 0), Point(1, 0), Point(1, 1))
    assert path.start_heading == pytest.approx(math.pi / 2)


def test_toml_path_file(tmp_path: Path) -> None:
    file = tmp_path / "l.toml"
    file.write_text('name = "ell"\nwaypoints = [\n  [0, 0],\n  [2, 0],\n  [2, 1.5],\n]\n')
    path = get_path(str(file))
    assert path.name == "ell"
    assert path.waypoints[-1] == Point(2.0, 1.5)
    assert path.start_heading == 0.0  # bearing of the first segment


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0,0\n", r"few\.csv:1: a path needs at least 2 waypoints, found 1"),
        (
            "0,0\n1,0\n1,0\n",
            r"few\.csv:3: waypoint \(1.0, 0.0\) repeats the previous one \(line 2\)",
        ),
        ("0,0\nnan,1\n", r"few\.csv:2: x is not finite"),
        ("0,0\n1,inf\n", r"few\.csv:2: y is not finite"),
        ("0,0\n1,abc\n", r"few\.csv:2: y is not a number"),
        ("0,0\n1,2,3\n", r"few\.csv:2: expected 2 values"),
    ],
)
def test_bad_csv_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    file = tmp_path / "few.csv"
    file.write_text(text)
    with pytest.raises(PathFileError, match=message):
        load_path(file)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("waypoints = [\n  [0, 0],\n]\n", r"bad\.toml:2: a path needs at least 2"),
        ("waypoints = [\n  [0, 0],\n  [1, nan],\n]\n", r"bad\.toml:3: y is not finite"),
        ("waypoints = [\n  [0, 0],\n  [0, 0],\n]\n", r"bad\.toml:3: .*repeats"),
        ("waypoints = [\n  [0, 0],\n  [1],\n]\n", r"bad\.toml:3: waypoint 1 must be \[x, y\]"),
        ('waypoints = [[0, 0], [1, 0]]\nname = "x\n', r"bad\.toml: invalid TOML.*line 2"),
        ("points = []\n", r"missing 'waypoints"),
    ],
)
def test_bad_toml_names_the_line(tmp_path: Path, text: str, message: str) -> None:
    file = tmp_path / "bad.toml"
    file.write_text(text)
    with pytest.raises(PathFileError, match=message):
        load_path(file)


def test_unknown_path_name_lists_the_builtins() -> None:
    with pytest.raises(PathFileError, match="built-in paths are figure-eight, thesis, warehouse"):
        get_path("nope")


def test_missing_file_is_a_path_error(tmp_path: Path) -> None:
    with pytest.raises(PathFileError, match="cannot read"):
        get_path(str(tmp_path / "absent.csv"))
