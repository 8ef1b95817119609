"""The thesis's turn-and-go navigator (SPEC §4 and §7).

Each leg to the next waypoint is a rotation in place followed by a straight
translation. Two things set how a method navigates (`rlsdrive.run.methods`
has the table): where each leg is planned from, and with which kinematic
parameters the wheel speeds are computed.

Playing the series (``replan=False``)
    The command series C_vit is computed once from the reference poses and
    played blind (``open-loop``; ``umbmark`` with the parameters of a UMBmark
    calibration done beforehand).
Re-planning (``replan=True``)
    At every waypoint the leg is re-planned from the *measured* pose
    (``feedback`` with fixed parameters; ``rls``, ``rls-robust``,
    ``rls-increments`` with the estimator's current ones).

Two settings, off by default (the thesis's table), work with either:

Arrival correction (``arrival_tolerance`` > 0)
    After the translation to a waypoint, if the measured pose is farther
    than the tolerance from it, a corrective leg from there is planned:
    rotation, translation (backwards when the waypoint is behind), and a
    rotation back to the heading the waypoint was reached with; a waypoint
    reached but turned by more than ``heading_tolerance`` gets the rotation
    back alone; at most ``max_corrections`` times, before the path goes on.
Minimum move duration (``min_move_duration`` > 0)
    A rotation or translation that would last less is driven proportionally
    slower so that it lasts that long.
"""

from __future__ import annotations

import math

from rlsdrive import checks
from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import (
    PLAUSIBLE_PARAMS,
    BodyVelocity,
    DriveCommand,
    KinematicParams,
    Pose,
    RobotGeometry,
)
from rlsdrive.kinematics import saturate, wheel_speeds
from rlsdrive.paths import (
    THESIS_ANGULAR_SPEED,
    THESIS_LINEAR_SPEED,
    SegmentKind,
    SpeedCommand,
    WaypointPath,
    command_series,
    plan_leg,
    reference_poses,
)
from rlsdrive.ports import PlannedSegment
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.navigator import ARRIVAL_HEADING_TOLERANCE

__all__ = [
    "ARRIVAL_HEADING_TOLERANCE",
    "MIN_NORMALISED_DETERMINANT",
    "TurnAndGoNavigator",
    "drive_command",
    "plausible",
    "stretched",
]

MIN_NORMALISED_DETERMINANT = 0.1
"""Smallest (alpha psi + beta gamma) / (|alpha psi| + |beta gamma|) the navigator accepts."""


def plausible(params: KinematicParams, bounds: tuple[float, float] = PLAUSIBLE_PARAMS) -> bool:
    """Whether the inverse kinematics with `params` is safe to use.

    Every parameter finite and within `bounds`, and the normalised determinant
    (alpha psi + beta gamma) / (|alpha psi| + |beta gamma|) at least
    `MIN_NORMALISED_DETERMINANT`, far from the singular 2x2 system.
    """
    values = params.as_tuple()
    if not all(math.isfinite(v) and bounds[0] <= v <= bounds[1] for v in values):
        return False
    a, b, g, p = values
    scale = abs(a * p) + abs(b * g)
    return scale > 0.0 and (a * p + b * g) / scale >= MIN_NORMALISED_DETERMINANT


def drive_command(
    wanted: SpeedCommand, geometry: RobotGeometry, params: KinematicParams
) -> DriveCommand | None:
    """Return the wheel speeds and duration that play one C_vit element with `params`.

    Inverse kinematics (eq. 3.27-3.28), then saturation at the wheel-speed
    limit; saturated (slower) wheels are held proportionally longer, so the
    segment still covers its angle or distance. None for a zero duration.
    """
    if wanted.duration == 0.0:
        return None
    ideal = wheel_speeds(wanted.velocity, geometry, params)
    wheels = saturate(ideal, geometry.max_wheel_speed)
    stretch = ideal.largest / wheels.largest if wheels.largest > 0.0 else 1.0
    return DriveCommand(wheels, wanted.duration * stretch)


