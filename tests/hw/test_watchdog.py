"""The watchdog halts and latches the drive base (fake X80Pro on loopback)."""

from __future__ import annotations

import math
import os
import signal
import struct
import threading
import time

import pytest

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.watchdog import Watchdog
from rlsdrive.hw.x80 import HaltedError, X80DriveBase
from rlsdrive.hw.x80_settings import X80Settings
from tests.waiting import flush

MOVE = DriveCommand(WheelSpeeds(5.0, 5.0), 60.0)  # ended by the trip, however late on a busy machine


class AgedSensor:
    """A pose sensor whose readings stop arriving when told."""

    max_age = 0.3

    def __init__(self) -> None:
        self.frozen_at: float | None = None

        self.latched: str | None = None

    def ages(self) -> tuple[float, float]:
        age = 0.0 if self.frozen_at is None else time.monotonic() - self.frozen_at
        return age, 0.0

    def fault(self) -> str | None:
        return self.latched


def _zeros_since(fake: FakeX80, since: float) -> list[float]:
    return [
        t
        for t, f in fake.frames(x80.DID_VELOCITY_ALL)
        if t >= since and struct.unpack_from("<2h", f.data) == (0, 0)
    ]


def test_a_stale_sensor_halts_and_latches_until_rearmed() -> None:
    sensor = AgedSensor()
    with FakeX80() as fake, X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port)) as base:
        with Watchdog(base, sensor, signals=False) as watchdog:
            threading.Timer(0.2, lambda: setattr(sensor, "frozen_at", time.monotonic())).start()
            with pytest.raises(HaltedError, match="position reading stale"):
                base.drive(MOVE)
            assert watchdog.trips and watchdog.trips[0][1].startswith("position reading stale")
            sensor.frozen_at = None
            with pytest.raises(HaltedError):  # latched: the sensor is back, the robot stays stopped
                base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 0.1))
            base.rearm()
            base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 0.1))
        flush(base, fake)
        assert len(_zeros_since(fake, watchdog.trips[0][0])) >= 3


def test_sigint_halts_the_robot() -> None:
    before = signal.getsignal(signal.SIGINT)  # Python's own, or SIG_IGN in a shell's background job
    with FakeX80() as fake, X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port)) as base:
        with Watchdog(base, None) as watchdog:
            threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
            with pytest.raises(HaltedError, match="SIGINT"):
                base.drive(MOVE)
        assert [reason for _, reason in watchdog.trips] == ["SIGINT"]
        assert signal.getsignal(signal.SIGINT) is before  # restored


def test_a_silent_robot_trips_the_watchdog() -> None:
    with (
        FakeX80() as fake,
        X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=5.0)) as base,
    ):
        with Watchdog(base, None, link_timeout=0.3, signals=False) as watchdog:
            threading.Timer(0.2, lambda: setattr(fake, "silent", True)).start()
            with pytest.raises(HaltedError, match="robot link lost"):
                base.drive(MOVE)
        assert math.isfinite(watchdog.trips[0][0])


def test_an_implausible_reading_halts_at_once() -> None:
    sensor = AgedSensor()
    with FakeX80() as fake, X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port)) as base:
        with Watchdog(base, sensor, signals=False) as watchdog:
            threading.Timer(0.2, lambda: setattr(sensor, "latched", "implausible position jump")).start()
            with pytest.raises(HaltedError, match="implausible position jump"):
                base.drive(MOVE)
        flush(base, fake)
        tripped = watchdog.trips[0][0]
        zeros = _zeros_since(fake, tripped)
        # Order, not timing (the stop latency is benchmarks/bench_stop_latency.py's): three stops after
        # the trip, and no velocity but zero after them.
        assert len(zeros) >= 3
        after = [f for t, f in fake.frames(x80.DID_VELOCITY_ALL) if t > zeros[0]]
        assert all(struct.unpack_from("<2h", f.data) == (0, 0) for f in after)
