"""The small protocols that drive bases, sensors, estimators and controllers implement.

The simulator (`rlsdrive.sim`) and real hardware implement the same ports, so
the runner never knows which one it drives; the estimators of
`rlsdrive.estimation` and the controllers of `rlsdrive.control` implement the
two ports the runner asks for a plan and an estimate.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol, runtime_checkable

from rlsdrive.datatypes import (
    BodyVelocity,
    DriveCommand,
    EncoderReading,
    KinematicParams,
    MotionSample,
    Point,
    Pose,
    WheelSpeeds,
)
from rlsdrive.paths import SegmentKind, SpeedCommand

__all__ = [
    "APPLIED",
    "NO_UPDATE",
    "Clock",
    "Controller",
    "DriveBase",
    "Estimator",
    "Haltable",
    "HaltedError",
    "Localizer",
    "OutcomeKind",
    "PathTracker",
    "PlannedSegment",
    "PoseLike",
    "PoseSensor",
    "SteeredDrive",
    "TruthSource",
    "UpdateOutcome",
    "VelocityDrive",
    "WheelOdometry",
]


@dataclass(frozen=True, slots=True)
class PlannedSegment:
    """One rotation or translation, as wanted and as commanded.

    Attributes
    ----------
    kind : SegmentKind
        Rotation or translation.
    target : int
        Index of the waypoint the leg heads to.
    wanted : SpeedCommand
        The element of C_vit: wanted body velocity and duration.
    command : DriveCommand or None
        Wheel speeds and duration to drive; None when there is nothing to
        drive (a rotation by less than the navigator's ``min_rotation``).
    fallback : bool
        True when the given parameters were implausible and the command was
        computed with the last good ones (or nominal) instead.
    params : KinematicParams or None
        The parameters the command was computed with (a steered leg keeps to them).
    heading : float or None
        For a translation, the heading it was aimed at, in rad: the heading a
        steered leg holds.
    corrective : bool
        A corrective move towards a waypoint already aimed at (it does not
        update the estimator).
    """

    kind: SegmentKind
    target: int
    wanted: SpeedCommand
    command: DriveCommand | None
    fallback: bool = False
    params: KinematicParams | None = None
    heading: float | None = None
    corrective: bool = False

    @property
    def arrives(self) -> bool:
        """True for the translation that ends at the target waypoint."""
        return self.kind is SegmentKind.TRANSLATION


class PoseLike(Protocol):
    """Anything with a planar pose: ``x``, ``y`` in m and ``theta`` in rad."""

    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def theta(self) -> float: ...


@runtime_checkable
class DriveBase(Protocol):
    """A robot base that plays wheel-speed commands.

    Examples
    --------
    Any object with these methods is one (a structural protocol):

    >>> from rlsdrive.ports import DriveBase
    >>> class Base:
    ...     def drive(self, command): pass
    ...     def stop(self): pass
    >>> isinstance(Base(), DriveBase)
    True
    """

    def drive(self, command: DriveCommand) -> None:
        """Hold ``command.wheels`` (rad/s) for ``command.duration`` s, then stop; blocks."""
        ...

    def stop(self) -> None:
        """Stop the wheels now."""
        ...


class HaltedError(RuntimeError):
    """The drive base was halted (by a watchdog, a signal, an operator) and is latched."""


@runtime_checkable
class Haltable(Protocol):
    """A drive base with an emergency halt that latches (the watchdog's, the operator's Stop)."""

    halted: str | None
    """Why the base is halted, or None."""

    def halt(self, reason: str) -> None:
        """Stop and latch, from any thread: every later motion raises `HaltedError` until `rearm`."""
        ...

    def rearm(self) -> None:
        """Clear the latch (an explicit operator decision)."""
        ...


@runtime_checkable
class SteeredDrive(Protocol):
    """A drive base that can change its wheel speeds on the move (optional: for steering a leg)."""

    def hold(self, command: DriveCommand) -> None:
        """Hold ``command.wheels`` (rad/s) for ``command.duration`` s and return *without* stopping."""
        ...

    def come_to_rest(self) -> None:
        """Stop the wheels and return once the robot stands still (as `DriveBase.drive` ends)."""
        ...


@runtime_checkable
class VelocityDrive(Protocol):
    """A drive base that takes wheel speeds as a stream (continuous tracking, at a control rate).

    `set_wheels` commands speeds now and returns; the base holds them (re-sending
    them as its link needs) until the next call or `stop`, while the run's
    `Clock` lets time pass (on the simulator, `sleep` advances the plant with
    them held). A halted base (watchdog, signal, operator) stops the wheels at
    once and every later `set_wheels` raises `HaltedError`.
    """

    def set_wheels(self, wheels: WheelSpeeds) -> None:
        """Command `wheels` (rad/s) now, held until the next call or `stop`."""
        ...

    def stop(self) -> None:
        """Stop the wheels (the stream ends)."""
        ...


@runtime_checkable
class Clock(Protocol):
    """The time a run is measured and waited in: simulated, or the wall clock on a bench.

    Examples
    --------
    >>> from rlsdrive.clock import WALL_CLOCK
    >>> from rlsdrive.ports import Clock
    >>> isinstance(WALL_CLOCK, Clock)
    True
    """

    def now(self) -> float:
        """Return the time now, in s (monotonic)."""
        ...

    def sleep(self, duration: float) -> None:
        """Let `duration` s pass (the simulator advances its own time)."""
        ...


@runtime_checkable
class PoseSensor(Protocol):
    """A source of measured poses (positioning system plus compass, for instance).

    Examples
    --------
    >>> from rlsdrive import Pose
    >>> from rlsdrive.ports import PoseSensor
    >>> class Beacons:
    ...     def read_pose(self): return Pose(0.1, 0.2, 0.0)
    >>> isinstance(Beacons(), PoseSensor)
    True
    """

    def read_pose(self) -> PoseLike:
        """Return the latest measured pose, in the world frame."""
        ...


@runtime_checkable
class Localizer(Protocol):
    """Where the robot is, from its sensors (one reading, a rest window averaged, a Kalman filter ...)."""

    def locate(self) -> Pose:
        """Return the robot's pose now, the robot standing still."""
        ...

    def track(self) -> Pose:
        """Return the best pose it has while the robot moves (the newest reading, or a filter's estimate)."""
        ...

    @property
    def follows_motion(self) -> bool:
        """True when `track` should be called all along a leg (a filter integrating the odometry)."""
        ...


@runtime_checkable
class WheelOdometry(Protocol):
    """Wheel encoders, where the robot has them (optional: robots without keep working)."""

    def read_encoders(self) -> EncoderReading:
        """Each wheel's rotation so far, in rad, as its encoder counts it (slip is invisible to it)."""
        ...


@runtime_checkable
class TruthSource(Protocol):
    """Ground truth, which only a simulator (or a motion-capture rig) has."""

    def true_pose(self) -> PoseLike:
        """Return the robot's true pose now."""
        ...

    def true_params(self) -> KinematicParams | None:
        """Return the kinematic parameters the robot really has where it stands now, if known."""
        ...


class OutcomeKind(StrEnum):
    """What became of a segment's estimator update."""

    NONE = "none"  # nothing was tried: no estimator, or no update yet
    SKIPPED = "skipped"  # the runner kept the segment from the estimator (the reason says why)
    APPLIED = "applied"  # folded into the estimate
    REJECTED = "rejected"  # the estimator refused the sample, its state untouched (the reason says why)
    JOINT = "joint"  # the joint filter folds in every reading as it comes, not segment by segment


@dataclass(frozen=True, slots=True)
class UpdateOutcome:
    """An update's outcome: its kind and a reason (why skipped or rejected, or a note such as
    ``change detected``), or one outcome per channel of an estimator with several (``linear``,
    ``angular``).

    ``str()`` is the record's wording: ``applied``, ``skipped: corrective move``,
    ``linear applied; angular rejected: outlier``; `rlsdrive.run.record.codec` reads it back.
    """

    kind: OutcomeKind
    reason: str = ""
    channels: tuple[tuple[str, UpdateOutcome], ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.kind, OutcomeKind):
            raise ValueError(f"UpdateOutcome.kind must be an OutcomeKind, got {self.kind!r}")
        if not isinstance(self.reason, str) or any(c in self.reason for c in ";\n"):
            raise ValueError(
                f"UpdateOutcome.reason must be text without ';' or newlines, got {self.reason!r}"
            )
        for name, channel in self.channels:
            if not name or not name.isidentifier() or channel.channels:
                raise ValueError(f"UpdateOutcome.channels: {name!r} must be a word with a plain outcome")
        if self.channels and self.reason:
            raise ValueError("UpdateOutcome: a reason belongs to each channel, not to their whole")

    @classmethod
    def of_channels(cls, channels: tuple[tuple[str, UpdateOutcome], ...]) -> UpdateOutcome:
        """Combine several channels' outcomes: applied where any channel applied, else rejected."""
        applied = any(c.kind is OutcomeKind.APPLIED for _, c in channels)
        return cls(OutcomeKind.APPLIED if applied else OutcomeKind.REJECTED, channels=channels)

    def __str__(self) -> str:
        if self.channels:
            return "; ".join(f"{name} {channel}" for name, channel in self.channels)
        return f"{self.kind}: {self.reason}" if self.reason else str(self.kind)


NO_UPDATE = UpdateOutcome(OutcomeKind.NONE)
APPLIED = UpdateOutcome(OutcomeKind.APPLIED)


@runtime_checkable
class Estimator(Protocol):
    """An online estimator of the kinematic parameters.

    Examples
    --------
    The thesis's RLS is one:

    >>> from rlsdrive import X80PRO
    >>> from rlsdrive.estimation import KinematicRLS
    >>> from rlsdrive.ports import Estimator
    >>> isinstance(KinematicRLS(X80PRO), Estimator)
    True
    """

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        ...

    @property
    def last_outcome(self) -> UpdateOutcome:
        """What the last update did (applied, or rejected and why); stored in the record."""
        ...

    def update(self, sample: MotionSample) -> KinematicParams:
        """Fold in one measured segment and return the new estimate."""
        ...


@runtime_checkable
class Controller(Protocol):
    """Plans the motion along a path, one segment at a time (the turn-and-go navigator, say)."""

    @property
    def finished(self) -> bool:
        """True once every segment of the path has been planned."""
        ...

    def next_segment(self, pose: Pose, params: KinematicParams) -> PlannedSegment | None:
        """Return the next segment from the measured `pose` with the parameters `params`; None when done."""
        ...


class PathTracker(Protocol):
    """Follows a path continuously, one body velocity per control tick (regulated pure pursuit, the MPC)."""

    lookahead: Point | None
    """The point the last command steered towards (pursuit's carrot, Nav2's ``lookahead_point``), or None."""
    rotating: bool
    """Whether the last command turns on the spot (rotate to heading)."""

    @property
    def vertices(self) -> tuple[float, ...]:
        """Path length from the start to each waypoint, in m."""
        ...

    @property
    def progress(self) -> float:
        """Path length up to the progress point, in m."""
        ...

    @property
    def remaining(self) -> float:
        """Path length from the progress point to the end, in m."""
        ...

    def command(self, pose: Pose, dt: float) -> BodyVelocity | None:
        """Return the body velocity to hold for the next `dt` s from `pose`; None once at the goal."""
        ...
