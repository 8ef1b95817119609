"""Reference poses S_pos and the rotate-then-translate command series C_vit.

Hypothesis 2 of the thesis (SPEC §4): the robot moves along straight lines and
turns in place at the waypoints. The reference pose at waypoint i is the
waypoint with the heading of the segment that arrives there; the start heading
is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache

from rlsdrive import checks
from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import BodyVelocity, Point, Pose
from rlsdrive.paths.waypoints import WaypointPath
from rlsdrive.values import Frozen

__all__ = [
    "THESIS_ANGULAR_SPEED",
    "THESIS_LINEAR_SPEED",
    "SegmentKind",
    "SpeedCommand",
    "command_series",
    "plan_leg",
    "reference_poses",
]

# The thesis's experimental speeds (table 4.1).
THESIS_LINEAR_SPEED = 0.5  # m/s
THESIS_ANGULAR_SPEED = math.pi  # rad/s


class SegmentKind(StrEnum):
    """The two motions of the turn-and-go scheme, and a window of continuous tracking."""

    ROTATION = "rotation"
    TRANSLATION = "translation"
    TRACKING = "tracking"


@dataclass(frozen=True, slots=True)
class SpeedCommand(Frozen):
    """One element (V_i, thetadot_i, dt_i) of the command series C_vit (eq. 3.10).

    Attributes
    ----------
    kind : SegmentKind
        Rotation in place or straight translation.
    velocity : BodyVelocity
        Wanted V (m/s) and thetadot (rad/s).
    duration : float
        dt_i in s (>= 0; 0 for a rotation by a zero angle).
    target : int
        Index of the waypoint this leg heads to.
    """

    kind: SegmentKind
    velocity: BodyVelocity
    duration: float
    target: int

    def __post_init__(self) -> None:
        checks.non_negative("SpeedCommand", "duration", self.duration, "s")


def plan_leg(
    pose: Pose,
    target: Point,
    target_index: int,
    linear_speed: float = THESIS_LINEAR_SPEED,
    angular_speed: float = THESIS_ANGULAR_SPEED,
    reversible: bool = False,
) -> tuple[SpeedCommand, SpeedCommand]:
    """Rotate in place towards `target`, then translate to it.

    Parameters
    ----------
    pose : Pose
        Where the robot is (or is believed to be).
    target : Point
        The next waypoint, in m.
    target_index : int
        Its index in the path.
    linear_speed : float
        V_ref, in m/s (> 0).
    angular_speed : float
        |thetadot_ref|, in rad/s (> 0).
    reversible : bool
        Drive backwards, rotating by less than a quarter turn, when the
        target is behind the robot (a corrective move a few cm long).

    Returns
    -------
    (SpeedCommand, SpeedCommand)
        The rotation (duration |angle| / thetadot_ref) and the translation
        (duration distance / V_ref).
    """
    if not (linear_speed > 0.0 and math.isfinite(linear_speed)):
        raise ValueError(f"linear_speed must be > 0, got {linear_speed!r} m/s")
    if not (angular_speed > 0.0 and math.isfinite(angular_speed)):
        raise ValueError(f"angular_speed must be > 0, got {angular_speed!r} rad/s")
    here = pose.point
    angle = angle_diff(here.bearing_to(target), pose.theta)
    direction = 1.0
    if reversible and abs(angle) > 0.5 * math.pi:
        angle, direction = angle_diff(here.bearing_to(target) + math.pi, pose.theta), -1.0
    distance = here.distance_to(target)
    rotation = SpeedCommand(
        SegmentKind.ROTATION,
        BodyVelocity(0.0, math.copysign(angular_speed, angle) if angle != 0.0 else 0.0),
        abs(angle) / angular_speed,
        target_index,
    )
    translation = SpeedCommand(
        SegmentKind.TRANSLATION,
        BodyVelocity(direction * linear_speed, 0.0),
        distance / linear_speed,
        target_index,
    )
    return rotation, translation


@lru_cache(maxsize=64)
def reference_poses(path: WaypointPath) -> tuple[Pose, ...]:
    """Return the reference pose series S_pos (eq. 3.9).

    Pose 0 is (p_0, theta_0); pose i >= 1 is p_i with the heading of the
    segment p_{i-1} -> p_i. (Remembered per path: every run's metrics and rows read it.)
    """
    first = path.waypoints[0]
    poses = [Pose(first.x, first.y, path.start_heading)]
    for previous, current in zip(path.waypoints, path.waypoints[1:], strict=False):
        poses.append(Pose(current.x, current.y, previous.bearing_to(current)))
    return tuple(poses)


def command_series(
    path: WaypointPath,
    linear_speed: float = THESIS_LINEAR_SPEED,
    angular_speed: float = THESIS_ANGULAR_SPEED,
) -> tuple[SpeedCommand, ...]:
    """Return the command series C_vit (eq. 3.10): a rotation and a translation per leg.

    Zero-angle rotations are kept (with duration 0) so the series always has
    two entries per leg, as in the thesis.
    """
    poses = reference_poses(path)
    series: list[SpeedCommand] = []
    for index in range(1, len(poses)):
        series.extend(plan_leg(poses[index - 1], path.waypoints[index], index, linear_speed, angular_speed))
    return tuple(series)
