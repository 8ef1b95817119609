"""The UDP drive base against a fake X80Pro on loopback."""

from __future__ import annotations

import contextlib
import math
import statistics
import struct
import threading
import time

import pytest

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.x80 import HaltedError, LinkLostError, X80DriveBase, X80Settings, next_beat
from rlsdrive.ports import DriveBase, SteeredDrive, VelocityDrive

COUNT = 2 * math.pi / 756  # rad/s per count/s


def _base(fake: FakeX80, **overrides: object) -> X80DriveBase:
    return X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=0.3, **overrides))


def _velocities(fake: FakeX80, since: float = 0.0) -> list[tuple[float, tuple[int, int]]]:
    return [
        (t, struct.unpack_from("<2h", f.data, 0)) for t, f in fake.frames(x80.DID_VELOCITY_ALL) if t >= since
    ]


def test_velocity_mode_drives_the_fake_robot_and_stops_it() -> None:
    with FakeX80() as fake, _base(fake, command_mode="velocity") as base:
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
        assert _positions(fake, start)  # it was driving (position targets) ...
        assert [v for _, v in _velocities(fake, start)[-3:]] == [(0, 0)] * 3  # ... and ends with three stops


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


def _positions(fake: FakeX80, since: float = 0.0) -> list[tuple[float, tuple[int, int, int]]]:
    return [
        (t, struct.unpack_from("<2h", f.data, 0) + struct.unpack_from("<H", f.data, 12))
        for t, f in fake.frames(x80.DID_POSITION_ALL)
        if t >= since
    ]


def test_position_mode_sends_targets_one_horizon_ahead_and_holds_the_last() -> None:
    with FakeX80() as fake, _base(fake) as base:
        # Open set the drive channels to encoder sensing and position control.
        params = [f.data[:3] for _, f in fake.frames(x80.DID_PARAMETER)]
        assert bytes((13, 0, 2)) in params and bytes((14, 1, 1)) in params
        start_left, start_right = base.last_sensors.positions if base.last_sensors else (0, 0)
        start = time.monotonic()
        base.drive(DriveCommand(WheelSpeeds(300.0 * COUNT, 200.0 * COUNT), 1.0))
        sent = _positions(fake, start)
        assert len(sent) >= 15  # 20 Hz
        _, (left, right, time_ms) = sent[0]
        # The first target: where the wheels must be 0.25 s in, reached in 0.25 s.
        assert time_ms == 250
        assert x80.encoder_delta(start_left, left) == pytest.approx(200 * 0.25 * 1.0 / 0.875, abs=1)
        assert x80.encoder_delta(start_right, right) == pytest.approx(-300 * 0.25 * 1.0 / 0.875, abs=1)
        _, (left, right, _) = sent[-1]
        # The last: the whole drive's distance, which the board holds (no velocity stop after it).
        assert x80.encoder_delta(start_left, left) == 200 and x80.encoder_delta(start_right, right) == -300
        time.sleep(0.05)
        assert not [v for t, v in _velocities(fake) if t > sent[-1][0]]
        assert fake.positions[0] - start_left == pytest.approx(200, abs=5)


def test_in_position_mode_a_dead_host_leaves_the_robot_stopped() -> None:
    """The host freezes mid-drive (no stop is ever sent): position targets bound the motion."""
    travelled = {}
    for mode in ("position", "velocity"):
        frozen = threading.Event()
        with FakeX80() as fake:
            base = _base(fake, command_mode=mode)
            base.open()
            start = time.monotonic()

            def sleep(seconds: float, start: float = start, frozen: threading.Event = frozen) -> None:
                if time.monotonic() - start > 0.5:
                    frozen.wait()  # the host hangs: no more commands, no stops
                time.sleep(seconds)

            base._sleep = sleep

            def run(base: X80DriveBase = base) -> None:
                with contextlib.suppress(HaltedError):
                    base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 10.0))

            drive = threading.Thread(target=run)
            drive.start()
            time.sleep(1.5)
            at_1_5 = fake.positions[0]
            time.sleep(1.0)
            travelled[mode] = fake.positions[0] - at_1_5  # counts in the second second of silence
            frozen.set()
            base.halt("test over")
            drive.join(timeout=5.0)
            base.close()
    assert abs(travelled["position"]) < 1.0  # stopped at the last target, 0.25 s after the last command
    assert travelled["velocity"] > 500  # 5 rad/s = 600 counts/s: driving on


def test_encoders_read_the_wheels_rotation_in_their_own_directions() -> None:
    from rlsdrive.ports import WheelOdometry

    with FakeX80() as fake, _base(fake) as base:
        assert isinstance(base, WheelOdometry)
        before = base.read_encoders()
        base.drive(DriveCommand(WheelSpeeds(300.0 * COUNT, 200.0 * COUNT), 1.0))
        time.sleep(0.2)  # the last motor-sensor packets
        after = base.read_encoders()
        # Forward on both wheels, whatever the mirrored mounting (right inverted by default).
        assert (after.right - before.right) / COUNT == pytest.approx(300, abs=3)
        assert (after.left - before.left) / COUNT == pytest.approx(200, abs=3)
        assert after.time > before.time


