"""Regulated pure pursuit (Macenski et al., Nav2), for continuous path tracking.

Every control tick, from the robot's pose (x, y, theta) and the path's
polyline:

1. Progress: the closest point of the path to the robot, searched forward
   from the last one (at most `max_robot_pose_search_dist` along the path),
   so a path that crosses itself is followed in order.
2. Lookahead distance L: `lookahead_dist`, or, with
   `use_velocity_scaled_lookahead_dist`, |v| `lookahead_time` clamped to
   [`min_lookahead_dist`, `max_lookahead_dist`] (v: the last command).
3. The carrot: the first point of the path ahead of the progress point at
   distance L from the robot (the circle-polyline intersection,
   `use_interpolation`), or the path's end. In the robot's frame (x_c, y_c)::

       kappa = 2 y_c / (x_c^2 + y_c^2)                               (P.1)

4. Rotate to heading: if the carrot is more than `rotate_to_heading_min_angle`
   off the heading (at the start, and at corners sharper than that), turn on
   the spot towards it at `rotate_to_heading_angular_vel`, its change limited
   by `max_angular_accel` and slowed so as to stop on the carrot's bearing
   (`rlsdrive.control.rotate`, (R.1)-(R.2)).
5. Otherwise the linear speed is `desired_linear_vel`, regulated:
   - by curvature (`use_regulated_linear_velocity_scaling`): on a turning
     radius R = 1 / |kappa| below `regulated_linear_scaling_min_radius`,
     v = v_d R / R_min, but not below `regulated_linear_scaling_min_speed`; (P.2)
   - on the approach: within `approach_velocity_scaling_dist` of the path's
     end, v scaled by the remaining distance over that distance, but not
     below `min_approach_linear_velocity`;                            (P.3)
   and w = v kappa.                                                   (P.4)
6. Done when the robot is within `goal_tolerance` of the path's end, the
   progress point on the path's last `approach_velocity_scaling_dist`.

After each command, `lookahead` is the carrot and `rotating` whether the
robot turns on the spot, what Nav2 publishes (``lookahead_point``) and
reports; the tracking loop records both at every tick.

Nav2's collision and costmap heuristics have no place here (no map); the
names and defaults of the rest are Nav2's (Jazzy configuration guide), and
`goal_tolerance` is its simple goal checker's `xy_goal_tolerance` made
tighter, since these runs are measured in centimetres.
"""

from __future__ import annotations

import math

from rlsdrive.control.progress import FollowsPath, PathProgress
from rlsdrive.control.rotate import rotate_rate
from rlsdrive.datatypes import BodyVelocity, Point, Pose, RobotGeometry
from rlsdrive.paths import WaypointPath
from rlsdrive.settings import ExperimentConfig, PursuitSettings

__all__ = ["PursuitSettings", "RegulatedPurePursuit"]

_BEHIND = 0.2  # rad: a carrot within this of straight behind keeps the turn's direction


