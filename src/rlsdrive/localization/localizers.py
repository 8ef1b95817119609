"""Localizers: the pose of the robot at rest, from the pose sensor's readings (`ports.Localizer`).

``raw``
    One reading, as the seed did.
``rest-average``
    The readings that arrive during a settle window of `window` s, polled
    every `period` s, averaged: positions arithmetically, headings by their
    circular mean, atan2(mean sin, mean cos). Independent errors shrink by the
    square root of the distinct readings (16 a second from a 16 Hz positioning
    system); a smooth bias (the thesis's sensors) does not.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType

from rlsdrive import checks
from rlsdrive.datatypes import Pose
from rlsdrive.ports import Localizer

__all__ = ["LOCALIZERS", "Localization", "RawReading", "RestAverage", "localizer"]


class Localization(StrEnum):
    """How a run localizes the robot at its stops."""

    RAW = "raw"
    REST_AVERAGE = "rest-average"


@dataclass(frozen=True, slots=True)
class RawReading:
    """One reading of the pose sensor."""

    read: Callable[[], Pose]

    def locate(self) -> Pose:
        """The sensor's reading now."""
        return self.read()


@dataclass(frozen=True, slots=True)
class RestAverage:
    """The mean of the readings of a rest window (see the module docstring).

    Attributes
    ----------
    read : callable
        One checked reading of the pose sensor.
    now, wait : callable
        The run's clock: its time in s, and a wait of so many s (the
        simulator advances its own time).
    window : float
        Length of the rest window, in s (> 0).
    period : float
        Time between two polls, in s (> 0); faster than the sensor's rate so
        that no reading is missed.
    """

    read: Callable[[], Pose]
    now: Callable[[], float]
    wait: Callable[[float], None]
    window: float = 1.0
    period: float = 1.0 / 32.0

    def __post_init__(self) -> None:
        checks.positive("RestAverage", "window", self.window, "s")
        checks.positive("RestAverage", "period", self.period, "s")

    def locate(self) -> Pose:
        """The mean pose over the window, the robot standing still."""
        start = self.now()
        readings = [self.read()]
        while self.now() - start < self.window - 1e-9:
            self.wait(self.period)
            readings.append(self.read())
        count = len(readings)
        # Circular mean of the headings: atan2(mean sin theta, mean cos theta).
        heading = math.atan2(
            sum(math.sin(p.theta) for p in readings), sum(math.cos(p.theta) for p in readings)
        )
        return Pose(sum(p.x for p in readings) / count, sum(p.y for p in readings) / count, heading)


Reader = Callable[[], Pose]
Now = Callable[[], float]
Wait = Callable[[float], None]
LocalizerFactory = Callable[[Reader, Now, Wait, float], Localizer]
"""``factory(read, now, wait, window)`` builds a localizer for one run."""


def _raw(read: Reader, now: Now, wait: Wait, window: float) -> Localizer:
    return RawReading(read)


def _rest(read: Reader, now: Now, wait: Wait, window: float) -> Localizer:
    return RestAverage(read, now, wait, window)


LOCALIZERS: Mapping[Localization, LocalizerFactory] = MappingProxyType(
    {Localization.RAW: _raw, Localization.REST_AVERAGE: _rest}
)
"""Each localization's factory: ``factory(read, now, wait, window)``."""


def localizer(kind: Localization | str, read: Reader, now: Now, wait: Wait, window: float) -> Localizer:
    """The localizer of `kind` over the checked reading `read` and the run's clock."""
    return LOCALIZERS[Localization(kind)](read, now, wait, window)
