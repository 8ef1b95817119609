"""The UDP drive base against a fake X80Pro on loopback."""

from __future__ import annotations

import math
import statistics
import struct
import threading
import time

import pytest

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.x80 import LinkLostError, X80DriveBase, X80Settings
from rlsdrive.ports import DriveBase

COUNT = 2 * math.pi / 756  # rad/s per count/s


def _base(fake: FakeX80, **overrides: object) -> X80DriveBase:
    return X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=0.3, **overrides))


def _velocities(fake: FakeX80, since: float = 0.0) -> list[tuple[float, tuple[int, int]]]:
    return [
        (t, struct.unpack_from("<2h", f.data, 0)) for t, f in fake.frames(x80.DID_VELOCITY_ALL) if t >= since
    ]


def test_the_drive_base_drives_the_fake_robot_and_stops_it() -> None:
    with FakeX80() as fake, _base(fake) as base:
        assert isinstance(base, DriveBase)
        assert base.last_sensors is not None  # the stream answered the hello
        start = time.monotonic()
        base.drive(DriveCommand(WheelSpeeds(300.4 * COUNT, 200.0 * COUNT), 0.5))
        time.sleep(0.05)  # let the fake take in the last datagrams
        sent = _velocities(fake, start)
        moving = [v for _, v in sent if v != (0, 0)]
        # Left is channel 0; the right wheel is inverted by default; 300.4 dithers between 300 and 301.
        assert {left for left, _ in moving} == {200}
        assert {right for _, right in moving} <= {-300, -301}
        assert statistics.mean(right for _, right in moving) == pytest.approx(-300.4, abs=0.15)
        assert [v for _, v in sent[-3:]] == [(0, 0)] * 3  # the drive ends with three stops
        assert fake.frames(x80.DID_SYSTEM)  # ACKs for the sensor packets
        assert fake.positions[0] == pytest.approx(200 * 0.5, rel=0.25)


def test_a_silent_robot_stops_the_drive() -> None:
    # How fast: benchmarks/bench_stop_latency.py (timing does not belong in unit tests).
    with FakeX80() as fake, _base(fake) as base:
        threading.Timer(0.2, lambda: setattr(fake, "silent", True)).start()
        start = time.monotonic()
        with pytest.raises(LinkLostError, match="no datagram"):
            base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 5.0))
        time.sleep(0.05)
        sent = _velocities(fake, start)
        assert any(v != (0, 0) for _, v in sent)
        assert [v for _, v in sent[-3:]] == [(0, 0)] * 3


def test_the_hello_fails_cleanly_without_a_robot() -> None:
    with FakeX80() as fake:
        fake.silent = True
        base = _base(fake)
        with pytest.raises(LinkLostError, match="no motor-sensor packet"):
            base.open()
        base.close()


def test_settings_are_checked() -> None:
    with pytest.raises(ValueError, match="command_rate"):
        X80Settings(command_rate=100.0)