@pytest.mark.parametrize(
    ("old", "new", "step"), [(32760, 5, 13), (5, 32760, -13), (100, 90, -10), (0, 16383, 16383)]
)
def test_encoder_steps_cross_the_wrap_the_short_way(old: int, new: int, step: int) -> None:
    assert x80.encoder_delta(old, new) == step


def test_hold_keeps_the_wheels_turning_between_slices_and_come_to_rest_stops_them() -> None:
    with FakeX80() as fake, _base(fake, command_mode="position") as base:
        assert isinstance(base, SteeredDrive)
        start = time.monotonic()
        for right in (100.0, 120.0, 140.0):  # three slices of a steered leg, in position mode too
            base.hold(DriveCommand(WheelSpeeds(right * COUNT, 100.0 * COUNT), 0.15))
        time.sleep(0.05)
        sent = [v for _, v in _velocities(fake, start)]
        sent = sent[next(i for i, v in enumerate(sent) if v != (0, 0)) :]  # from the first slice on
        assert (0, 0) not in sent  # no stop between the slices: velocity commands only
        assert [left for left, _ in sent] == [100] * len(sent)
        assert {-100, -120, -140} <= {right for _, right in sent}  # the right wheel is inverted by default
        assert not _positions(fake, start)  # a slice has no position target
        base.come_to_rest()
        time.sleep(0.05)
        assert [v for _, v in _velocities(fake, start)[-3:]] == [(0, 0)] * 3


def test_streamed_speeds_are_resent_until_the_next_call_and_stop_ends_them() -> None:
    """`set_wheels` returns at once; a thread re-sends the speeds at the command rate (dithered) while
    the caller does something else, the next call changes them, `stop` ends the stream with stops only."""
    with FakeX80() as fake, _base(fake) as base:
        assert isinstance(base, VelocityDrive)
        start = time.monotonic()
        base.set_wheels(WheelSpeeds(150.5 * COUNT, 100.0 * COUNT))
        assert time.monotonic() - start < 0.05  # it returned: the caller keeps the time
        time.sleep(0.5)
        first = [v for t, v in _velocities(fake, start) if v != (0, 0)]
        assert 7 <= len(first) <= 13  # 20 Hz for 0.5 s, and the first send at once
        assert {left for left, _ in first} == {100}
        assert statistics.mean(right for _, right in first) == pytest.approx(-150.5, abs=0.2)
        changed = time.monotonic()
        base.set_wheels(WheelSpeeds(80.0 * COUNT, 80.0 * COUNT))
        time.sleep(0.3)
        assert {v for _, v in _velocities(fake, changed)} == {(80, -80)}
        stopped = time.monotonic()
        base.stop()
        time.sleep(0.3)  # several beats of the stream's thread
        assert {v for _, v in _velocities(fake, stopped)} == {(0, 0)}
        assert fake.positions[0] > 0


def test_a_halt_ends_the_stream_and_latches() -> None:
    with FakeX80() as fake, _base(fake) as base:
        base.set_wheels(WheelSpeeds(5.0, 5.0))
        time.sleep(0.2)
        halted = time.monotonic()
        base.halt("operator")
        time.sleep(0.3)
        assert {v for _, v in _velocities(fake, halted)} == {(0, 0)}
        with pytest.raises(HaltedError, match="operator"):
            base.set_wheels(WheelSpeeds(1.0, 1.0))
        time.sleep(0.1)
        assert {v for _, v in _velocities(fake, halted)} == {(0, 0)}


def test_a_silent_robot_stops_the_stream_and_the_next_call_says_so() -> None:
    """The control loop may be busy elsewhere: the stream's own thread watches the link."""
    with FakeX80() as fake, _base(fake) as base:
        base.set_wheels(WheelSpeeds(5.0, 5.0))
        time.sleep(0.1)
        fake.silent = True
        silenced = time.monotonic()
        time.sleep(0.8)  # link_timeout 0.3 s
        sent = _velocities(fake, silenced)
        assert [v for _, v in sent[-3:]] == [(0, 0)] * 3
        assert all(v == (0, 0) for t, v in sent if t > silenced + 0.45)
        with pytest.raises(LinkLostError, match="no datagram"):
            base.set_wheels(WheelSpeeds(5.0, 5.0))


def test_the_stream_keeps_a_fixed_rate_schedule() -> None:
    """`next_beat`: a late wake-up shortens the next wait; a whole period missed is due at once, once."""
    assert next_beat(1.0, 0.05, now=1.01) == (1.05, False)  # on time: the next beat
    assert next_beat(1.0, 0.05, now=1.04) == (1.05, False)  # 40 ms late: the next wait is 10 ms
    assert next_beat(1.0, 0.05, now=1.05) == (1.05, True)  # the next beat is now: missed, due at once
    assert next_beat(1.0, 0.05, now=1.30) == (1.30, True)  # five missed: one send now, no burst
    beats, beat = [], 0.0
    for now in (0.0, 0.07, 0.1, 0.16, 0.2):  # wake-ups 20 and 10 ms late on a 50 ms schedule
        beat, _ = next_beat(beat, 0.05, now)
        beats.append(round(beat, 9))
    assert beats == [0.05, 0.1, 0.15, 0.2, 0.25]  # the schedule does not drift with the lateness
