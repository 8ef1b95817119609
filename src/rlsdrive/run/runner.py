"""One runner that drives any drive base with any pose sensor along a path.

The loop reads in one screen: read the pose; ask the controller for the next
segment; drive it; read the pose; update the estimator; record; repeat until
the controller has nothing more (`rlsdrive.run.legs`, or
`rlsdrive.run.tracking` for a controller that tracks the path continuously).
What the controller and the estimator are comes from the method's parts
(`rlsdrive.run.methods`), built by `rlsdrive.run.build`.
"""

from __future__ import annotations

import logging
from datetime import UTC, datetime

from rlsdrive.datatypes import KinematicParams, Pose
from rlsdrive.localization import Localization, LocalizerInputs
from rlsdrive.localization import localizer as build_localizer
from rlsdrive.paths import WaypointPath, thesis_path
from rlsdrive.ports import DriveBase, Localizer, PoseSensor, SteeredDrive, VelocityDrive, WheelOdometry
from rlsdrive.run.build import build_controller, build_estimator, build_own_localizer
from rlsdrive.run.legs import JUMP_MARGIN, LegLoop, SegmentTooLongError
from rlsdrive.run.methods import Method
from rlsdrive.run.options import Parts, RobotSetup, RunLog
from rlsdrive.run.progress import CurrentParams, Recorder
from rlsdrive.run.record import RecordJournal, RunHeader, RunListener, RunRecord
from rlsdrive.run.sensing import (
    DEFAULT_SENSOR_TIMEOUT,
    SensorError,
    SensorJumpError,
    SensorReadingError,
    SensorTimeoutError,
    as_pose,
    checked_pose,
    read_within,
)
from rlsdrive.run.tracking import TrackingLoop
from rlsdrive.settings import ExperimentConfig

__all__ = [
    "DEFAULT_SENSOR_TIMEOUT",
    "JUMP_MARGIN",
    "Parts",
    "RobotSetup",
    "RunLog",
    "SegmentTooLongError",
    "SensorError",
    "SensorJumpError",
    "SensorReadingError",
    "SensorTimeoutError",
    "as_pose",
    "run_experiment",
]

_LOG = logging.getLogger(__name__)


