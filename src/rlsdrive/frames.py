"""REP 105's frames and REP 103's axes, for everything that leaves rlsdrive for ROS tools.

rlsdrive's world is REP 103's already (x forward at heading 0, y to the
left, heading counter-clockwise from +x, SPEC.md section 1). What leaves it
for a ROS tool — a rosbag2, an MCAP file, a DDS topic — names REP 105's
frames: the localizer's pose is ``base_link`` in ``map``, the wheel odometry
``base_link`` in ``odom`` (continuous, drifting), and ``map -> odom`` is the
transform between the two; the simulator's truth is ``truth`` under ``map``
(a frame of its own, so that no ROS tool mistakes it for a measurement).

A heading goes out as a unit quaternion about z, a time as ROS's
``builtin_interfaces/Time`` (whole seconds and nanoseconds, the seconds in
32 bits).
"""

from __future__ import annotations

import math
from datetime import datetime
from enum import StrEnum

from rlsdrive import checks

__all__ = [
    "BASE_LINK",
    "IMU_LINK",
    "LEFT_WHEEL_JOINT",
    "MAP",
    "ODOM",
    "RIGHT_WHEEL_JOINT",
    "TRUTH",
    "Topic",
    "compose",
    "epoch_seconds",
    "inverse",
    "quaternion_from_yaw",
    "stamp",
    "yaw_from_quaternion",
]

MAP = "map"
"""The fixed world frame of the absolute poses (the beacons', the localizer's)."""
ODOM = "odom"
"""The wheel odometry's frame: continuous, drifting from `MAP`."""
BASE_LINK = "base_link"
"""The robot: between its wheels, x forward, z up."""
TRUTH = "truth"
"""The simulator's true pose of the robot, a child of `MAP` (no real robot has it)."""
IMU_LINK = "imu_link"
"""The compass's frame: at `BASE_LINK`, its axes (a fixed transform on ``/tf_static``)."""
RIGHT_WHEEL_JOINT = "right_wheel_joint"
"""The right wheel's joint name where the user gives none (diff_drive_controller's right_wheel_names)."""
LEFT_WHEEL_JOINT = "left_wheel_joint"
"""The left wheel's joint name where the user gives none."""


class Topic(StrEnum):
    """The ROS topics rlsdrive publishes and reads where the user names none: what a ros2_control
    robot with a positioning system and a compass publishes (docs/ros2.md)."""

    CMD_VEL = "/cmd_vel"
    JOINT_STATES = "/joint_states"
    ODOM = "/odom"
    BEACONS = "/beacons/pose"
    IMU = "/imu"
    TF = "/tf"
    TF_STATIC = "/tf_static"
    TRUTH_POSE = "/truth/pose"
    CLOCK = "/clock"
    LOOKAHEAD_POINT = "/lookahead_point"
    """The tracker's lookahead point (Nav2's regulated pure pursuit publishes its carrot by this name)."""
    ROTATING = "/rotating"
    """Whether the tracker turns on the spot (Nav2 publishes no such topic; its name here)."""


_STAMP_LIMIT = 2.0**32
"""builtin_interfaces/Time keeps its seconds in 32 bits (none before 1970 here)."""


def quaternion_from_yaw(theta: float) -> tuple[float, float, float, float]:
    """Return (x, y, z, w), the rotation by `theta` (rad) about z.

    >>> [round(v, 6) for v in quaternion_from_yaw(math.pi / 2)]
    [0.0, 0.0, 0.707107, 0.707107]
    """
    checks.finite("quaternion_from_yaw", "theta", theta, "rad")
    half = 0.5 * theta
    return (0.0, 0.0, math.sin(half), math.cos(half))


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Return the heading (rad, in (-pi, pi]) of the rotation (x, y, z, w): its angle about z.

    A rotation with roll or pitch (a robot on a slope, an IMU) gives the yaw of
    its z-y-x Euler angles, REP 103's convention. A quaternion of zero norm is
    refused.

    >>> round(yaw_from_quaternion(*quaternion_from_yaw(-2.0)), 12)
    -2.0
    """
    if not all(math.isfinite(v) for v in (x, y, z, w)) or x * x + y * y + z * z + w * w == 0.0:
        raise ValueError(f"orientation must be a finite non-zero quaternion, got {(x, y, z, w)!r}")
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def stamp(seconds: float) -> tuple[int, int]:
    """Return (sec, nanosec) of a time in seconds since 1970, as builtin_interfaces/Time holds it.

    >>> stamp(1.25)
    (1, 250000000)
    """
    checks.finite("stamp", "seconds", seconds, "s")
    nanoseconds = round(seconds * 1e9)
    if not 0 <= nanoseconds < _STAMP_LIMIT * 1e9:
        raise ValueError(f"time must be within [0, 2**32) s to be a ROS stamp, got {seconds!r} s")
    sec, nanosec = divmod(nanoseconds, 1_000_000_000)
    return int(sec), int(nanosec)


def compose(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    """Return the planar transform a * b: `b` (x, y in m, heading in rad) expressed in `a`'s parent frame.

    >>> [round(v, 9) for v in compose((1.0, 0.0, math.pi / 2), (1.0, 0.0, 0.0))]
    [1.0, 1.0, 1.570796327]
    """
    x, y, theta = a
    c, s = math.cos(theta), math.sin(theta)
    return (x + c * b[0] - s * b[1], y + s * b[0] + c * b[1], theta + b[2])


def inverse(a: tuple[float, float, float]) -> tuple[float, float, float]:
    """Return the planar transform that undoes `a` (x, y in m, heading in rad).

    >>> [round(v, 9) + 0.0 for v in compose((1.0, 2.0, 0.5), inverse((1.0, 2.0, 0.5)))]
    [0.0, 0.0, 0.0]
    """
    x, y, theta = a
    c, s = math.cos(theta), math.sin(theta)
    return (-c * x - s * y, s * x - c * y, -theta)


def epoch_seconds(started_at: str) -> float:
    """Return an ISO 8601 time (a run record's ``started_at``) in s since 1970; 0 for text that is none.

    A naive time is the local time, as Python reads it. A time before 1970 or
    from 2106 on (year 1, year 9999) has no ROS stamp, and is refused.

    >>> epoch_seconds("1970-01-01T00:00:10+00:00"), epoch_seconds("unknown")
    (10.0, 0.0)
    """
    try:
        moment = datetime.fromisoformat(started_at)
    except ValueError:
        return 0.0
    try:
        seconds = moment.timestamp()
    except (ValueError, OverflowError, OSError):  # beyond the platform's time (year 1, naive)
        seconds = -1.0
    if not 0.0 <= seconds < _STAMP_LIMIT:
        raise ValueError(f"started_at {started_at!r} is outside the times a ROS stamp holds (1970 to 2106)")
    return seconds