def stretched(wanted: SpeedCommand, min_duration: float) -> SpeedCommand:
    """`wanted` slowed down to last at least `min_duration` s (itself when 0 or already as long)."""
    if not 0.0 < wanted.duration < min_duration:
        return wanted
    factor = wanted.duration / min_duration
    velocity = BodyVelocity(wanted.velocity.linear * factor, wanted.velocity.angular * factor)
    return SpeedCommand(wanted.kind, velocity, min_duration, wanted.target)


class TurnAndGoNavigator:
    """Plans the turn-and-go legs of a path, one segment at a time.

    Parameters
    ----------
    path : Path
        The waypoints to visit.
    geometry : RobotGeometry
        Nominal radii, wheel separation and wheel-speed limit.
    replan : bool
        Re-plan every leg from the measured pose (``feedback``, ``rls``), or
        play the series computed from the reference poses (``open-loop``).
    linear_speed : float
        V_ref, in m/s.
    angular_speed : float
        |thetadot_ref|, in rad/s.
    min_rotation : float
        Rotations by less than this angle (rad) are not driven.
    guard : bool
        Refuse implausible or ill-conditioned parameters (see `plausible`):
        plan with the last good ones, or nominal, and flag the segment.
    bounds : (float, float)
        The plausible range of each kinematic parameter.
    arrival_tolerance : float
        Distance (m) beyond which a missed waypoint gets a corrective leg; 0: never.
    max_corrections : int
        The most corrective legs per waypoint.
    heading_tolerance : float
        With arrival correction on, a waypoint reached within the distance
        but turned by more than this (rad) from its heading gets a rotation back.
    min_move_duration : float
        Shorter moves are slowed down to last this long (s); 0: never.
    """

    @classmethod
    def from_settings(
        cls, path: WaypointPath, geometry: RobotGeometry, config: ExperimentConfig, replans: bool
    ) -> TurnAndGoNavigator:
        """Make the navigator for `path` with the config's navigator settings."""
        n = config.navigator
        return cls(
            path,
            geometry,
            replan=replans,
            linear_speed=n.linear_speed,
            angular_speed=n.angular_speed,
            min_rotation=n.min_rotation,
            guard=n.guard_kinematics,
            arrival_tolerance=n.arrival_tolerance,
            max_corrections=n.max_corrections,
            min_move_duration=n.min_move_duration,
            heading_tolerance=n.heading_tolerance,
        )

    def __init__(
        self,
        path: WaypointPath,
        geometry: RobotGeometry,
        replan: bool,
        linear_speed: float = THESIS_LINEAR_SPEED,
        angular_speed: float = THESIS_ANGULAR_SPEED,
        min_rotation: float = 0.0,
        guard: bool = True,
        bounds: tuple[float, float] = PLAUSIBLE_PARAMS,
        arrival_tolerance: float = 0.0,
        max_corrections: int = 2,
        min_move_duration: float = 0.0,
        heading_tolerance: float = ARRIVAL_HEADING_TOLERANCE,
    ) -> None:
        if not (min_rotation >= 0.0 and math.isfinite(min_rotation)):
            raise ValueError(f"min_rotation must be >= 0, got {min_rotation!r} rad")
        checks.non_negative("TurnAndGoNavigator", "arrival_tolerance", arrival_tolerance, "m")
        checks.non_negative("TurnAndGoNavigator", "max_corrections", max_corrections)
        checks.non_negative("TurnAndGoNavigator", "min_move_duration", min_move_duration, "s")
        checks.positive("TurnAndGoNavigator", "heading_tolerance", heading_tolerance, "rad")
        self._tolerance = arrival_tolerance
        self._heading_tolerance = heading_tolerance
        self._max_corrections = max_corrections
        self._min_move = min_move_duration
        self._arrived_at: int | None = None  # the waypoint the last translation ended at
        self._corrections = 0
        self._correction: SpeedCommand | None = None  # a corrective translation to plan next
        self._realign: int | None = None  # the waypoint whose heading to turn back to next
        self._arrival_heading = 0.0  # the heading the last (non-corrective) translation was aimed at
        self._aim: float | None = None  # the heading the pending translation is aimed at
        self._path = path
        self._geometry = geometry
        self._replan = replan
        self._linear_speed = linear_speed
        self._angular_speed = angular_speed
        self._min_rotation = min_rotation
        self._series = command_series(path, linear_speed, angular_speed)
        self._references = reference_poses(path)
        self._guard = guard
        self._bounds = bounds
        self._last_good = KinematicParams.nominal()
        self._next = 0  # index into the (virtual) series of 2 segments per leg
        self._pending: SpeedCommand | None = None

    @property
    def finished(self) -> bool:
        """True once every leg has been planned (a last corrective leg may still follow)."""
        return self._next >= len(self._series)

    def next_segment(self, pose: Pose, params: KinematicParams) -> PlannedSegment | None:
        """Return the next segment, planned from the measured `pose` with `params`.

        Returns None when the path is done. With the guard off, raises
        `rlsdrive.kinematics.SingularKinematicsError` if `params` make the
        inverse kinematics singular.
        """
        params, fallback = self._guarded(params)
        corrective = self._corrective(pose)
        if corrective is not None:
            wanted, is_corrective = corrective, True
        elif self.finished:
            return None
        else:
            wanted, is_corrective = self._planned(pose), False
        wanted = stretched(wanted, self._min_move)
        heading = None
        if wanted.kind is SegmentKind.ROTATION:
            self._aim = pose.theta + wanted.velocity.angular * wanted.duration
        else:
            heading, self._aim = self._aim, None
            if is_corrective:
                self._realign = wanted.target
                self._corrections += 1
            else:
                self._arrived_at = wanted.target
                self._arrival_heading = pose.theta if heading is None else heading
        return PlannedSegment(
            wanted.kind,
            wanted.target,
            wanted,
            self._command(wanted, params),
            fallback,
            params,
            heading,
            is_corrective,
        )

    def _guarded(self, params: KinematicParams) -> tuple[KinematicParams, bool]:
        if not self._guard:
            return params, False
        if plausible(params, self._bounds):
            self._last_good = params
            return params, False
        return self._last_good, True

    def _planned(self, pose: Pose) -> SpeedCommand:
        """Return the next element of the path: from the series, or re-planned from `pose`."""
        index = self._next
        self._next += 1
        if not self._replan:
            wanted = self._series[index]
            if wanted.kind is SegmentKind.TRANSLATION:
                self._aim = self._references[wanted.target].theta
            return wanted
        if index % 2 == 0:
            target = index // 2 + 1
            rotation, self._pending = plan_leg(
                pose, self._path.waypoints[target], target, self._linear_speed, self._angular_speed
            )
            return rotation
        assert self._pending is not None
        wanted, self._pending = self._pending, None
        return wanted

    def _corrective(self, pose: Pose) -> SpeedCommand | None:
        """Return the next segment of a corrective leg, when the last translation missed its waypoint."""
        if self._correction is not None:
            wanted, self._correction = self._correction, None
            return wanted
        if self._realign is not None:
            waypoint, self._realign = self._realign, None
            self._arrived_at = waypoint  # checked again once turned back
            angle = angle_diff(self._arrival_heading, pose.theta)
            return SpeedCommand(
                SegmentKind.ROTATION,
                BodyVelocity(0.0, math.copysign(self._angular_speed, angle)),
                abs(angle) / self._angular_speed,
                waypoint,
            )
        arrived, self._arrived_at = self._arrived_at, None
        if arrived is None:
            return None
        target = self._path.waypoints[arrived]
        missed = pose.point.distance_to(target) > self._tolerance
        turned = abs(angle_diff(self._arrival_heading, pose.theta)) > self._heading_tolerance
        if self._tolerance <= 0.0 or self._corrections >= self._max_corrections or not (missed or turned):
            self._corrections = 0
            return None
        if not missed:  # there, but turned: turn back only
            self._corrections += 1
            self._realign = arrived
            return self._corrective(pose)
        rotation, self._correction = plan_leg(
            pose, target, arrived, self._linear_speed, self._angular_speed, reversible=True
        )
        return rotation

    def _command(self, wanted: SpeedCommand, params: KinematicParams) -> DriveCommand | None:
        rotation = abs(wanted.velocity.angular) * wanted.duration
        if wanted.kind is SegmentKind.ROTATION and rotation <= self._min_rotation:
            return None
        return drive_command(wanted, self._geometry, params)

    @property
    def references(self) -> tuple[Pose, ...]:
        """The reference poses S_pos of the path."""
        return self._references
