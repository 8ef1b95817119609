"""The small protocols that drive bases, sensors and estimators implement.

The simulator (`rlsdrive.sim`) and real hardware implement the same ports, so
the runner never knows which one it drives.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from rlsdrive.datatypes import DriveCommand, KinematicParams, MotionSample

__all__ = ["DriveBase", "Estimator", "PoseLike", "PoseSensor", "TruthSource"]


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
    """A robot base that plays wheel-speed commands."""

    def drive(self, command: DriveCommand) -> None:
        """Hold ``command.wheels`` (rad/s) for ``command.duration`` s, then stop; blocks."""
        ...

    def stop(self) -> None:
        """Stop the wheels now."""
        ...


@runtime_checkable
class PoseSensor(Protocol):
    """A source of measured poses (positioning system plus compass, for instance)."""

    def read_pose(self) -> PoseLike:
        """The latest measured pose, in the world frame."""
        ...


@runtime_checkable
class TruthSource(Protocol):
    """Ground truth, which only a simulator (or a motion-capture rig) has."""

    def true_pose(self) -> PoseLike:
        """The robot's true pose now."""
        ...


@runtime_checkable
class Estimator(Protocol):
    """An online estimator of the kinematic parameters."""

    @property
    def params(self) -> KinematicParams: ...

    def update(self, sample: MotionSample) -> KinematicParams:
        """Fold in one measured segment and return the new estimate."""
        ...