class RegulatedPurePursuit(FollowsPath):
    """Follows a path's polyline: `command(pose, dt)` each control tick, None once at the goal.

    Parameters
    ----------
    path : Path
        The path; its waypoints are the polyline's vertices.
    settings : PursuitSettings
        The controller's parameters.
    """

    @classmethod
    def from_settings(
        cls, path: WaypointPath, geometry: RobotGeometry, config: ExperimentConfig, replans: bool
    ) -> RegulatedPurePursuit:
        """Make the tracker for `path` with the config's pursuit settings (it always re-plans)."""
        return cls(path, config.tracker.pursuit)

    def __init__(self, path: WaypointPath, settings: PursuitSettings | None = None) -> None:
        self.path = path
        self.settings = settings or PursuitSettings()
        self._path = PathProgress(path)
        self._last = BodyVelocity(0.0, 0.0)
        self.lookahead: Point | None = None
        """The carrot of the last command, in the path's frame; None before the first and at the goal."""
        self.rotating = False
        """Whether the last command turns on the spot (rotate to heading)."""
        self.finished = False

    def command(self, pose: Pose, dt: float) -> BodyVelocity | None:
        """Return the body velocity to hold for the next `dt` s; None once the goal is reached."""
        s = self.settings
        if self.finished:
            return None
        self._path.advance(pose.point, s.max_robot_pose_search_dist)
        if self._path.at_goal(pose.point, s.approach_velocity_scaling_dist, s.goal_tolerance):
            self.finished, self.lookahead, self.rotating = True, None, False
            self._last = BodyVelocity(0.0, 0.0)
            return None
        reach = s.lookahead_dist
        if s.use_velocity_scaled_lookahead_dist:
            reach = min(
                max(abs(self._last.linear) * s.lookahead_time, s.min_lookahead_dist), s.max_lookahead_dist
            )
        self.lookahead = carrot = self._carrot(pose.point, reach)
        # The carrot in the robot's frame.
        dx, dy = carrot.x - pose.x, carrot.y - pose.y
        cos_t, sin_t = math.cos(pose.theta), math.sin(pose.theta)
        x_c, y_c = cos_t * dx + sin_t * dy, -sin_t * dx + cos_t * dy
        distance_sq = x_c * x_c + y_c * y_c
        if distance_sq == 0.0:
            self._last = BodyVelocity(0.0, 0.0)
            return self._last
        bearing = math.atan2(y_c, x_c)
        if s.use_rotate_to_heading and abs(bearing) > s.rotate_to_heading_min_angle:
            self.rotating = True
            self._last = BodyVelocity(0.0, self._rotate(bearing, dt))
            return self._last
        self.rotating = False
        curvature = 2.0 * y_c / distance_sq  # (P.1)
        speed = s.desired_linear_vel
        if s.use_regulated_linear_velocity_scaling and curvature != 0.0:
            radius = 1.0 / abs(curvature)
            if radius < s.regulated_linear_scaling_min_radius:  # (P.2)
                speed = max(
                    speed * radius / s.regulated_linear_scaling_min_radius,
                    s.regulated_linear_scaling_min_speed,
                )
        left = self.remaining
        if left < s.approach_velocity_scaling_dist:  # (P.3)
            speed = max(speed * left / s.approach_velocity_scaling_dist, s.min_approach_linear_velocity)
            speed = min(speed, s.desired_linear_vel)
        self._last = BodyVelocity(speed, speed * curvature)  # (P.4)
        return self._last

    def _rotate(self, bearing: float, dt: float) -> float:
        """Return the turn-on-the-spot rate towards `bearing` by (R.1)-(R.2)."""
        s = self.settings
        previous = self._last.angular
        # A carrot nearly behind: keep turning the way the turn started (noise flips its side).
        direction = previous if previous != 0.0 and abs(bearing) > math.pi - _BEHIND else bearing
        return rotate_rate(
            previous, bearing, s.rotate_to_heading_angular_vel, s.max_angular_accel, dt, direction
        )

    def _carrot(self, point: Point, reach: float) -> Point:
        """Find the first point ahead of the progress point at `reach` m from `point`, or the path's end."""
        progress, points, along = self._path.progress, self._path.points, self._path.along
        for i in range(len(points) - 1):
            if along[i + 1] < progress:
                continue
            a, b = points[i], points[i + 1]
            if along[i] < progress:
                share = (progress - along[i]) / (along[i + 1] - along[i])
                a = Point(a.x + share * (b.x - a.x), a.y + share * (b.y - a.y))
            if b.distance_to(point) >= reach:
                return _circle_exit(point, reach, a, b)
        return points[-1]


def _circle_exit(centre: Point, radius: float, a: Point, b: Point) -> Point:
    """Where the segment a-b (b outside the circle) leaves the circle around `centre`; b's side."""
    ex, ey = b.x - a.x, b.y - a.y
    fx, fy = a.x - centre.x, a.y - centre.y
    qa = ex * ex + ey * ey
    if qa == 0.0:
        return b
    qb = 2.0 * (fx * ex + fy * ey)
    qc = fx * fx + fy * fy - radius * radius
    disc = max(0.0, qb * qb - 4.0 * qa * qc)
    t = (-qb + math.sqrt(disc)) / (2.0 * qa)
    t = max(0.0, min(1.0, t))
    return Point(a.x + t * ex, a.y + t * ey)
