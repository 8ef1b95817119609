"""One runner that drives any drive base with any pose sensor along a path.

The loop reads in one screen: read the pose; ask the controller for the next
segment; drive it; read the pose; update the estimator; record; repeat until
the controller has nothing more. What the controller and the estimator are
comes from the methods table (`rlsdrive.run.methods`).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path as FilePath
from typing import Any

from rlsdrive.clock import WALL_CLOCK
from rlsdrive.control.heading_hold import HeadingHold
from rlsdrive.datatypes import (
    X80PRO,
    DriveCommand,
    KinematicParams,
    MotionSample,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.estimation.measurement import measure_velocity
from rlsdrive.localization import Localization, LocalizerInputs
from rlsdrive.localization import localizer as build_localizer
from rlsdrive.paths import Path, SegmentKind, thesis_path
from rlsdrive.ports import (
    NO_UPDATE,
    Clock,
    Controller,
    DriveBase,
    Estimator,
    Localizer,
    OutcomeKind,
    PlannedSegment,
    PoseLike,
    PoseSensor,
    SteeredDrive,
    TruthSource,
    UpdateOutcome,
    VelocityDrive,
    WheelOdometry,
)
from rlsdrive.run.config import ExperimentConfig
from rlsdrive.run.methods import Method, MethodSpec, method_spec
from rlsdrive.run.record import (
    FloorResistance,
    RecordJournal,
    RunHeader,
    RunListener,
    RunRecord,
    SegmentRecord,
    WaypointRecord,
    ending,
)
from rlsdrive.run.tracking import TrackingLoop

__all__ = [
    "DEFAULT_SENSOR_TIMEOUT",
    "JUMP_MARGIN",
    "SegmentTooLongError",
    "SensorError",
    "SensorJumpError",
    "SensorReadingError",
    "SensorTimeoutError",
    "as_pose",
    "run_experiment",
]

DEFAULT_SENSOR_TIMEOUT = 5.0
"""Seconds a pose sensor may take to answer before the run stops (`run_experiment`)."""

JUMP_MARGIN = 0.5
"""m: a segment's measured displacement may exceed twice the top speed times its duration by this much
(sensor error, settling) before the reading counts as a sensor fault."""


class SegmentTooLongError(RuntimeError):
    """A planned segment is longer than the configured limit (the estimates diverged)."""


class SensorError(RuntimeError):
    """The pose sensor failed: it did not answer, answered no pose, or jumped; the robot was stopped."""


class SensorTimeoutError(SensorError):
    """The pose sensor did not answer within the run's `sensor_timeout`."""


class SensorReadingError(SensorError):
    """The pose sensor returned something that is not a pose with finite x, y (m) and theta (rad)."""


class SensorJumpError(SensorError):
    """The measured pose moved farther than the robot can drive in the segment: a sensor fault."""


def as_pose(reading: PoseLike) -> Pose:
    """A reading of any pose sensor as a `Pose` (wrapping its heading)."""
    return reading if isinstance(reading, Pose) else Pose(reading.x, reading.y, reading.theta)


def _checked_pose(reading: object, source: object) -> Pose:
    """`as_pose`, with an error naming the sensor when the reading is no pose."""
    try:
        return as_pose(reading)  # type: ignore[arg-type]
    except (AttributeError, TypeError, ValueError) as error:
        raise SensorReadingError(
            f"pose sensor {type(source).__name__} returned {reading!r:.80}, not a pose with finite "
            f"x, y (m) and theta (rad): {error}"
        ) from None