def run_experiment(
    method: Method | str,
    drive: DriveBase,
    sensor: PoseSensor,
    path: WaypointPath | None = None,
    *,
    config: ExperimentConfig | None = None,
    params: KinematicParams | None = None,
    robot: RobotSetup | None = None,
    parts: Parts | None = None,
    log: RunLog | None = None,
) -> RunRecord:
    """Navigate `path` with `method` and record everything.

    Parameters
    ----------
    method : Method or str
        A `Method`, or its name: a preset (``open-loop``, ``rls``,
        ``pursuit-ekf-joint``, ...) or a composition
        (``pursuit+rls-increments+umbmark-scaled``, `Method.parse`).
    drive : DriveBase
        ``drive(command)`` blocks for ``command.duration`` s at
        ``command.wheels.right`` / ``.left`` rad/s, then stops; ``stop()``.
    sensor : PoseSensor
        ``read_pose()`` returns an object with ``.x``, ``.y`` (m) and ``.theta`` (rad).
    path : Path, optional
        The waypoints; the thesis's ``thesis`` path by default.
    config : ExperimentConfig, optional
        Every component's settings (the thesis's table 4.1 by default).
    params : KinematicParams, optional
        The parameters the methods that do not adapt drive with, and the
        initial estimate of those that do; nominal (all 1) by default,
        required by a calibrated start (``umbmark``).
    robot : RobotSetup, optional
        Geometry, clock, encoders, ground truth and the sensor's time limit
        (the X80Pro on the wall clock, read within 5 s, by default).
    parts : Parts, optional
        An estimator, controller or localizer of your own in place of the method's.
    log : RunLog, optional
        The header's surface, seed, floor resistance and metadata; a journal
        file and a listener told of the run as it goes.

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
        longer than the navigator's ``max_segment_duration``.

    Examples
    --------
    A robot of your own needs ``drive``, ``stop`` and ``read_pose`` (and, to be
    simulated in its own time, ``now`` and ``sleep``):

    >>> from rlsdrive import Method, Pose, X80PRO, run_experiment, thesis_path
    >>> from rlsdrive.kinematics import body_velocity, integrate_pose
    >>> from rlsdrive.run.options import RobotSetup
    >>> class Robot:
    ...     def __init__(self):
    ...         self.pose, self.t = Pose(0.0, 0.0, 0.0), 0.0
    ...     def drive(self, command):
    ...         velocity = body_velocity(command.wheels, X80PRO)
    ...         self.pose = integrate_pose(self.pose, velocity, command.duration)
    ...         self.t += command.duration
    ...     def stop(self): pass
    ...     def read_pose(self): return self.pose
    ...     def now(self): return self.t
    ...     def sleep(self, seconds): self.t += seconds
    >>> robot = Robot()
    >>> record = run_experiment(Method.RLS, robot, robot, thesis_path(), robot=RobotSetup(clock=robot))
    >>> record.end, len(record.waypoints)
    ('completed', 15)
    """
    method = Method.parse(method)
    robot, parts, log = robot or RobotSetup(), parts or Parts(), log or RunLog()
    config = config or ExperimentConfig()
    _refuse_mismatches(method, drive, config, params, parts)
    path = path or thesis_path()
    initial = params or KinematicParams.nominal()
    current = CurrentParams(initial)
    timeout = robot.sensor_timeout

    def read() -> Pose:
        return checked_pose(read_within(sensor, timeout), sensor)

    encoders = robot.encoders if robot.encoders is not None else _encoders_of(drive)
    inputs = LocalizerInputs(
        read,
        robot.clock,
        config.localizer.rest_window,
        encoders,
        robot.geometry,
        current.params,
        initial,
        config.localizer.ekf,
    )
    located = _localizer(method, parts.localizer, config, inputs)
    estimator = None
    if method.adapts:
        estimator = parts.estimator or build_estimator(method, robot.geometry, config, initial, located)
    current.estimator = estimator
    header = RunHeader(
        method=method,
        path=path,
        geometry=robot.geometry,
        config=config,
        initial_params=estimator.params if estimator else initial,
        started_at=datetime.now(UTC).isoformat(timespec="seconds"),
        surface=log.surface,
        seed=log.seed,
        floor_resistance=log.floor_resistance,
        metadata=dict(log.metadata),
    )
    listeners: list[RunListener] = [RecordJournal(log.journal)] if log.journal is not None else []
    recorder = Recorder(header, [*listeners, *([log.listener] if log.listener else [])])
    _LOG.debug(
        "run %s along %s (%d waypoints), localized by %s, starting from %s",
        method, path.name, len(path.waypoints), type(located).__name__, header.initial_params,
    )  # fmt: skip
    if method.tracks:
        assert isinstance(drive, VelocityDrive)  # refused above
        tracking = TrackingLoop(
            config,
            robot.geometry,
            drive,
            read,
            located,
            robot.truth,
            robot.clock,
            estimator,
            current,
            encoders,
        )
        return tracking.run(build_controller(method, path, robot.geometry, config), recorder)
    steer = drive if isinstance(drive, SteeredDrive) else None
    loop = LegLoop(
        method, config, robot.geometry, drive, steer, located, robot.truth, robot.clock, estimator, current
    )
    return loop.run(parts.controller or build_controller(method, path, robot.geometry, config), recorder)


def _encoders_of(drive: DriveBase) -> WheelOdometry | None:
    return drive if isinstance(drive, WheelOdometry) else None


def _refuse_mismatches(
    method: Method, drive: DriveBase, config: ExperimentConfig, params: KinematicParams | None, parts: Parts
) -> None:
    """Refuse, before anything moves, a method the drive base or the arguments cannot run."""
    if method.tracks and not isinstance(drive, VelocityDrive):
        raise ValueError(
            f"{method} tracks the path continuously and needs a drive base that takes streamed wheel "
            f"speeds (set_wheels(), rlsdrive.ports.VelocityDrive); {type(drive).__name__} has none"
        )
    if method.tracks and parts.controller is not None:
        raise ValueError(f"{method} follows the path with its own tracker: pass no controller")
    if config.navigator.heading_hold and not isinstance(drive, SteeredDrive):
        raise ValueError(
            f"heading hold needs a drive base that changes speeds on the move (hold(), "
            f"rlsdrive.ports.SteeredDrive); {type(drive).__name__} has none"
        )
    if method.calibrated and params is None:
        raise ValueError(f"{method} navigation needs the calibrated parameters: pass params=result.params")


def _localizer(
    method: Method,
    given: Localizer | Localization | str | None,
    config: ExperimentConfig,
    inputs: LocalizerInputs,
) -> Localizer:
    """Return the run's localizer: the method's own, the one given, or the one the config names."""
    own = build_own_localizer(method, inputs)
    if own is not None:
        if given is not None:
            raise ValueError(f"{method} localizes with its own filter: pass no localizer")
        return own
    if given is None or isinstance(given, Localization | str):
        return build_localizer(given or config.localizer.localization, inputs)
    return given
