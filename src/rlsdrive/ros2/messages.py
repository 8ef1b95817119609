"""ROS 2 messages made from rlsdrive's values: rosbags' own message classes, filled, never CDR by hand.

One `Messages` per bag: it holds the type store (ROS 2 Jazzy's: the types
used here are the same in Humble, field for field) and makes each message
with its header, its frame and its covariance as the message's own
documentation says. Times are in ns since 1970; headings in rad (REP 103),
going out as quaternions about z (`rlsdrive.frames`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from rosbags.typesys import Stores, get_typestore

from rlsdrive import frames

__all__ = [
    "BOOL",
    "FLOAT_ARRAY",
    "IMU",
    "JOINT_STATE",
    "ODOMETRY",
    "POINT_STAMPED",
    "POSE_STAMPED",
    "POSE_WITH_COVARIANCE",
    "STORE",
    "TF",
    "TWIST_STAMPED",
    "UNKNOWN",
    "Messages",
    "Planar",
]

STORE = Stores.ROS2_JAZZY
"""The message definitions the bags carry (Jazzy, the LTS distribution; Humble's are the same for these)."""

TF = "tf2_msgs/msg/TFMessage"
ODOMETRY = "nav_msgs/msg/Odometry"
JOINT_STATE = "sensor_msgs/msg/JointState"
IMU = "sensor_msgs/msg/Imu"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
POSE_WITH_COVARIANCE = "geometry_msgs/msg/PoseWithCovarianceStamped"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
FLOAT_ARRAY = "std_msgs/msg/Float64MultiArray"
POINT_STAMPED = "geometry_msgs/msg/PointStamped"
BOOL = "std_msgs/msg/Bool"

UNKNOWN = -1.0
"""A covariance's first element when the covariance is unknown (sensor_msgs/Imu's convention)."""

Planar = tuple[float, float, float]
"""A planar pose or transform: x, y in m, heading in rad."""


def unknown_covariance(size: int) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Return a `size` x `size` covariance (flat, row-major) marked unknown: -1 first, zeros after."""
    covariance = np.zeros(size * size, dtype=np.float64)
    covariance[0] = UNKNOWN
    return covariance


def diagonal(values: Sequence[float]) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Return the flat, row-major covariance with `values` on its diagonal (variances, in their units)."""
    return np.diag(np.asarray(values, dtype=np.float64)).reshape(-1)


class Messages:
    """Makes the messages of one bag (the type store's classes, Jazzy's definitions)."""

    def __init__(self) -> None:
        self.store = get_typestore(STORE)
        self._types = self.store.types

    def serialize(self, message: object, msgtype: str) -> bytes:
        """Return `message` in CDR (rosbags' serializer)."""
        return bytes(self.store.serialize_cdr(message, msgtype))

    def header(self, ns: int, frame: str) -> Any:
        """Return a std_msgs/Header at `ns` (ns since 1970) in `frame`."""
        sec, nanosec = divmod(ns, 1_000_000_000)
        time = self._types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)
        return self._types["std_msgs/msg/Header"](stamp=time, frame_id=frame)

    def _quaternion(self, theta: float) -> Any:
        x, y, z, w = frames.quaternion_from_yaw(theta)
        return self._types["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)

    def pose(self, pose: Planar) -> Any:
        """Return a geometry_msgs/Pose on the floor (z = 0)."""
        point = self._types["geometry_msgs/msg/Point"](x=pose[0], y=pose[1], z=0.0)
        return self._types["geometry_msgs/msg/Pose"](position=point, orientation=self._quaternion(pose[2]))

    def transform(self, ns: int, parent: str, child: str, pose: Planar) -> Any:
        """Return a geometry_msgs/TransformStamped: `child` in `parent`."""
        translation = self._types["geometry_msgs/msg/Vector3"](x=pose[0], y=pose[1], z=0.0)
        transform = self._types["geometry_msgs/msg/Transform"](
            translation=translation, rotation=self._quaternion(pose[2])
        )
        return self._types["geometry_msgs/msg/TransformStamped"](
            header=self.header(ns, parent), child_frame_id=child, transform=transform
        )

    def tf(self, transforms: Sequence[Any]) -> Any:
        """Return a tf2_msgs/TFMessage of `transforms`."""
        return self._types[TF](transforms=list(transforms))

    def _twist(self, linear: float, angular: float) -> Any:
        vector = self._types["geometry_msgs/msg/Vector3"]
        return self._types["geometry_msgs/msg/Twist"](
            linear=vector(x=linear, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=angular)
        )

    def twist_stamped(self, ns: int, linear: float, angular: float) -> Any:
        """Return a geometry_msgs/TwistStamped in `BASE_LINK`: `linear` m/s forward, `angular` rad/s CCW."""
        return self._types[TWIST_STAMPED](
            header=self.header(ns, frames.BASE_LINK), twist=self._twist(linear, angular)
        )

    def odometry(self, ns: int, pose: Planar, linear: float, angular: float) -> Any:
        """Return a nav_msgs/Odometry: `BASE_LINK` in `ODOM`, twist in `BASE_LINK`, covariances unknown."""
        pose_part = self._types["geometry_msgs/msg/PoseWithCovariance"](
            pose=self.pose(pose), covariance=unknown_covariance(6)
        )
        twist_part = self._types["geometry_msgs/msg/TwistWithCovariance"](
            twist=self._twist(linear, angular), covariance=unknown_covariance(6)
        )
        return self._types[ODOMETRY](
            header=self.header(ns, frames.ODOM),
            child_frame_id=frames.BASE_LINK,
            pose=pose_part,
            twist=twist_part,
        )

    def pose_with_covariance(self, ns: int, frame: str, pose: Planar, covariance: Any) -> Any:
        """Return a geometry_msgs/PoseWithCovarianceStamped (`covariance`: 6 x 6, x y z roll pitch yaw)."""
        inner = self._types["geometry_msgs/msg/PoseWithCovariance"](
            pose=self.pose(pose), covariance=covariance
        )
        return self._types[POSE_WITH_COVARIANCE](header=self.header(ns, frame), pose=inner)

    def pose_stamped(self, ns: int, frame: str, pose: Planar) -> Any:
        """Return a geometry_msgs/PoseStamped."""
        return self._types[POSE_STAMPED](header=self.header(ns, frame), pose=self.pose(pose))

    def point_stamped(self, ns: int, frame: str, x: float, y: float) -> Any:
        """Return a geometry_msgs/PointStamped on the floor (z = 0)."""
        point = self._types["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
        return self._types[POINT_STAMPED](header=self.header(ns, frame), point=point)

    def boolean(self, value: bool) -> Any:
        """Return a std_msgs/Bool."""
        return self._types[BOOL](data=value)

    def imu(self, ns: int, theta: float, variance: float | None) -> Any:
        """Return a sensor_msgs/Imu with an orientation alone (a compass's heading `theta`, rad).

        Its orientation covariance is `variance` (rad^2) about z where known
        (roll and pitch: 0, the robot on a flat floor), else unknown (-1
        first); the angular velocity and acceleration are not measured: -1
        first, as the message says.
        """
        vector = self._types["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        orientation = unknown_covariance(3) if variance is None else diagonal((0.0, 0.0, variance))
        return self._types[IMU](
            header=self.header(ns, frames.IMU_LINK),
            orientation=self._quaternion(theta),
            orientation_covariance=orientation,
            angular_velocity=vector,
            angular_velocity_covariance=unknown_covariance(3),
            linear_acceleration=vector,
            linear_acceleration_covariance=unknown_covariance(3),
        )

    def joint_state(self, ns: int, names: Sequence[str], positions: Sequence[float]) -> Any:
        """Return a sensor_msgs/JointState of wheel angles (rad); velocity and effort left empty."""
        empty = np.zeros(0, dtype=np.float64)
        return self._types[JOINT_STATE](
            header=self.header(ns, frames.BASE_LINK),
            name=list(names),
            position=np.asarray(positions, dtype=np.float64),
            velocity=empty,
            effort=empty,
        )

    def float_array(self, label: str, values: Sequence[float]) -> Any:
        """Return a std_msgs/Float64MultiArray of one dimension labelled `label` (the values' names)."""
        dimension = self._types["std_msgs/msg/MultiArrayDimension"](
            label=label, size=len(values), stride=len(values)
        )
        layout = self._types["std_msgs/msg/MultiArrayLayout"](dim=[dimension], data_offset=0)
        return self._types[FLOAT_ARRAY](layout=layout, data=np.asarray(values, dtype=np.float64))