def _read_within(sensor: PoseSensor, timeout: float | None) -> object:
    """``sensor.read_pose()``, given up after `timeout` s (in a helper thread; None: no limit)."""
    if timeout is None:
        return sensor.read_pose()
    answer: list[tuple[bool, object]] = []
    done = threading.Event()

    def read() -> None:
        try:
            answer.append((True, sensor.read_pose()))
        except BaseException as error:  # handed to the caller
            answer.append((False, error))
        finally:
            done.set()

    threading.Thread(target=read, name="pose-sensor-read", daemon=True).start()
    if not done.wait(timeout):
        raise SensorTimeoutError(f"pose sensor {type(sensor).__name__} did not answer within {timeout:g} s")
    ok, value = answer[0]
    if not ok:
        raise value  # type: ignore[misc]
    return value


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
    controller: Controller | None = None,
    truth: TruthSource | None = None,
    clock: Clock = WALL_CLOCK,
    localizer: Localizer | Localization | str | None = None,
    encoders: WheelOdometry | None = None,
    surface: str | None = None,
    seed: int | None = None,
    floor_resistance: FloorResistance | None = None,
    metadata: dict[str, Any] | None = None,
    journal: str | FilePath | None = None,
    listener: RunListener | None = None,
    sensor_timeout: float | None = DEFAULT_SENSOR_TIMEOUT,
) -> RunRecord:
    """Navigate `path` with `method` and record everything.

    Parameters
    ----------
    method : Method or str
        A method of `rlsdrive.run.methods.METHODS` (``open-loop``, ``umbmark``,
        ``feedback``, ``rls``, ``rls-robust``, ``rls-increments``).
    drive : DriveBase
        ``drive(command)`` blocks for ``command.duration`` s at
        ``command.wheels.right`` / ``.left`` rad/s, then stops; ``stop()``.
    sensor : PoseSensor
        ``read_pose()`` returns an object with ``.x``, ``.y`` (m) and ``.theta`` (rad).
    path : Path, optional
        The waypoints; the seed's ``thesis`` path by default.
    geometry : RobotGeometry
        Nominal geometry used by the controller and the estimator (X80Pro).
    config : ExperimentConfig, optional
        Speeds and estimator settings (the seed's table 4.1 by default).
    params : KinematicParams, optional
        The parameters used by the methods that do not adapt and the initial
        estimate of those that do; nominal (all 1) by default, required by
        the methods that need a calibration (``umbmark``).
    estimator : Estimator, optional
        For the adaptive methods: the estimator to update; by default the
        method's own, built from `config` by the table. Ignored by the
        methods that do not adapt.
    controller : Controller, optional
        The controller to follow the path with; by default the method's own.
    truth : TruthSource, optional
        Ground truth (simulation): true poses and parameters are recorded beside measured ones.
    clock : Clock
        The run's time and waits (the wall clock by default; the simulator
        passes itself, its time simulated). The localizer reads the sensor
        and waits through it.
    localizer : Localizer, Localization or str, optional
        How the robot is localized: a localization's name, or a localizer of
        your own; by default `ExperimentConfig.localization`. ``ekf-joint``
        always uses its own filter.
    encoders : WheelOdometry, optional
        The wheel encoders, for the filters; by default `drive` itself when it
        has them (``read_encoders``).
    surface, seed : optional
        Stored in the record's header.
    floor_resistance : FloorResistance, optional
        The floor's rolling resistance, stored in the header for the motor
        energy (none counted without it).
    metadata : dict, optional
        Free JSON-serialisable information stored in the header.
    journal : path, optional
        Also write the record to this file line by line as the run goes
        (`RecordJournal`), ending with how it ended: readable even if the
        process is killed.
    listener : RunListener, optional
        Told of the header, each waypoint and segment as they are recorded,
        and how the run ended (a dashboard's live view).
    sensor_timeout : float or None
        Seconds `sensor` may take to answer; beyond, the robot is stopped and
        the run ends with `SensorTimeoutError`. None reads without a limit
        (and without a helper thread): for sensors that cannot block, such
        as the simulator's.

    Returns
    -------
    RunRecord
        The complete record. The drive base is stopped on any error.

    Raises
    ------
    SensorError
        The sensor did not answer in time (`SensorTimeoutError`), answered no
        pose (`SensorReadingError`), or the measured pose jumped farther than
        the robot can drive (`SensorJumpError`).
    SegmentTooLongError
        The estimates diverged: the inverse kinematics asks for a segment
        longer than `ExperimentConfig.max_segment_duration`.
    """
    if sensor_timeout is not None and not (sensor_timeout > 0.0 and math.isfinite(sensor_timeout)):
        raise ValueError(f"sensor_timeout must be > 0 s or None, got {sensor_timeout!r}")
    spec = method_spec(method)
    steer = drive if isinstance(drive, SteeredDrive) else None
    stream = drive if isinstance(drive, VelocityDrive) else None
    if spec.tracks and stream is None:
        raise ValueError(
            f"{spec.method} tracks the path continuously and needs a drive base that takes streamed wheel "
            f"speeds (set_wheels(), rlsdrive.ports.VelocityDrive); {type(drive).__name__} has none"
        )
    if spec.tracks and controller is not None:
        raise ValueError(f"{spec.method} follows the path with its own tracker: pass no controller")
    config = config or ExperimentConfig()
    if config.heading_hold and steer is None:
        raise ValueError(
            f"heading hold needs a drive base that changes speeds on the move (hold(), "
            f"rlsdrive.ports.SteeredDrive); {type(drive).__name__} has none"
        )
    if spec.calibrated and params is None:
        raise ValueError(
            f"{spec.method} navigation needs the calibrated parameters: pass params=result.params"
        )
    path = path or thesis_path()
    initial = params or KinematicParams.nominal()
    current = _Current(initial)

    def read() -> Pose:
        return _checked_pose(_read_within(sensor, sensor_timeout), sensor)

    inputs = LocalizerInputs(
        read,
        clock,
        config.rest_window,
        encoders if encoders is not None else (drive if isinstance(drive, WheelOdometry) else None),
        geometry,
        current.params,
        initial,
        config.ekf,
    )
    located = _localizer(spec, localizer, config, inputs)
    if not spec.adapts:
        estimator = None
    elif estimator is None:
        estimator = spec.build_estimator(geometry, config, initial, located)
    current.estimator = estimator
    header = RunHeader(
        method=spec.method,
        path=path,
        geometry=geometry,
        config=config,
        initial_params=estimator.params if estimator else initial,
        started_at=datetime.now(UTC).isoformat(timespec="seconds"),
        surface=surface,
        seed=seed,
        floor_resistance=floor_resistance,
        metadata=dict(metadata or {}),
    )

    listeners = [RecordJournal(journal)] if journal is not None else []
    recorder = _Recorder(header, [*listeners, *([listener] if listener else [])])
    if spec.tracks:
        assert stream is not None  # refused above
        tracking = TrackingLoop(
            config, geometry, stream, read, located, truth, clock, estimator, current, inputs.encoders
        )
        return tracking.run(spec.build_tracker(path, config), recorder)
    loop = _Loop(spec, config, geometry, drive, steer, located, truth, clock, estimator, current)
    return loop.run(controller or spec.build_controller(path, geometry, config), recorder)


