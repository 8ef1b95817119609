"""The seed's turn-and-go navigator (SPEC §4 and §7).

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
"""

from __future__ import annotations

import math

from rlsdrive.datatypes import PLAUSIBLE_PARAMS, DriveCommand, KinematicParams, Pose, RobotGeometry
from rlsdrive.kinematics import saturate, wheel_speeds
from rlsdrive.paths import (
    THESIS_ANGULAR_SPEED,
    THESIS_LINEAR_SPEED,
    Path,
    SegmentKind,
    SpeedCommand,
    command_series,
    plan_leg,
    reference_poses,
)
from rlsdrive.ports import PlannedSegment

__all__ = [
    "MIN_NORMALISED_DETERMINANT",
    "TurnAndGoNavigator",
    "drive_command",
    "plausible",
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
    """The wheel speeds and duration that play one C_vit element with `params`.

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


class TurnAndGoNavigator:
    """Plans the turn-and-go legs of a path, one segment at a time.

    Parameters
    ----------
    path : Path
        The waypoints to visit.
    geometry : RobotGeometry
        Nominal radii, wheelbase and wheel-speed limit.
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
    """

    def __init__(
        self,
        path: Path,
        geometry: RobotGeometry,
        replan: bool,
        linear_speed: float = THESIS_LINEAR_SPEED,
        angular_speed: float = THESIS_ANGULAR_SPEED,
        min_rotation: float = 0.0,
        guard: bool = True,
        bounds: tuple[float, float] = PLAUSIBLE_PARAMS,
    ) -> None:
        if not (min_rotation >= 0.0 and math.isfinite(min_rotation)):
            raise ValueError(f"min_rotation must be >= 0, got {min_rotation!r} rad")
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
        """True once every leg has been planned."""
        return self._next >= len(self._series)

    def next_segment(self, pose: Pose, params: KinematicParams) -> PlannedSegment | None:
        """The next segment, planned from the measured `pose` with `params`.

        Returns None when the path is done. With the guard off, raises
        `rlsdrive.kinematics.SingularKinematicsError` if `params` make the
        inverse kinematics singular.
        """
        if self.finished:
            return None
        index = self._next
        self._next += 1
        if not self._replan:
            wanted = self._series[index]
        elif index % 2 == 0:
            target = index // 2 + 1
            rotation, self._pending = plan_leg(
                pose, self._path.waypoints[target], target, self._linear_speed, self._angular_speed
            )
            wanted = rotation
        else:
            assert self._pending is not None
            wanted, self._pending = self._pending, None
        fallback = False
        if self._guard:
            if plausible(params, self._bounds):
                self._last_good = params
            else:
                params, fallback = self._last_good, True
        return PlannedSegment(wanted.kind, wanted.target, wanted, self._command(wanted, params), fallback)

    def _command(self, wanted: SpeedCommand, params: KinematicParams) -> DriveCommand | None:
        rotation = abs(wanted.velocity.angular) * wanted.duration
        if wanted.kind is SegmentKind.ROTATION and rotation <= self._min_rotation:
            return None
        return drive_command(wanted, self._geometry, params)

    @property
    def references(self) -> tuple[Pose, ...]:
        """The reference poses S_pos of the path."""
        return self._references
