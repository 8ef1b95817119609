"""One runner that drives any drive base with any pose sensor along a path.

The loop reads in one screen: read the pose; ask the navigator for the next
segment; drive it; read the pose; update the estimator; record; repeat.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path as FilePath
from typing import Any

from rlsdrive.control.turn_and_go import Method, TurnAndGoNavigator
from rlsdrive.datatypes import X80PRO, KinematicParams, MotionSample, Pose, RobotGeometry
from rlsdrive.estimation.increments import IncrementRLS
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.measurement import measure_velocity
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.experiments.config import ExperimentConfig
from rlsdrive.experiments.record import RecordJournal, RunHeader, RunRecord, SegmentRecord, WaypointRecord
from rlsdrive.paths import Path, thesis_path
from rlsdrive.ports import DriveBase, Estimator, PoseLike, PoseSensor, TruthSource

__all__ = ["SegmentTooLongError", "as_pose", "run_experiment"]


class SegmentTooLongError(RuntimeError):
    """A planned segment is longer than the configured limit (the estimates diverged)."""


def as_pose(reading: PoseLike) -> Pose:
    """A reading of any pose sensor as a `Pose` (wrapping its heading)."""
    return reading if isinstance(reading, Pose) else Pose(reading.x, reading.y, reading.theta)


GATED = (Method.RLS, Method.RLS_INCREMENTS)
"""Methods whose estimator skips segments shorter than `ExperimentConfig.min_update_duration`."""


def run_experiment(
    method: Method | str,
    drive: DriveBase,
    sensor: PoseSensor,
    path: Path | None = None,
    *,
    geometry: RobotGeometry = X80PRO,
    config: ExperimentConfig | None = None,
    params: KinematicParams | None = None,
    estimator: Estimator | None = None,
    truth: TruthSource | None = None,
    clock: Callable[[], float] = time.monotonic,
    surface: str | None = None,
    seed: int | None = None,
    metadata: dict[str, Any] | None = None,
    journal: str | FilePath | None = None,
) -> RunRecord:
    """Navigate `path` with `method` and record everything.

    Parameters
    ----------
    method : Method or str
        ``open-loop``, ``umbmark`` (open loop with UMBmark-corrected `params`),
        ``feedback`` or ``rls``.
    drive : DriveBase
        ``drive(command)`` blocks for ``command.duration`` s at
        ``command.wheels.right`` / ``.left`` rad/s, then stops; ``stop()``.
    sensor : PoseSensor
        ``read_pose()`` returns an object with ``.x``, ``.y`` (m) and ``.theta`` (rad).
    path : Path, optional
        The waypoints; the seed's ``thesis`` path by default.
    geometry : RobotGeometry
        Nominal geometry used by the navigator and the estimator (X80Pro).
    config : ExperimentConfig, optional
        Speeds and estimator settings (the seed's table 4.1 by default).
    params : KinematicParams, optional
        The parameters used by ``open-loop``, ``umbmark`` and ``feedback`` and
        the initial estimate of ``rls``; nominal (all 1) by default, required
        for ``umbmark``.
    estimator : Estimator, optional
        For ``rls``: the estimator to update; by default the seed's
        `KinematicRLS` built from `config`.
    truth : TruthSource, optional
        Ground truth (simulation): true poses are recorded beside measured ones.
    clock : callable
        Returns the time in s; the simulator passes its simulated clock.
    surface, seed : optional
        Stored in the record's header.
    metadata : dict, optional
        Free JSON-serialisable information stored in the header.
    journal : path, optional
        Also write the record to this file line by line as the run goes
        (`RecordJournal`), ending with how it ended: readable even if the
        process is killed.

    Returns
    -------
    RunRecord
        The complete record. The drive base is stopped on any error.
    """
    method = Method(method)
    if method is Method.UMBMARK and params is None:
        raise ValueError("umbmark navigation needs the calibrated parameters: pass params=result.params")
    path = path or thesis_path()
    config = config or ExperimentConfig()
    initial = params or KinematicParams.nominal()
    if method is Method.RLS_ROBUST and estimator is None:
        estimator = RobustKinematicRLS(geometry, RobustSettings(lam=config.lam), initial)
    elif method is Method.RLS_INCREMENTS and estimator is None:
        estimator = IncrementRLS(geometry, config.lam, config.delta, initial)
    elif method.adapts and estimator is None:
        estimator = KinematicRLS(geometry, config.lam, config.delta, initial)
    if not method.adapts:
        estimator = None
    navigator = TurnAndGoNavigator(
        path,
        geometry,
        replan=method.replans,
        linear_speed=config.linear_speed,
        angular_speed=config.angular_speed,
        min_rotation=config.min_rotation,
        guard=config.guard_kinematics,
    )
    header = RunHeader(
        method=str(method),
        path=path,
        geometry=geometry,
        config=config,
        initial_params=estimator.params if estimator else initial,
        started_at=datetime.now(UTC).isoformat(timespec="seconds"),
        surface=surface,
        seed=seed,
        metadata=dict(metadata or {}),
    )

    def observe() -> tuple[Pose, Pose | None]:
        return as_pose(sensor.read_pose()), (as_pose(truth.true_pose()) if truth else None)

    waypoints: list[WaypointRecord] = []
    segments: list[SegmentRecord] = []
    writer = RecordJournal(journal) if journal is not None else None
    if writer:
        writer.header(header)

    def add_waypoint(waypoint: WaypointRecord) -> None:
        waypoints.append(waypoint)
        if writer:
            writer.waypoint(waypoint)

    def add_segment(segment: SegmentRecord) -> None:
        segments.append(segment)
        if writer:
            writer.segment(segment)

    end = "completed"
    try:
        pose, true_pose = observe()
        add_waypoint(WaypointRecord(0, clock(), pose, true_pose))
        while True:
            current = estimator.params if estimator else initial
            planned = navigator.next_segment(pose, current)
            if planned is None:
                break
            if planned.command is not None:
                if planned.command.duration > config.max_segment_duration:
                    raise SegmentTooLongError(
                        f"refusing to drive a {planned.command.duration:.1f} s {planned.kind} "
                        f"(limit {config.max_segment_duration} s) towards waypoint {planned.target}: "
                        f"with (alpha, beta, gamma, psi) = {tuple(round(v, 3) for v in current.as_tuple())} "
                        "the inverse kinematics asks for wheel speeds far beyond the limit"
                    )
                t_start = clock()
                drive.drive(planned.command)
                after, true_after = observe()
                duration = planned.command.duration
                velocity = measure_velocity(pose, after, duration, config.speed_measure)
                update, estimate = "none", None
                if estimator is not None:
                    # The plain RLS needs the gate: a 20 ms segment's speed, or increment, is mostly
                    # noise. The robust one weighs each sample by its information instead.
                    if method in GATED and duration < config.min_update_duration:
                        update = f"skipped: shorter than {config.min_update_duration} s"
                    else:
                        sample = MotionSample(planned.command.wheels, duration, velocity, pose, after)
                        estimate = estimator.update(sample)
                        update = str(getattr(estimator, "last_outcome", "applied"))
                add_segment(
                    SegmentRecord(
                        index=len(segments),
                        kind=planned.kind,
                        target=planned.target,
                        wanted=planned.wanted.velocity,
                        wanted_duration=planned.wanted.duration,
                        command=planned.command,
                        t_start=t_start,
                        t_end=clock(),
                        before=pose,
                        after=after,
                        true_before=true_pose,
                        true_after=true_after,
                        measured_velocity=velocity,
                        update=update,
                        estimate=estimate,
                        fallback=planned.fallback,
                    )
                )
                pose, true_pose = after, true_after
            if planned.arrives:
                add_waypoint(WaypointRecord(planned.target, clock(), pose, true_pose))
    except BaseException as error:
        end = f"{type(error).__name__}: {error}"
        raise
    finally:
        drive.stop()
        if writer:
            writer.close(end)
    return RunRecord(header, tuple(waypoints), tuple(segments), end)