@dataclass(slots=True)
class _Current:
    """The run's current kinematic parameters, as the filters' odometry reads them.

    Those the segment being driven was planned with (the navigator's guard
    keeps them plausible), else the estimator's, else the initial ones.
    """

    initial: KinematicParams
    estimator: Estimator | None = None
    planned: KinematicParams | None = None

    def estimate(self) -> KinematicParams:
        """The estimator's parameters, or the initial ones when the method does not adapt."""
        return self.estimator.params if self.estimator is not None else self.initial

    def params(self) -> KinematicParams:
        return self.planned if self.planned is not None else self.estimate()


def _localizer(
    spec: MethodSpec,
    given: Localizer | Localization | str | None,
    config: ExperimentConfig,
    inputs: LocalizerInputs,
) -> Localizer:
    """The run's localizer: the method's own, the one given, or the one the config names."""
    if spec.localizer is not None:
        if given is not None:
            raise ValueError(f"{spec.method} localizes with its own filter: pass no localizer")
        return spec.localizer(inputs)
    if given is None or isinstance(given, Localization | str):
        return build_localizer(given or config.localization, inputs)
    return given


class _Recorder:
    """Collects the record and tells the listeners (the journal, a live view) as it goes."""

    def __init__(self, header: RunHeader, listeners: list[RunListener]) -> None:
        self.header = header
        self.waypoints: list[WaypointRecord] = []
        self.segments: list[SegmentRecord] = []
        self._listeners = listeners
        for listener in listeners:
            listener.header(header)

    def waypoint(self, waypoint: WaypointRecord) -> None:
        self.waypoints.append(waypoint)
        for listener in self._listeners:
            listener.waypoint(waypoint)

    def segment(self, segment: SegmentRecord) -> None:
        self.segments.append(segment)
        for listener in self._listeners:
            listener.segment(segment)

    def close(self, end: str) -> RunRecord:
        for listener in self._listeners:
            listener.close(end)
        return RunRecord(self.header, tuple(self.waypoints), tuple(self.segments), end)


