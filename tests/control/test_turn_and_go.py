import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.control.turn_and_go import TurnAndGoNavigator, drive_command, plausible
from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, Point, Pose
from rlsdrive.kinematics import body_velocity, wheel_speeds
from rlsdrive.paths import SegmentKind, SpeedCommand, WaypointPath, thesis_path

NOMINAL = KinematicParams.nominal()


def _drain(nav: TurnAndGoNavigator, pose: Pose, params: KinematicParams = NOMINAL) -> list:
    out = []
    while (segment := nav.next_segment(pose, params)) is not None:
        out.append(segment)
    return out


def test_open_loop_plays_the_series_whatever_the_pose() -> None:
    nav = TurnAndGoNavigator(thesis_path(), X80PRO, replan=False)
    segments = _drain(nav, Pose(5.0, 5.0, 1.0))
    assert len(segments) == 28
    driven = [s for s in segments if s.command is not None]
    assert len(driven) == 16  # 14 translations + the 2 corner turns
    assert sum(s.arrives for s in segments) == 14


def test_feedback_replans_from_the_measured_pose() -> None:
    path = WaypointPath("two", (Point(0, 0), Point(1, 0)), 0.0)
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
    path = WaypointPath("two", (Point(0, 0), Point(1, 0)), 0.0)
    params = KinematicParams(1.1, 0.9, 1.0, 1.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=True)
    nav.next_segment(Pose(0.0, 0.0, 0.0), params)
    translation = nav.next_segment(Pose(0.0, 0.0, 0.0), params)
    assert translation is not None and translation.command is not None
    achieved = body_velocity(translation.command.wheels, X80PRO, params)
    assert achieved.linear == pytest.approx(0.5)
    assert achieved.angular == pytest.approx(0.0, abs=1e-12)


def test_saturated_commands_take_longer_for_the_same_leg() -> None:
    path = WaypointPath("two", (Point(0, 0), Point(3, 0)), 0.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=False, linear_speed=1.5)
    segments = _drain(nav, Pose(0, 0, 0))
    command = segments[-1].command
    assert command is not None
    assert command.wheels.largest == pytest.approx(X80PRO.max_wheel_speed)
    distance = body_velocity(command.wheels, X80PRO).linear * command.duration
    assert distance == pytest.approx(3.0)


def test_small_rotations_below_the_threshold_are_not_driven() -> None:
    path = WaypointPath("two", (Point(0, 0), Point(1, 0)), 0.0)
    nav = TurnAndGoNavigator(path, X80PRO, replan=True, min_rotation=math.radians(1))
    rotation = nav.next_segment(Pose(0.0, 0.0, math.radians(0.5)), NOMINAL)
    assert rotation is not None and rotation.command is None


any_param = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@given(
    any_param,
    any_param,
    any_param,
    any_param,
    st.floats(-3.0, 3.0),
    st.floats(-3.0, 3.0),
    st.floats(-4.0, 4.0),
)
def test_guarded_commands_are_always_finite_and_within_the_limit(
    alpha: float, beta: float, gamma: float, psi: float, x: float, y: float, theta: float
) -> None:
    params = KinematicParams(alpha, beta, gamma, psi)
    nav = TurnAndGoNavigator(thesis_path(), X80PRO, replan=True)
    for _ in range(2):
        segment = nav.next_segment(Pose(x, y, theta), params)
        assert segment is not None
        assert segment.fallback is not plausible(params)
        if segment.command is not None:
            wheels = segment.command.wheels
            assert math.isfinite(wheels.right) and math.isfinite(wheels.left)
            assert wheels.largest <= X80PRO.max_wheel_speed * (1 + 1e-12)
            assert math.isfinite(segment.command.duration)


@given(
    st.floats(0.5, 1.5),
    st.floats(0.5, 1.5),
    st.floats(0.5, 1.5),
    st.floats(0.5, 1.5),
    st.floats(-2.0, 2.0),
    st.floats(-8.0, 8.0),
)
def test_saturated_commands_keep_the_wheel_speed_ratio(
    alpha: float, beta: float, gamma: float, psi: float, v: float, w: float
) -> None:
    params = KinematicParams(alpha, beta, gamma, psi)
    wanted = SpeedCommand(SegmentKind.TRANSLATION, BodyVelocity(v, w), 1.0, 1)
    command = drive_command(wanted, X80PRO, params)
    assert command is not None
    ideal = wheel_speeds(BodyVelocity(v, w), X80PRO, params)
    assert command.wheels.largest <= X80PRO.max_wheel_speed * (1 + 1e-12)
    assert command.wheels.right * ideal.left == pytest.approx(command.wheels.left * ideal.right, abs=1e-9)
    # The same angle and distance: speeds times duration are kept.
    assert command.wheels.right * command.duration == pytest.approx(ideal.right * 1.0, rel=1e-9, abs=1e-12)


def test_plausibility() -> None:
    assert plausible(KinematicParams.nominal())
    assert not plausible(KinematicParams(1.0, 1.0, 1.0, 1.6))
    assert not plausible(KinematicParams(1.0, 1.0, 0.0, 0.0))
