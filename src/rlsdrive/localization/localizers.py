"""Localizers: the pose of the robot from the pose sensor's readings (`ports.Localizer`).

``raw``
    One reading, as the thesis did.
``rest-average``
    The readings that arrive during a settle window of `window` s, polled
    every `period` s, averaged: positions arithmetically, headings by their
    circular mean, atan2(mean sin, mean cos). Independent errors shrink by the
    square root of the distinct readings (16 a second from a 16 Hz positioning
    system); a smooth bias (the thesis's sensors) does not.
``ekf``
    An extended Kalman filter over encoder odometry, delayed positions and a
    biased compass (`rlsdrive.localization.ekf`).

While the robot moves (`track`), ``raw`` and ``rest-average`` give the newest
reading; the filter its estimate, odometry and readings folded in.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from rlsdrive import checks
from rlsdrive.datatypes import KinematicParams, Pose, RobotGeometry
from rlsdrive.localization.ekf import PoseEKF
from rlsdrive.localization.joint_ekf import JointEKF
from rlsdrive.localization.window import REST_POLL_PERIOD, REST_WINDOW, poll_window
from rlsdrive.ports import Clock, Localizer, WheelOdometry
from rlsdrive.settings.choices import Localization
from rlsdrive.settings.localizer import EkfSettings

__all__ = [
    "LOCALIZERS",
    "Localization",
    "LocalizerInputs",
    "NoEncodersError",
    "RawReading",
    "RestAverage",
    "joint_filter",
    "localizer",
]


class NoEncodersError(ValueError):
    """A filter over odometry was asked for on a robot without wheel encoders."""


@dataclass(frozen=True, slots=True)
class RawReading:
    """One reading of the pose sensor."""

    read: Callable[[], Pose]
    follows_motion = False

    def locate(self) -> Pose:
        """Return the sensor's reading now."""
        return self.read()

    def track(self) -> Pose:
        """Return the sensor's reading now."""
        return self.read()


@dataclass(frozen=True, slots=True)
class RestAverage:
    """The mean of the readings of a rest window (see the module docstring).

    Attributes
    ----------
    read : callable
        One checked reading of the pose sensor.
    clock : Clock
        The run's clock (the simulator advances its own time).
    window : float
        Length of the rest window, in s (> 0).
    period : float
        Time between two polls, in s (> 0); faster than the sensor's rate so
        that no reading is missed.
    """

    read: Callable[[], Pose]
    clock: Clock
    window: float = REST_WINDOW
    period: float = REST_POLL_PERIOD
    follows_motion = False

    def __post_init__(self) -> None:
        checks.positive("RestAverage", "window", self.window, "s")
        checks.positive("RestAverage", "period", self.period, "s")

    def locate(self) -> Pose:
        """Return the mean pose over the window, the robot standing still."""
        readings = poll_window(self.clock, self.window, self.period, self.read)
        count = len(readings)
        # Circular mean of the headings: atan2(mean sin theta, mean cos theta).
        heading = math.atan2(
            sum(math.sin(p.theta) for p in readings), sum(math.cos(p.theta) for p in readings)
        )
        return Pose(sum(p.x for p in readings) / count, sum(p.y for p in readings) / count, heading)

    def track(self) -> Pose:
        """Return the newest reading (no window on the move)."""
        return self.read()


def _nominal() -> KinematicParams:
    return KinematicParams.nominal()


@dataclass(frozen=True, slots=True)
class LocalizerInputs:
    """What a localizer of one run may use.

    Attributes
    ----------
    read : callable
        One checked reading of the pose sensor.
    clock : Clock
        The run's clock.
    window : float
        The rest window, in s (``rest-average``, and the filters at a stop).
    encoders : WheelOdometry or None
        The wheel encoders, if the robot has them (the filters need them).
    geometry : RobotGeometry
        Nominal radii and wheel separation.
    params : callable
        The run's current kinematic parameters (the filter's odometry runs on them).
    initial : KinematicParams
        The parameters the run starts with (`JointEKF`'s prior).
    ekf : EkfSettings
        The filters' noise model.
    """

    read: Callable[[], Pose]
    clock: Clock
    window: float = REST_WINDOW
    encoders: WheelOdometry | None = None
    geometry: RobotGeometry | None = None
    params: Callable[[], KinematicParams] = _nominal
    initial: KinematicParams = field(default_factory=KinematicParams.nominal)
    ekf: EkfSettings = field(default_factory=EkfSettings)

    def odometry(self, what: str) -> tuple[WheelOdometry, RobotGeometry]:
        """Return the encoders and geometry, or `NoEncodersError` naming `what` needs them."""
        if self.encoders is None or self.geometry is None:
            raise NoEncodersError(
                f"{what} needs wheel encoders: a drive base with read_encoders() "
                "(rlsdrive.ports.WheelOdometry)"
            )
        return self.encoders, self.geometry


LocalizerFactory = Callable[[LocalizerInputs], Localizer]
"""``factory(inputs)`` builds a localizer for one run."""


def _raw(inputs: LocalizerInputs) -> Localizer:
    return RawReading(inputs.read)


def _rest(inputs: LocalizerInputs) -> Localizer:
    return RestAverage(inputs.read, inputs.clock, inputs.window)


def _ekf(inputs: LocalizerInputs) -> Localizer:
    encoders, geometry = inputs.odometry("the ekf localization")
    return PoseEKF(inputs.read, encoders, inputs.clock, geometry, inputs.params, inputs.ekf, inputs.window)


def joint_filter(inputs: LocalizerInputs) -> JointEKF:
    """Build the joint pose-and-parameters filter of ``ekf-joint``, starting from `inputs.initial`."""
    encoders, geometry = inputs.odometry("ekf-joint")
    return JointEKF(inputs.read, encoders, inputs.clock, geometry, inputs.initial, inputs.ekf, inputs.window)


LOCALIZERS: Mapping[Localization, LocalizerFactory] = MappingProxyType(
    {Localization.RAW: _raw, Localization.REST_AVERAGE: _rest, Localization.EKF: _ekf}
)
"""Each localization's factory: ``factory(inputs)``."""


def localizer(kind: Localization | str, inputs: LocalizerInputs) -> Localizer:
    """Build the localizer of `kind` over `inputs`."""
    return LOCALIZERS[Localization(kind)](inputs)
