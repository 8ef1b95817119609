import math

import pytest

from rlsdrive.control.turn_and_go import Method, TurnAndGoNavigator
from rlsdrive.datatypes import X80PRO, KinematicParams, Point, Pose
from rlsdrive.kinematics import body_velocity
from rlsdrive.paths import Path, SegmentKind, thesis_path

NOMINAL = KinematicParams.nominal()


def _drain(nav: TurnAndGoNavigator, pose: Pose, params: KinematicParams = NOMINAL) -> list:
    out = []
    while (segment := nav.next_segment(pose, params)) is not None:
        out.append(segment)
    return out


def test_methods_parse_from_their_names() -> None:
    assert Method("open-loop") is Method.OPEN_LOOP
    assert not Method.OPEN_LOOP.replans
    assert Method.FEEDBACK.replans and not Method.FEEDBACK.adapts
    assert Method.RLS.replans and Method.RLS.adapts
    with pytest.raises(ValueError, match="sideways"):
        Method("sideways")


def test_open_loop_plays_the_series_whatever_the_pose() -> None:
    nav = TurnAndGoNavigator(thesis_path(), X80PRO, replan=False)
    segments = _drain(nav, Pose(5.0, 5.0, 1.0))
    assert len(segments) == 28
    driven = [s for s in segments if s.command is not None]
    assert len(driven) == 16  # 14 translations + the 2 corner turns
    assert sum(s.arrives for s in segments) == 14


def test_feedback_replans_from_the_measured_pose() -> None:
    path = Path("two", (Point(0, 0), Point(1, 0)), 0.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=True)
    rotation = nav.next_segment(Pose(0.0, -0.1, 0.0), NOMINAL)
    assert rotation is not None and rotation.kind is SegmentKind.ROTATION
    assert rotation.wanted.velocity.angular > 0  # turn left towards the line
    assert rotation.wanted.duration == pytest.approx(math.atan2(0.1, 1.0) / math.pi)
    translation = nav.next_segment(Pose(9.0, 9.0, 0.0), NOMINAL)  # planned at the waypoint
    assert translation is not None
    assert translation.wanted.duration == pytest.approx(math.hypot(1.0, 0.1) / 0.5)
    assert nav.next_segment(Pose(1.0, 0.0, 0.0), NOMINAL) is None


def test_wheel_speeds_come_from_the_given_parameters() -> None:
    path = Path("two", (Point(0, 0), Point(1, 0)), 0.0)
    params = KinematicParams(1.1, 0.9, 1.0, 1.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=True)
    nav.next_segment(Pose(0.0, 0.0, 0.0), params)
    translation = nav.next_segment(Pose(0.0, 0.0, 0.0), params)
    assert translation is not None and translation.command is not None
    achieved = body_velocity(translation.command.wheels, X80PRO, params)
    assert achieved.linear == pytest.approx(0.5)
    assert achieved.angular == pytest.approx(0.0, abs=1e-12)


def test_saturated_commands_take_longer_for_the_same_leg() -> None:
    path = Path("two", (Point(0, 0), Point(3, 0)), 0.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=False, linear_speed=1.5)
    segments = _drain(nav, Pose(0, 0, 0))
    command = segments[-1].command
    assert command is not None
    assert command.wheels.largest == pytest.approx(X80PRO.max_wheel_speed)
    distance = body_velocity(command.wheels, X80PRO).linear * command.duration
    assert distance == pytest.approx(3.0)


def test_small_rotations_below_the_threshold_are_not_driven() -> None:
    path = Path("two", (Point(0, 0), Point(1, 0)), 0.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=True, min_rotation=math.radians(1))
    rotation = nav.next_segment(Pose(0.0, 0.0, math.radians(0.5)), NOMINAL)
    assert rotation is not None and rotation.command is None