@dataclass(frozen=True, slots=True)
class _Loop:
    """What one run is driven with: the method, the settings, the robot and its estimator."""

    spec: MethodSpec
    config: ExperimentConfig
    geometry: RobotGeometry
    drive: DriveBase
    steer: SteeredDrive | None
    localizer: Localizer
    truth: TruthSource | None
    clock: Clock
    estimator: Estimator | None
    current: _Current

    def run(self, controller: Controller, recorder: _Recorder) -> RunRecord:
        """Read the pose, plan, drive, read, update, record; until the controller is done.

        A waypoint is recorded when the controller leaves it: after its
        translation, or after the last corrective move towards it.
        """
        with ending(recorder.close, self.drive.stop) as closed:
            pose, true_pose = self._observe()
            recorder.waypoint(WaypointRecord(0, self.clock.now(), pose, true_pose))
            arrived: WaypointRecord | None = None
            while True:
                current = self.current.estimate()
                planned = controller.next_segment(pose, current)
                self.current.planned = planned.params if planned is not None else None
                if arrived is not None and (planned is None or not planned.corrective):
                    recorder.waypoint(arrived)
                    arrived = None
                if planned is None:
                    break
                if planned.command is not None:
                    segment = self._drive(len(recorder.segments), planned, current, pose, true_pose)
                    recorder.segment(segment)
                    pose, true_pose = segment.after, segment.true_after
                if planned.arrives or planned.corrective:
                    arrived = WaypointRecord(planned.target, self.clock.now(), pose, true_pose)
        return closed[0]

    def _observe(self) -> tuple[Pose, Pose | None]:
        measured = self.localizer.locate()
        return measured, (as_pose(self.truth.true_pose()) if self.truth else None)

    def _drive(
        self,
        index: int,
        planned: PlannedSegment,
        current: KinematicParams,
        pose: Pose,
        true_pose: Pose | None,
    ) -> SegmentRecord:
        """Drive one planned segment, measure it, update the estimator; the segment's record."""
        command = planned.command
        assert command is not None
        if command.duration > self.config.max_segment_duration:
            raise SegmentTooLongError(
                f"refusing to drive a {command.duration:.1f} s {planned.kind} "
                f"(limit {self.config.max_segment_duration} s) towards waypoint {planned.target}: "
                f"with (alpha, beta, gamma, psi) = {tuple(round(v, 3) for v in current.as_tuple())} "
                "the inverse kinematics asks for wheel speeds far beyond the limit"
            )
        t_start = self.clock.now()
        driven = self._play(planned, command, current)
        after, true_after = self._observe()
        # No robot covers more than its top speed allows: a longer move is the sensor's fault.
        reach = 2.0 * self.geometry.max_linear_speed * command.duration + JUMP_MARGIN
        moved = pose.distance_to(after)
        if moved > reach:
            raise SensorJumpError(
                f"the measured pose moved {moved:.2f} m during a {command.duration:.2f} s {planned.kind} "
                f"(at most {reach:.2f} m at {self.geometry.max_linear_speed:g} m/s): a pose sensor fault"
            )
        velocity = measure_velocity(pose, after, driven.duration, self.config.speed_measure)
        update, estimate = NO_UPDATE, None
        if self.estimator is not None:
            if planned.corrective:
                update = UpdateOutcome(OutcomeKind.SKIPPED, "corrective move")
            elif self.spec.gated and driven.duration < self.config.min_update_duration:
                update = UpdateOutcome(
                    OutcomeKind.SKIPPED, f"shorter than {self.config.min_update_duration} s"
                )
            else:
                estimate = self.estimator.update(
                    MotionSample(driven.wheels, driven.duration, velocity, pose, after)
                )
                update = self.estimator.last_outcome
        return SegmentRecord(
            index=index,
            kind=planned.kind,
            target=planned.target,
            wanted=planned.wanted.velocity,
            wanted_duration=planned.wanted.duration,
            command=driven,
            t_start=t_start,
            t_end=self.clock.now(),
            before=pose,
            after=after,
            true_before=true_pose,
            true_after=true_after,
            measured_velocity=velocity,
            update=update,
            estimate=estimate,
            fallback=planned.fallback,
            true_params=self.truth.true_params() if self.truth else None,
        )

    def _play(self, planned: PlannedSegment, command: DriveCommand, current: KinematicParams) -> DriveCommand:
        """Drive `command`: whole, or in slices when the leg is steered or a filter follows it.

        Returns what was driven: the slices' mean wheel speeds (the estimator's
        sample) and the total duration.
        """
        held = (
            planned.heading if self.config.heading_hold and planned.kind is SegmentKind.TRANSLATION else None
        )
        if self.steer is None or not (held is not None or self.localizer.follows_motion):
            self.drive.drive(command)
            return command
        slices = max(math.ceil(command.duration / self.config.track_period - 1e-9), 1)
        dt = command.duration / slices
        hold = (
            None
            if held is None
            else HeadingHold(
                command.wheels, held, planned.params or current, self.geometry, self.config.heading_gain
            )
        )
        right = left = 0.0
        for _ in range(slices):
            estimate = self.localizer.track()
            wheels = command.wheels if hold is None else hold.steer(estimate, dt)
            self.steer.hold(DriveCommand(wheels, dt))
            right, left = right + wheels.right, left + wheels.left
        self.steer.come_to_rest()
        return DriveCommand(WheelSpeeds(right / slices, left / slices), command.duration)
