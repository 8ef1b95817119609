"""A watchdog that halts the drive base when a sensor, the link or the host fails.

Every `period` it polls the pose sensor's reading ages, its latched fault
(a non-finite or implausible reading) and the robot link; a stale or
missing reading, a sensor fault, a lost link, SIGINT or SIGTERM calls
`X80DriveBase.halt(reason)`: zero velocity sent three times at once and twice more, and
a latch that only `rearm()` clears. Trips are kept with their time and
reason. Its thread asks for real-time priority (`rlsdrive.realtime`).
"""

from __future__ import annotations

import logging
import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import FrameType, TracebackType
from typing import Protocol

from rlsdrive.realtime import raise_priority

__all__ = ["LINK_TIMEOUT", "Watchdog"]

_LOG = logging.getLogger(__name__)

LINK_TIMEOUT = 1.0
"""s without a datagram from the robot before its link counts as lost (the watchdog's default window)."""


class _Halting(Protocol):
    last_heard: float

    def poll(self) -> None: ...

    def halt(self, reason: str) -> None: ...


class _Aged(Protocol):
    max_age: float

    def ages(self) -> tuple[float, float]: ...

    def fault(self) -> str | None: ...


class Watchdog:
    """Guards a drive base while it is used.

    Parameters
    ----------
    base : X80DriveBase
        What to halt.
    sensor : CombinedPoseSensor, optional
        Whose reading ages to watch (limit: its `max_age`).
    link_timeout : float
        The robot link is lost after this long without a datagram, in s.
    period : float
        How often to check, in s.
    signals : bool
        Halt on SIGINT and SIGTERM (only from the main thread).
    clock : callable
        Time source, in s (the same as the sensors').
    """

    def __init__(
        self,
        base: _Halting,
        sensor: _Aged | None = None,
        link_timeout: float = LINK_TIMEOUT,
        period: float = 0.02,
        signals: bool = True,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._base = base
        self._sensor = sensor
        self._link_timeout = link_timeout
        self._period = period
        self._signals = signals
        self._clock = clock
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._previous: dict[int, object] = {}
        self._sensor_checks = True
        self.trips: list[tuple[float, str]] = []
        self.realtime = False
        """Whether the OS gave the watching thread real-time priority (`rlsdrive.realtime`)."""

    @contextmanager
    def sensors_ignored(self) -> Iterator[None]:
        """Skip the sensor checks while the stopped robot is carried (the link and signals stay watched)."""
        self._sensor_checks = False
        try:
            yield
        finally:
            self._sensor_checks = True

    def trip(self, reason: str) -> None:
        """Halt the base now, for `reason`."""
        self.trips.append((self._clock(), reason))
        _LOG.warning("watchdog: the robot halted: %s", reason)
        self._base.halt(reason)

    def _check(self) -> str | None:
        self._base.poll()  # keeps the link fresh between drives too
        if self._clock() - self._base.last_heard > self._link_timeout:
            return "robot link lost"
        if self._sensor is not None and self._sensor_checks:
            fault = self._sensor.fault()
            if fault is not None:
                return fault
            for name, age in zip(("position", "heading"), self._sensor.ages(), strict=True):
                if age > self._sensor.max_age:
                    return f"{name} reading stale ({age:.3f} s)"
        return None

    def _watch(self) -> None:
        self.realtime = raise_priority()
        while not self._stop.wait(self._period):
            reason = self._check()
            if reason is not None:
                self.trip(reason)

    def _on_signal(self, number: int, frame: FrameType | None) -> None:
        self.trip(signal.Signals(number).name)

    def __enter__(self) -> Watchdog:
        if self._signals and threading.current_thread() is threading.main_thread():
            for number in (signal.SIGINT, signal.SIGTERM):
                self._previous[number] = signal.signal(number, self._on_signal)
        self._thread.start()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        for number, handler in self._previous.items():
            signal.signal(number, handler)  # type: ignore[arg-type]
