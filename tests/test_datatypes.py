import math

import pytest

from rlsdrive.datatypes import (
    X80PRO,
    DriveCommand,
    KinematicParams,
    Point,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)


def test_pose_wraps_its_heading() -> None:
    assert Pose(0.0, 0.0, 3 * math.pi / 2).theta == pytest.approx(-math.pi / 2)


def test_values_are_frozen() -> None:
    pose = Pose(1.0, 2.0, 0.0)
    with pytest.raises(AttributeError):
        pose.x = 3.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Pose(math.nan, 0.0, 0.0), r"Pose\.x must be finite.* m"),
        (lambda: Point(0.0, math.inf), r"Point\.y must be finite"),
        (lambda: WheelSpeeds(math.nan, 0.0), r"WheelSpeeds\.right .* rad/s"),
        (
            lambda: DriveCommand(WheelSpeeds(1.0, 1.0), 0.0),
            r"DriveCommand\.duration must be > 0.* s",
        ),
        (
            lambda: RobotGeometry(0.08, 0.08, -0.3, 9.0, 3.5),
            r"RobotGeometry\.wheel_separation must be > 0",
        ),
        (lambda: KinematicParams(1.0, math.nan, 1.0, 1.0), r"KinematicParams\.beta must be finite"),
    ],
)
def test_invalid_values_name_the_field_and_unit(build: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        build()  # type: ignore[operator]


def test_x80pro_geometry_matches_the_seed() -> None:
    assert X80PRO.wheel_radius == 0.0825
    assert X80PRO.wheel_separation == 0.28
    assert X80PRO.max_linear_speed == pytest.approx(0.75)
    assert X80PRO.mass == 3.5


def test_point_bearing_and_distance() -> None:
    a, b = Point(0.0, 0.0), Point(0.0, 2.0)
    assert a.distance_to(b) == 2.0
    assert a.bearing_to(b) == pytest.approx(math.pi / 2)


def test_a_poses_distance_is_its_positions_distance() -> None:
    a, b = Pose(1.0, -2.0, 0.3), Pose(-0.5, 2.0, -3.0)
    assert a.distance_to(b) == a.point.distance_to(b.point) == math.hypot(1.5, -4.0)
    assert a.distance_to(a) == 0.0
