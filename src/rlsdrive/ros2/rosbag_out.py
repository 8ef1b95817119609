"""A run record as a rosbag2 (docs/ros2-export.md): REP 105's frames, what was measured, what commanded.

The record keeps the localizer's poses (at every waypoint, segment end and,
while tracking, every 20 Hz control tick), the commanded wheel speeds of each
segment (each tracking window's mean), the estimates and, in simulation, the
truth. It keeps no encoder reading: the encoders the filters read never reach
it. So a record's bag has no ``/joint_states``; the commands go on
``/cmd_vel``, and ``/odom`` is the commands integrated with the nominal model
(diff_drive_controller's ``open_loop: true`` odometry), not a measurement.

========================  ==========================================  ========================================
topic                     type                                        when, what
========================  ==========================================  ========================================
``/tf_static``            tf2_msgs/TFMessage                          once: ``base_link -> imu_link`` (0)
``/tf``                   tf2_msgs/TFMessage                          every pose: ``map -> odom``,
                                                                      ``odom -> base_link``, ``map -> truth``
``/odom``                 nav_msgs/Odometry                           every pose: the open-loop odometry;
                                                                      covariances unknown (-1 first)
``/cmd_vel``              geometry_msgs/TwistStamped                  every segment's start, and 0 at its stop
``/localizer/pose``       geometry_msgs/PoseWithCovarianceStamped     every pose: the localizer's, in ``map``;
                                                                      covariance unknown (-1 first)
``/beacons/pose``         geometry_msgs/PoseWithCovarianceStamped     with the raw localizer only (its pose is
                                                                      the reading): the position, x, y
                                                                      variances the record's noise model
``/imu``                  sensor_msgs/Imu                             the same: the compass heading alone
``/estimate``             std_msgs/Float64MultiArray                  every segment with an estimate:
                                                                      alpha, beta, gamma, psi
``/truth/pose``           geometry_msgs/PoseStamped                   simulation: every true pose, in ``map``
``/truth/params``         std_msgs/Float64MultiArray                  simulation: every segment end
``/lookahead_point``      geometry_msgs/PointStamped                  every tracking tick with one: the
                                                                      tracker's lookahead point, in ``map``
                                                                      (pursuit's carrot; Nav2's name)
``/rotating``             std_msgs/Bool                               every tracking tick: whether the
                                                                      tracker turned on the spot
========================  ==========================================  ========================================

Times: the record's ``started_at`` plus the record's time, as ROS stamps
(log time = header stamp).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

from rlsdrive import frames
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose
from rlsdrive.frames import Topic
from rlsdrive.report.timeline import commanded_twists, open_loop_odometry, poses_in_time
from rlsdrive.ros2.bag_writer import BagMessage, BagStorage, write_bag
from rlsdrive.ros2.messages import (
    BOOL,
    FLOAT_ARRAY,
    IMU,
    ODOMETRY,
    POINT_STAMPED,
    POSE_STAMPED,
    POSE_WITH_COVARIANCE,
    TF,
    TWIST_STAMPED,
    Messages,
    Planar,
    diagonal,
    unknown_covariance,
)
from rlsdrive.run.record import RunRecord
from rlsdrive.settings import Localization

__all__ = ["PARAMS_LABEL", "UNMEASURED", "RecordClock", "RosbagRangeError", "write_rosbag"]

PARAMS_LABEL = "alpha,beta,gamma,psi"
"""The one dimension's label of ``/estimate`` and ``/truth/params``: the values' names, in order."""

UNMEASURED = 1e9
"""The variance of what a pose sensor does not measure (the beacons' z and orientation), in its unit^2."""


_END_NS = 2**32 * 1_000_000_000
"""The first time past what a ROS stamp holds (its seconds are 32 bits: 2106-02-07), in ns."""


class RosbagRangeError(ValueError):
    """A record whose times a ROS stamp cannot hold; the message names the field."""


def _planar(pose: Pose) -> Planar:
    return (pose.x, pose.y, pose.theta)


class RecordClock:
    """The record's times as ns since 1970: ``started_at`` (to the microsecond) plus the time, checked."""

    def __init__(self, record: RunRecord) -> None:
        self._started_at = record.header.started_at
        try:
            self._start = round(frames.epoch_seconds(self._started_at) * 1e6) * 1000
        except ValueError as error:
            raise RosbagRangeError(str(error)) from None

    def ns(self, t: float, where: str) -> int:
        """Return `t` (s after the start) in ns since 1970, or refuse it naming `where`."""
        offset = t * 1e9
        if not (math.isfinite(offset) and 0 <= self._start + round(offset) < _END_NS):
            raise RosbagRangeError(
                f"{where}, {t!r} s after started_at {self._started_at!r}, is outside the times a ROS "
                "stamp holds (1970 to 2106)"
            )
        return self._start + round(offset)


def _pose_messages(record: RunRecord, m: Messages, clock: RecordClock) -> Iterator[BagMessage]:
    """Yield the poses' messages: the TF tree, the odometry, the localizer's, the sensors' and the truth's."""
    moments = poses_in_time(record)
    odometry = open_loop_odometry(moments, commanded_twists(record))
    commands = iter([*commanded_twists(record), (math.inf, BodyVelocity(0.0, 0.0))])
    twist, upcoming = BodyVelocity(0.0, 0.0), next(commands)
    ekf = record.header.config.localizer.ekf
    raw = record.header.config.localizer.localization is Localization.RAW
    beacons = diagonal(
        (ekf.position_sigma**2, ekf.position_sigma**2, UNMEASURED, UNMEASURED, UNMEASURED, UNMEASURED)
    )
    for moment, odom in zip(moments, odometry, strict=True):
        ns = clock.ns(moment.time, "a pose's time")
        while upcoming[0] <= moment.time:
            twist, upcoming = upcoming[1], next(commands)
        measured = _planar(moment.measured)
        transforms = [
            m.transform(ns, frames.MAP, frames.ODOM, frames.compose(measured, frames.inverse(odom))),
            m.transform(ns, frames.ODOM, frames.BASE_LINK, odom),
        ]
        if moment.true is not None:
            transforms.append(m.transform(ns, frames.MAP, frames.TRUTH, _planar(moment.true)))
        yield BagMessage(Topic.TF, TF, ns, m.tf(transforms))
        yield BagMessage(Topic.ODOM, ODOMETRY, ns, m.odometry(ns, odom, twist.linear, twist.angular))
        pose = m.pose_with_covariance(ns, frames.MAP, measured, unknown_covariance(6))
        yield BagMessage("/localizer/pose", POSE_WITH_COVARIANCE, ns, pose)
        if raw:
            position = (measured[0], measured[1], 0.0)
            beacon = m.pose_with_covariance(ns, frames.MAP, position, beacons)
            yield BagMessage(Topic.BEACONS, POSE_WITH_COVARIANCE, ns, beacon)
            yield BagMessage(Topic.IMU, IMU, ns, m.imu(ns, measured[2], ekf.heading_sigma**2))
        if moment.true is not None:
            yield BagMessage(
                Topic.TRUTH_POSE, POSE_STAMPED, ns, m.pose_stamped(ns, frames.MAP, _planar(moment.true))
            )


def _params(params: KinematicParams) -> tuple[float, float, float, float]:
    return (params.alpha, params.beta, params.gamma, params.psi)


def _segment_messages(record: RunRecord, m: Messages, clock: RecordClock) -> Iterator[BagMessage]:
    """Yield the commands on ``/cmd_vel``, the estimates and the true parameters."""
    for t, twist in commanded_twists(record):
        ns = clock.ns(t, "a command's time")
        yield BagMessage(Topic.CMD_VEL, TWIST_STAMPED, ns, m.twist_stamped(ns, twist.linear, twist.angular))
    for s in record.segments:
        ns = clock.ns(s.t_end, f"segment {s.index}'s t_end")
        if s.estimate is not None:
            yield BagMessage("/estimate", FLOAT_ARRAY, ns, m.float_array(PARAMS_LABEL, _params(s.estimate)))
        if s.true_params is not None:
            yield BagMessage(
                "/truth/params", FLOAT_ARRAY, ns, m.float_array(PARAMS_LABEL, _params(s.true_params))
            )


def _tracker_messages(record: RunRecord, m: Messages, clock: RecordClock) -> Iterator[BagMessage]:
    """Yield the tracking ticks' lookahead points and rotating flags."""
    for s in record.segments:
        for tick in s.track:
            ns = clock.ns(tick.time, f"a tracking tick of segment {s.index}")
            if tick.lookahead is not None:
                point = m.point_stamped(ns, frames.MAP, tick.lookahead.x, tick.lookahead.y)
                yield BagMessage(Topic.LOOKAHEAD_POINT, POINT_STAMPED, ns, point)
            yield BagMessage(Topic.ROTATING, BOOL, ns, m.boolean(tick.rotating))


def write_rosbag(
    record: RunRecord, folder: Path, storage: BagStorage | str = BagStorage.SQLITE3
) -> dict[str, int]:
    """Write `record` as a rosbag2 in `folder` (new, or an empty folder); return the count per topic.

    Raises
    ------
    RosbagRangeError
        Before anything is written: a time of the record no ROS stamp holds.
    ValueError
        `folder` exists and is not an empty folder.
    """
    clock = RecordClock(record)
    m = Messages()
    first = clock.ns(record.waypoints[0].time if record.waypoints else 0.0, "the first waypoint's time")
    identity = (0.0, 0.0, 0.0)
    static = m.tf([m.transform(first, frames.BASE_LINK, frames.IMU_LINK, identity)])
    out = [BagMessage(Topic.TF_STATIC, TF, first, static)]
    out += _pose_messages(record, m, clock)
    out += _segment_messages(record, m, clock)
    out += _tracker_messages(record, m, clock)
    out.sort(key=lambda o: o.ns)
    return write_bag(folder, BagStorage(storage), out)
