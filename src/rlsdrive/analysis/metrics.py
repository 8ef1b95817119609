"""Metrics of a run (SPEC §9): per-waypoint errors, mean errors E_m, kinetic and motor energy.

Each metric exists twice: *measured*, from the poses the sensors reported
(what the thesis could see), and *true*, from the ground truth where the record
has it (simulation). Convergence %C compares two methods and lives in
`rlsdrive.studies.comparison`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import GRAVITY, Pose
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity
from rlsdrive.kinematics import body_velocity, rim_speeds
from rlsdrive.paths import SegmentKind, reference_poses
from rlsdrive.run.record import RunRecord, SegmentRecord

__all__ = [
    "RUN_METRICS",
    "SCALAR_METRICS",
    "TRACKING_METRICS",
    "ErrorMetrics",
    "RunMetrics",
    "evaluate",
    "kinetic_energy",
    "motor_energy",
    "pose_error",
]

SCALAR_METRICS = (
    "mean_position_error_m",
    "mean_orientation_error_deg",
    "final_position_error_m",
    "final_orientation_error_deg",
    "kinetic_energy_j",
    "motor_energy_j",
    "duration_s",
)
"""The scalar metrics of one run, by their results.json names."""

TRACKING_METRICS = ("cross_track_rms_m", "cross_track_max_m")
"""The metrics only a continuously tracked run has (its control ticks' distance to the path)."""

RUN_METRICS = (*SCALAR_METRICS, *TRACKING_METRICS)
"""Every per-run metric, in the order of the per-run tables."""


@dataclass(frozen=True, slots=True)
class ErrorMetrics:
    """Errors against the reference poses at waypoints 1..l, and kinetic energy.

    Attributes
    ----------
    position_errors : tuple of float
        E_i, Euclidean distance to reference pose i, in m.
    orientation_errors : tuple of float
        |wrapped heading difference| at waypoint i, in rad.
    mean_position_error_m, mean_orientation_error_deg : float
        E_m (eq. 4.1) of each.
    final_position_error_m, final_orientation_error_deg : float
        E_f, the errors at the last waypoint.
    kinetic_energy_j : float
        Time-weighted mean of m V^2 / 2 over the driven segments, in J.
    motor_energy_j : float
        Energy the motors spend over the run (`motor_energy`, from the
        commands: the same measured and true), in J.
    duration_s : float
        Time from the start to the last waypoint's record, in s.
    poses : tuple of Pose
        The poses compared (waypoints 1..l).
    cross_track_rms_m, cross_track_max_m : float or None
        A continuously tracked run's distance from the path (`Path.distance_to`)
        at every control tick, RMS and largest, in m; None for turn-and-go.

    Examples
    --------
    >>> from rlsdrive import evaluate, run_experiment
    >>> from rlsdrive.run.options import RobotSetup
    >>> from rlsdrive.sim import SimulatedRobot
    >>> robot = SimulatedRobot("carpet", seed=2, plant="reference")
    >>> errors = evaluate(run_experiment("rls", robot, robot, robot=RobotSetup.simulated(robot))).true
    >>> errors.final_position_error_m <= max(errors.position_errors)
    True
    """

    position_errors: tuple[float, ...]
    orientation_errors: tuple[float, ...]
    mean_position_error_m: float
    mean_orientation_error_deg: float
    final_position_error_m: float
    final_orientation_error_deg: float
    kinetic_energy_j: float
    motor_energy_j: float
    duration_s: float
    poses: tuple[Pose, ...]
    cross_track_rms_m: float | None = None
    cross_track_max_m: float | None = None

    def scalars(self) -> dict[str, float]:
        """Return the scalar metrics by results.json name (the tracking ones where the run has them)."""
        out = {name: float(getattr(self, name)) for name in SCALAR_METRICS}
        for name in TRACKING_METRICS:
            value = getattr(self, name)
            if value is not None:
                out[name] = float(value)
        return out

    def row(self) -> list[float | None]:
        """Every metric of `RUN_METRICS`, None where the run has none (a per-run table's row)."""
        return [getattr(self, name) for name in RUN_METRICS]


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """Measured and (simulation only) true metrics of one run.

    Examples
    --------
    >>> from rlsdrive import evaluate, run_experiment
    >>> from rlsdrive.run.options import RobotSetup
    >>> from rlsdrive.sim import SimulatedRobot
    >>> robot = SimulatedRobot("plywood", seed=1, plant="reference")
    >>> metrics = evaluate(run_experiment("open-loop", robot, robot, robot=RobotSetup.simulated(robot)))
    >>> metrics.true.mean_position_error_m > metrics.measured.mean_position_error_m / 10  # both kept
    True
    """

    measured: ErrorMetrics
    true: ErrorMetrics | None


def pose_error(pose: Pose, reference: Pose) -> tuple[float, float]:
    """E_i and the orientation error at one waypoint: distance to the reference (m), |wrapped heading
    difference| (rad)."""
    return pose.distance_to(reference), abs(angle_diff(pose.theta, reference.theta))


def _cross_track(record: RunRecord, true: bool) -> tuple[float | None, float | None]:
    """RMS and largest distance from the path over a tracked run's control ticks (None, None if untracked)."""
    path = record.header.path
    poses = [t.true if true else t.measured for s in record.segments for t in s.track]
    if not poses:
        return None, None
    if any(p is None for p in poses):
        raise ValueError("the record has no true poses")
    errors = [path.distance_to(p.point) for p in poses if p is not None]
    return math.sqrt(sum(e * e for e in errors) / len(errors)), max(errors)


def _errors(
    poses: list[Pose],
    references: tuple[Pose, ...],
    energy: float,
    motor: float,
    duration: float,
    cross_track: tuple[float | None, float | None],
) -> ErrorMetrics:
    errors = [pose_error(p, r) for p, r in zip(poses, references, strict=True)]
    position = tuple(e[0] for e in errors)
    orientation = tuple(e[1] for e in errors)
    count = len(position)
    return ErrorMetrics(
        position_errors=position,
        orientation_errors=orientation,
        # E_m = sum(E_i) / l  (eq. 4.1)
        mean_position_error_m=sum(position) / count,
        mean_orientation_error_deg=math.degrees(sum(orientation) / count),
        final_position_error_m=position[-1],
        final_orientation_error_deg=math.degrees(orientation[-1]),
        kinetic_energy_j=energy,
        motor_energy_j=motor,
        duration_s=duration,
        poses=tuple(poses),
        cross_track_rms_m=cross_track[0],
        cross_track_max_m=cross_track[1],
    )


def _segment_poses(segment: SegmentRecord, true: bool) -> tuple[Pose, Pose]:
    if not true:
        return segment.before, segment.after
    if segment.true_before is None or segment.true_after is None:
        raise ValueError("the record has no true poses")
    return segment.true_before, segment.true_after


def motor_energy(record: RunRecord) -> float:
    """Energy the motors spend to follow the path, in J (a simple model, docs/estimation.md).

    Per segment, from what the motors were told (the commanded wheel speeds
    and duration, through the nominal model): the rolling resistance c_rr m g
    of the floor under the segment's start (the preset's, per band on a
    banded floor; none on a floor that is no preset) over the distance the
    wheels roll — each carries half the weight and rolls |phi| r for the
    duration — plus the work of bringing the robot from rest to the
    segment's speed, m V^2 / 2 + I thetadot^2 / 2 with I = m (b/2)^2, spent
    again at every segment since turn-and-go stops after each (no
    regeneration). A tracked run's windows follow one another without
    stopping: each pays only what its kinetic energy gains on the last.
    """
    geometry = record.header.geometry
    mass = geometry.mass
    inertia = mass * (0.5 * geometry.wheel_separation) ** 2
    floor = record.header.floor_resistance
    total = 0.0
    moving = 0.0  # the kinetic energy the previous tracking window left the robot with
    for segment in record.segments:
        command = segment.command
        right, left = rim_speeds(command.wheels, geometry)
        rolled = command.duration * (abs(right) + abs(left))
        rolling = 0.0 if floor is None else floor.at(segment.before.x, segment.before.y)
        total += rolling * mass * GRAVITY / 2.0 * rolled
        velocity = body_velocity(command.wheels, geometry)
        kinetic = 0.5 * mass * velocity.linear**2 + 0.5 * inertia * velocity.angular**2
        if segment.kind is SegmentKind.TRACKING:
            total += max(0.0, kinetic - moving)
            moving = kinetic
        else:
            total += kinetic
            moving = 0.0
    return total


def kinetic_energy(record: RunRecord, true: bool = False) -> float:
    """Time-weighted mean of m V^2 / 2 over the driven segments, in J.

    V of each segment is its signed displacement along the mean heading over
    the commanded duration, from the measured poses or (``true=True``) the
    true ones.
    """
    mass = record.header.geometry.mass
    weighted = 0.0
    total = 0.0
    for segment in record.segments:
        before, after = _segment_poses(segment, true)
        duration = segment.command.duration
        speed = measure_velocity(before, after, duration, SpeedMeasure.SIGNED).linear
        weighted += 0.5 * mass * speed * speed * duration
        total += duration
    return weighted / total if total > 0.0 else 0.0


def evaluate(record: RunRecord) -> RunMetrics:
    """Errors at waypoints 1..l against the reference poses S_pos, and kinetic energy.

    Raises
    ------
    ValueError
        If the record does not reach every waypoint of its path.

    Examples
    --------
    >>> from rlsdrive import evaluate, run_experiment
    >>> from rlsdrive.run.options import RobotSetup
    >>> from rlsdrive.sim import SimulatedRobot
    >>> robot = SimulatedRobot("cement", seed=0, plant="reference")
    >>> metrics = evaluate(run_experiment("rls", robot, robot, robot=RobotSetup.simulated(robot)))
    >>> metrics.measured.mean_position_error_m < 0.05, metrics.true is not None
    (True, True)
    """
    references = reference_poses(record.header.path)[1:]
    reached = [w for w in record.waypoints if w.index >= 1]
    if [w.index for w in reached] != list(range(1, len(references) + 1)):
        raise ValueError(
            f"the record reaches waypoints {[w.index for w in reached]}, "
            f"expected 1..{len(references)}: the run is incomplete"
        )
    motor = motor_energy(record)
    duration = record.waypoints[-1].time - record.waypoints[0].time
    measured = _errors(
        [w.measured for w in reached],
        references,
        kinetic_energy(record),
        motor,
        duration,
        _cross_track(record, true=False),
    )
    true_metrics = None
    if record.has_truth:
        true_poses = [w.true for w in reached if w.true is not None]
        true_metrics = _errors(
            true_poses,
            references,
            kinetic_energy(record, true=True),
            motor,
            duration,
            _cross_track(record, true=True),
        )
    return RunMetrics(measured, true_metrics)
