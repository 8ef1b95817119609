"""Metrics of a run (SPEC §9): per-waypoint errors, mean errors E_m, kinetic energy.

Each metric exists twice: *measured*, from the poses the sensors reported
(what the seed could see), and *true*, from the ground truth where the record
has it (simulation). Convergence %C compares two methods and lives in
`rlsdrive.experiments.compare`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import Pose
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity
from rlsdrive.experiments.record import RunRecord
from rlsdrive.paths import reference_poses

__all__ = ["SCALAR_METRICS", "ErrorMetrics", "RunMetrics", "evaluate", "kinetic_energy"]

SCALAR_METRICS = (
    "mean_position_error_m",
    "mean_orientation_error_deg",
    "final_position_error_m",
    "final_orientation_error_deg",
    "kinetic_energy_j",
)
"""The scalar metrics of one run, by their results.json names."""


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
    poses : tuple of Pose
        The poses compared (waypoints 1..l).
    """

    position_errors: tuple[float, ...]
    orientation_errors: tuple[float, ...]
    mean_position_error_m: float
    mean_orientation_error_deg: float
    final_position_error_m: float
    final_orientation_error_deg: float
    kinetic_energy_j: float
    poses: tuple[Pose, ...]

    def scalars(self) -> dict[str, float]:
        """The scalar metrics by their results.json names."""
        return {name: float(getattr(self, name)) for name in SCALAR_METRICS}


@dataclass(frozen=True, slots=True)
class RunMetrics:
    """Measured and (simulation only) true metrics of one run."""

    measured: ErrorMetrics
    true: ErrorMetrics | None


def _errors(poses: list[Pose], references: tuple[Pose, ...], energy: float) -> ErrorMetrics:
    position = tuple(p.point.distance_to(r.point) for p, r in zip(poses, references, strict=True))
    orientation = tuple(abs(angle_diff(p.theta, r.theta)) for p, r in zip(poses, references, strict=True))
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
        poses=tuple(poses),
    )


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
        if true:
            if segment.true_before is None or segment.true_after is None:
                raise ValueError("the record has no true poses")
            before, after = segment.true_before, segment.true_after
        else:
            before, after = segment.before, segment.after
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
    """
    references = reference_poses(record.header.path)[1:]
    reached = [w for w in record.waypoints if w.index >= 1]
    if [w.index for w in reached] != list(range(1, len(references) + 1)):
        raise ValueError(
            f"the record reaches waypoints {[w.index for w in reached]}, "
            f"expected 1..{len(references)}: the run is incomplete"
        )
    measured = _errors([w.measured for w in reached], references, kinetic_energy(record))
    true_metrics = None
    if record.has_truth:
        true_poses = [w.true for w in reached if w.true is not None]
        true_metrics = _errors(true_poses, references, kinetic_energy(record, true=True))
    return RunMetrics(measured, true_metrics)
