"""Continuous path tracking: the control loop of the trackers' methods (``pursuit``, ``mpc``).

Every control tick (`ExperimentConfig.control_rate`): the localizer's pose;
the tracker's body velocity (`ports.PathTracker`); the wheel speeds from
the *current* alpha..psi through the inverse kinematics (eq. 3.27-3.28),
saturated; streamed to the drive base (`ports.VelocityDrive`) and held until
one period has passed since the tick began. The methods of one tracker differ only in where
alpha..psi come from.

Every `ExperimentConfig.update_window` s the estimator gets one sample: the
wheels' mean speeds from the encoders' increment over the window and the
body velocity from the raw position and compass readings at its ends, its
speed along the arc (`SpeedMeasure.ARC`). Everything is referred to the
positions' age (`EkfSettings.position_latency`): the encoders' and the
compass's window are shifted back by it, so wheels, heading and position
describe the same stretch of motion. A window is skipped where the model
cannot read it: a position at either end stale (unchanged for `STALE_AFTER`
s: a dropout keeps the last one readable), positions that jumped farther
than the robot can drive, or wheel speeds changing by more than
`STEADY_CHANGE` of the largest (a transient: the model has no dynamics).
The window is recorded as a segment of kind ``tracking`` holding its ticks'
poses (for the cross-track error) and, after its command, the tracker's lookahead point and
rotating flag. A waypoint is recorded when the tracker's progress passes it; the
last one once the robot has come to rest at the goal.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from rlsdrive.angles import angle_diff
from rlsdrive.control.turn_and_go import plausible
from rlsdrive.datatypes import (
    BodyVelocity,
    DriveCommand,
    EncoderReading,
    KinematicParams,
    MotionSample,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity
from rlsdrive.kinematics import saturate, wheel_speeds
from rlsdrive.paths import SegmentKind
from rlsdrive.ports import (
    NO_UPDATE,
    Clock,
    Estimator,
    Localizer,
    OutcomeKind,
    PathTracker,
    TruthSource,
    UpdateOutcome,
    VelocityDrive,
    WheelOdometry,
)
from rlsdrive.run.record import RunRecord, SegmentRecord, TrackSample, WaypointRecord, ending
from rlsdrive.settings import ExperimentConfig

__all__ = [
    "PROGRESS_RADIUS",
    "PROGRESS_TIME",
    "STALE_AFTER",
    "STEADY_CHANGE",
    "TrackingLoop",
    "TrackingTimeoutError",
    "tracking_time_limit",
]

STEADY_CHANGE = 0.25
"""A window whose commanded wheel speeds change by more than this share of the largest is a transient:
it does not update the estimator."""

PROGRESS_RADIUS = 0.5
"""m: the robot must move this far (Nav2's simple progress checker, `required_movement_radius`) ..."""

PROGRESS_TIME = 10.0
"""s: ... within this long, or the run is abandoned as stalled (`movement_time_allowance`)."""

STALE_AFTER = 0.2
"""s: a position reading unchanged for longer than this is stale (a dropout keeps the last one
readable); a window with a stale end does not update the estimator (Marvelmind sends 16 a second)."""

_STALL = 30.0
"""s: the time allowance of a tracking run beyond ten times its path's length at the desired speed."""


class TrackingTimeoutError(RuntimeError):
    """A tracking run stalled (Nav2's progress check) or did not reach its goal within its time limit;
    the robot was stopped."""


def tracking_time_limit(length: float, config: ExperimentConfig) -> float:
    """Return the longest a tracking run along a path of `length` m may take, in s."""
    return 10.0 * length / config.tracker.pursuit.desired_linear_vel + _STALL


class _Recorder(Protocol):
    def waypoint(self, waypoint: WaypointRecord) -> None: ...
    def segment(self, segment: SegmentRecord) -> None: ...
    def close(self, end: str) -> RunRecord: ...


class _Params(Protocol):
    """The run's parameters: the estimator's (or initial) and those the last tick was driven with."""

    planned: KinematicParams | None

    def estimate(self) -> KinematicParams: ...


@dataclass(slots=True)
class _Window:
    """The control ticks of one estimation window, as they come."""

    t_start: float
    before: Pose
    true_before: Pose | None
    fresh: bool = True
    ticks: list[TrackSample] = field(default_factory=list)
    right: float = 0.0
    left: float = 0.0
    linear: float = 0.0
    angular: float = 0.0
    fallback: bool = False
    first: WheelSpeeds | None = None
    last: WheelSpeeds | None = None

    def add(self, sample: TrackSample, wheels: WheelSpeeds, velocity: BodyVelocity, fallback: bool) -> None:
        self.first = self.first or wheels
        self.last = wheels
        self.ticks.append(sample)
        self.right += wheels.right
        self.left += wheels.left
        self.linear += velocity.linear
        self.angular += velocity.angular
        self.fallback = self.fallback or fallback


@dataclass(slots=True)
class TrackingLoop:
    """What one tracking run is driven with; `run` drives it."""

    config: ExperimentConfig
    geometry: RobotGeometry
    drive: VelocityDrive
    read: Callable[[], Pose]
    localizer: Localizer
    truth: TruthSource | None
    clock: Clock
    estimator: Estimator | None
    current: _Params
    encoders: WheelOdometry | None
    _last_good: KinematicParams = field(default_factory=KinematicParams.nominal)
    _odometry: list[EncoderReading] = field(default_factory=list)
    _readings: list[tuple[float, Pose]] = field(default_factory=list)
    _changed_at: float = 0.0

    def run(self, tracker: PathTracker, recorder: _Recorder) -> RunRecord:
        """Track the path to its end; the record (the drive base stopped on any error)."""
        period = 1.0 / self.config.tracker.control_rate
        per_window = max(1, round(self.config.tracker.update_window * self.config.tracker.control_rate))
        along = tracker.vertices
        limit = tracking_time_limit(along[-1], self.config)
        with ending(recorder.close, self.drive.stop) as closed:
            pose = self.localizer.locate()
            start = self.clock.now()
            recorder.waypoint(WaypointRecord(0, start, pose, self._true()))
            self._last_good = self.current.estimate()
            self._log_odometry()
            window = self._open_window()
            passed = 1
            index = 0
            anchor, anchored = pose, start  # the progress check's last checkpoint
            while True:
                tick = self.clock.now()
                pose = self.localizer.track()
                now = self.clock.now()
                if pose.distance_to(anchor) >= PROGRESS_RADIUS:
                    anchor, anchored = pose, now
                elif now - anchored > PROGRESS_TIME:
                    raise TrackingTimeoutError(
                        f"stalled: the robot moved less than {PROGRESS_RADIUS} m in {PROGRESS_TIME:g} s "
                        f"({tracker.remaining:.2f} m of the path left)"
                    )
                if now - start > limit:
                    raise TrackingTimeoutError(
                        f"the tracker did not reach the goal of the {along[-1]:.1f} m path within "
                        f"{limit:.0f} s ({tracker.remaining:.2f} m left)"
                    )
                true = self._true()
                velocity = tracker.command(pose, period)
                sample = TrackSample(now, pose, true, tracker.lookahead, tracker.rotating)
                # Waypoints 1..l-1 when the progress passes them; the last once at rest.
                while passed < len(along) - 1 and tracker.progress >= along[passed]:
                    recorder.waypoint(WaypointRecord(passed, now, pose, sample.true))
                    passed += 1
                if velocity is None:
                    break
                params, fallback = self._guarded(self.current.estimate())
                self.current.planned = params
                wheels = saturate(
                    wheel_speeds(velocity, self.geometry, params), self.geometry.max_wheel_speed
                )
                self.drive.set_wheels(wheels)
                # The tick's own work is taken from the wait, so a busy machine stretches the period by
                # the sleep's lateness alone (in simulation no time passes while computing: period).
                self.clock.sleep(max(period - (self.clock.now() - tick), 0.0))
                self._log_odometry()
                window.add(sample, wheels, velocity, fallback)
                if len(window.ticks) >= per_window:
                    recorder.segment(self._close(window, index, passed))
                    index += 1
                    window = self._open_window()
            if window.ticks:  # closed at the last tick, before the stop: its time is the ticks'
                recorder.segment(self._close(window, index, passed))
            self.drive.stop()
            final = self.localizer.locate()
            for k in range(passed, len(along)):
                recorder.waypoint(WaypointRecord(k, self.clock.now(), final, self._true()))
        return closed[0]

    def _true(self) -> Pose | None:
        if self.truth is None:
            return None
        t = self.truth.true_pose()
        return t if isinstance(t, Pose) else Pose(t.x, t.y, t.theta)

    def _guarded(self, params: KinematicParams) -> tuple[KinematicParams, bool]:
        """Return the estimate if plausible, else the last plausible one (flagged)."""
        if not self.config.navigator.guard_kinematics or plausible(params):
            self._last_good = params
            return params, False
        return self._last_good, True

    def _log_odometry(self) -> None:
        """Log the encoders and the raw reading at this tick (the windows' shifted ends)."""
        if self.encoders is not None:
            self._odometry.append(self.encoders.read_encoders())
        now, reading = self.clock.now(), self.read()
        if not self._readings or (reading.x, reading.y) != (self._readings[-1][1].x, self._readings[-1][1].y):
            self._changed_at = now
        self._readings.append((now, reading))

    def _fresh(self) -> bool:
        """Whether the position reading changed lately (not a dropout's stale last position)."""
        return self.clock.now() - self._changed_at <= STALE_AFTER

    def _open_window(self) -> _Window:
        return _Window(self.clock.now(), self._reading(), self._true(), self._fresh())

    def _reading(self) -> Pose:
        """Return the newest position with the compass's heading of one position age ago (from the log)."""
        now, newest = self._readings[-1]
        lagged = now - self.config.localizer.ekf.position_latency
        log = self._readings
        k = len(log) - 1
        while k > 0 and log[k - 1][0] >= lagged:
            k -= 1
        if k == 0 or log[k][0] == lagged:
            heading = log[k][1].theta
        else:
            (t0, p0), (t1, p1) = log[k - 1], log[k]
            heading = p0.theta + (lagged - t0) / (t1 - t0) * angle_diff(p1.theta, p0.theta)
        self._readings = log[max(0, k - 1) :]
        return Pose(newest.x, newest.y, heading)

    def _close(self, window: _Window, index: int, target: int) -> SegmentRecord:
        """Return the window's segment: its sample for the estimator, the update, the ticks."""
        t_end = self.clock.now()
        duration = t_end - window.t_start
        after, true_after = self._reading(), self._true()
        count = len(window.ticks)
        commanded = WheelSpeeds(window.right / count, window.left / count)
        measured = measure_velocity(window.before, after, duration, SpeedMeasure.ARC)
        update, estimate = NO_UPDATE, None
        if self.estimator is not None:
            skipped = self._skip(window, after, duration)
            if skipped:
                update = UpdateOutcome(OutcomeKind.SKIPPED, skipped)
            else:
                turned = self._wheels(window.t_start, t_end) or commanded
                estimate = self.estimator.update(
                    MotionSample(turned, duration, measured, window.before, after)
                )
                update = self.estimator.last_outcome
        # Keep what a later window (starting now) can still need.
        horizon = t_end - self.config.localizer.ekf.position_latency - 1.0
        self._odometry = [r for r in self._odometry if r.time >= horizon] or self._odometry[-1:]
        return SegmentRecord(
            index=index,
            kind=SegmentKind.TRACKING,
            target=target,
            wanted=BodyVelocity(window.linear / count, window.angular / count),
            wanted_duration=duration,
            command=DriveCommand(commanded, duration),
            t_start=window.t_start,
            t_end=t_end,
            before=window.before,
            after=after,
            true_before=window.true_before,
            true_after=true_after,
            measured_velocity=measured,
            update=update,
            estimate=estimate,
            fallback=window.fallback,
            true_params=self.truth.true_params() if self.truth else None,
            track=tuple(window.ticks),
        )

    def _skip(self, window: _Window, after: Pose, duration: float) -> str:
        """Why the window cannot update the estimator ('' if it can)."""
        before = window.before
        if not (window.fresh and self._fresh()):
            return "no fresh position"
        lag = self.config.localizer.ekf.position_latency
        first, last = window.first, window.last
        if len(self._odometry) >= 2:  # the wheels' own speeds, at the shifted window's ends
            first = _rate_at(self._odometry, window.t_start - lag)
            last = _rate_at(self._odometry, window.t_start + duration - lag)
        if first is not None and last is not None:
            # The model has no dynamics: a window whose wheel speeds change much is a transient,
            # which the positions' latency and sampling would misread.
            scale = max(first.largest, last.largest, 1.0)
            change = max(abs(last.right - first.right), abs(last.left - first.left))
            if change > STEADY_CHANGE * scale:
                return "wheels changing"
        moved = before.distance_to(after)
        if moved > 2.0 * self.geometry.max_linear_speed * duration:
            return "position jump"
        return ""

    def _wheels(self, t_start: float, t_end: float) -> WheelSpeeds | None:
        """Mean wheel speeds from the encoders over the window shifted by the positions' latency."""
        log = self._odometry
        if len(log) < 2:
            return None
        lag = self.config.localizer.ekf.position_latency
        start, stop = _rotation_at(log, t_start - lag), _rotation_at(log, t_end - lag)
        span = stop[2] - start[2]
        if span <= 0.0:
            return None
        return WheelSpeeds((stop[0] - start[0]) / span, (stop[1] - start[1]) / span)


def _rotation_at(log: list[EncoderReading], t: float) -> tuple[float, float, float]:
    """(right, left, time) of the wheels' rotation at time `t`, linear between readings, clamped."""
    if t <= log[0].time:
        first = log[0]
        return first.right, first.left, first.time
    for a, b in itertools.pairwise(log):
        if b.time >= t:
            share = 0.0 if b.time == a.time else (t - a.time) / (b.time - a.time)
            return a.right + share * (b.right - a.right), a.left + share * (b.left - a.left), t
    last = log[-1]
    return last.right, last.left, last.time


def _rate_at(log: list[EncoderReading], t: float) -> WheelSpeeds:
    """Return the wheels' speeds (rad/s) over the logged interval holding `t` (the nearest at the ends)."""
    k = next((i for i in range(1, len(log)) if log[i].time >= t), len(log) - 1)
    a, b = log[k - 1], log[k]
    span = b.time - a.time
    if span <= 0.0:
        return WheelSpeeds(0.0, 0.0)
    return WheelSpeeds((b.right - a.right) / span, (b.left - a.left) / span)
