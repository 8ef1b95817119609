import math
import sys

import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from rlsdrive.datatypes import (
    X80PRO,
    BodyVelocity,
    KinematicParams,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.kinematics import (
    SingularKinematicsError,
    body_velocity,
    integrate_pose,
    saturate,
    wheel_speeds,
)

r, b = X80PRO.wheel_radius, X80PRO.wheel_separation
param = st.floats(min_value=0.5, max_value=1.5)
speed = st.floats(min_value=-10.0, max_value=10.0)


def test_equal_wheel_speeds_drive_straight() -> None:
    v = body_velocity(WheelSpeeds(4.0, 4.0), X80PRO)
    assert v.linear == pytest.approx(4.0 * r)
    assert v.angular == 0.0


def test_opposite_wheel_speeds_rotate_in_place() -> None:
    v = body_velocity(WheelSpeeds(2.0, -2.0), X80PRO)
    assert v.linear == 0.0
    assert v.angular == pytest.approx(2.0 * 2.0 * r / b)  # CCW: right wheel forward


def test_improved_model_scales_each_wheel() -> None:
    p = KinematicParams(1.1, 0.9, 1.2, 0.8)
    v = body_velocity(WheelSpeeds(3.0, 5.0), X80PRO, p)
    assert v.linear == pytest.approx(r / 2 * (1.1 * 3.0 + 0.9 * 5.0))
    assert v.angular == pytest.approx(r / b * (1.2 * 3.0 - 0.8 * 5.0))


def test_separate_radii_enter_their_own_wheel() -> None:
    g = RobotGeometry(0.10, 0.05, 0.3, 20.0, 3.0)
    v = body_velocity(WheelSpeeds(1.0, 1.0), g)
    assert v.linear == pytest.approx(0.075)
    assert v.angular == pytest.approx(0.05 / 0.3)


def test_inverse_matches_the_seed_closed_form() -> None:
    p = KinematicParams(1.05, 0.97, 0.93, 1.02)
    v, w = 0.4, 0.7
    d = p.alpha * p.psi + p.beta * p.gamma
    wheels = wheel_speeds(BodyVelocity(v, w), X80PRO, p)
    assert wheels.right == pytest.approx((2 * v * p.psi + p.beta * b * w) / (r * d))  # eq. 3.27
    assert wheels.left == pytest.approx((2 * v * p.gamma - p.alpha * b * w) / (r * d))  # eq. 3.28


@given(param, param, param, param, speed, speed)
def test_inverse_after_forward_is_identity(
    alpha: float, beta: float, gamma: float, psi: float, right: float, left: float
) -> None:
    p = KinematicParams(alpha, beta, gamma, psi)
    wheels = WheelSpeeds(right, left)
    again = wheel_speeds(body_velocity(wheels, X80PRO, p), X80PRO, p)
    assert again.right == pytest.approx(right, abs=1e-9)
    assert again.left == pytest.approx(left, abs=1e-9)


def test_singular_inverse_is_reported() -> None:
    with pytest.raises(SingularKinematicsError, match="singular"):
        wheel_speeds(BodyVelocity(0.5, 0.0), X80PRO, KinematicParams(1.0, 1.0, 1.0, -1.0))
    with pytest.raises(SingularKinematicsError):
        wheel_speeds(BodyVelocity(0.5, 0.0), X80PRO, KinematicParams(0.0, 0.0, 0.0, 0.0))


@given(speed, speed, st.floats(min_value=0.1, max_value=5.0))
def test_saturation_keeps_limit_and_curvature(right: float, left: float, limit: float) -> None:
    assume(max(abs(right), abs(left)) > 1e-6)
    out = saturate(WheelSpeeds(right, left), limit)
    assert out.largest <= limit + 1e-12
    # Same ratio of wheel speeds = same curvature V / thetadot.
    assert out.right * left == pytest.approx(out.left * right, abs=1e-9)
    if max(abs(right), abs(left)) <= limit:
        assert out == WheelSpeeds(right, left)


def test_saturation_at_the_x80pro_top_speed() -> None:
    out = saturate(WheelSpeeds(20.0, 10.0), X80PRO.max_wheel_speed)
    assert out.right == pytest.approx(X80PRO.max_wheel_speed)
    assert out.left == pytest.approx(X80PRO.max_wheel_speed / 2)


def test_straight_line_integration() -> None:
    pose = integrate_pose(Pose(1.0, 2.0, math.pi / 2), BodyVelocity(0.5, 0.0), 2.0)
    assert (pose.x, pose.y, pose.theta) == pytest.approx((1.0, 3.0, math.pi / 2))


def test_in_place_rotation_keeps_position() -> None:
    pose = integrate_pose(Pose(1.0, 2.0, 0.0), BodyVelocity(0.0, math.pi), 0.5)
    assert (pose.x, pose.y) == (1.0, 2.0)
    assert pose.theta == pytest.approx(math.pi / 2)


def test_arc_integration_is_exact() -> None:
    # Quarter circle of radius 1 m, CCW, from the origin heading +x: ends at (1, 1) heading +y.
    pose = integrate_pose(Pose(0.0, 0.0, 0.0), BodyVelocity(math.pi / 2, math.pi / 2), 1.0)
    assert (pose.x, pose.y, pose.theta) == pytest.approx((1.0, 1.0, math.pi / 2), abs=1e-12)


@given(
    st.floats(min_value=-1.0, max_value=1.0),
    st.floats(min_value=-3.0, max_value=3.0),
    st.floats(min_value=0.0, max_value=2.0),
    st.floats(min_value=0.0, max_value=2.0),
)
def test_integration_composes(v: float, w: float, t1: float, t2: float) -> None:
    start = Pose(0.3, -0.2, 0.4)
    velocity = BodyVelocity(v, w)
    once = integrate_pose(start, velocity, t1 + t2)
    twice = integrate_pose(integrate_pose(start, velocity, t1), velocity, t2)
    # The exact arc, (sin(theta + w t) - sin(theta)) V / w, loses eps V / |w| to cancellation just
    # above the small-turn threshold (w t = 1e-9 rad: 2e-7 m): the bound the composition is held to.
    rounding = 0.0 if w == 0.0 else 8.0 * sys.float_info.epsilon * abs(v) / abs(w)
    assert (twice.x, twice.y) == pytest.approx((once.x, once.y), abs=1e-9 + rounding)
    assert math.cos(twice.theta - once.theta) == pytest.approx(1.0, abs=1e-12)


def test_full_circle_returns_to_start() -> None:
    pose = integrate_pose(Pose(0.0, 0.0, 0.0), BodyVelocity(0.5, 1.0), 2 * math.pi)
    assert (pose.x, pose.y) == pytest.approx((0.0, 0.0), abs=1e-12)
