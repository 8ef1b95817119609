"""The UDP drive base against a fake X80Pro on loopback."""

from __future__ import annotations

import contextlib
import math
import statistics
import struct
import threading
import time
from collections.abc import Callable

import pytest

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.x80 import HaltedError, LinkLostError, X80DriveBase
from rlsdrive.hw.x80_plan import next_beat
from rlsdrive.hw.x80_settings import X80Settings
from rlsdrive.ports import DriveBase, SteeredDrive, VelocityDrive
from tests.waiting import PATIENCE, flush, wait_for

COUNT = 2 * math.pi / 756  # rad/s per count/s


def _base(fake: FakeX80, **overrides: object) -> X80DriveBase:
    return X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=0.3, **overrides))


def _velocities(fake: FakeX80, since: float = 0.0) -> list[tuple[float, tuple[int, int]]]:
    return [
        (t, struct.unpack_from("<2h", f.data, 0)) for t, f in fake.frames(x80.DID_VELOCITY_ALL) if t >= since
    ]


def _moving(fake: FakeX80, since: float = 0.0) -> list[tuple[int, int]]:
    return [v for _, v in _velocities(fake, since) if v != (0, 0)]


def _packets(base: X80DriveBase, count: int) -> Callable[[], bool]:
    """Whether `count` motor-sensor packets have come in (read now)."""

    def heard() -> bool:
        base.poll()
        return base.packets >= count

    return heard


def _from_the_stop(fake: FakeX80) -> list[tuple[int, int]]:
    """The velocities received from the first stop after the first motion on (open's stops come first)."""
    sent = [v for _, v in _velocities(fake)]
    moved = next(i for i, v in enumerate(sent) if v != (0, 0))
    return sent[sent.index((0, 0), moved) :]


def test_velocity_mode_drives_the_fake_robot_and_stops_it() -> None:
    with FakeX80() as fake, _base(fake, command_mode="velocity") as base:
        assert isinstance(base, DriveBase)
        assert base.last_sensors is not None  # the stream answered the hello
        start = time.monotonic()
        base.drive(DriveCommand(WheelSpeeds(300.4 * COUNT, 200.0 * COUNT), 0.5))
        flush(base, fake)
        sent = _velocities(fake, start)
        moving = [v for _, v in sent if v != (0, 0)]
        # Left is channel 0; the right wheel is inverted by default; 300.4 dithers between 300 and 301.
        assert {left for left, _ in moving} == {200}
        assert {right for _, right in moving} <= {-300, -301}
        assert statistics.mean(right for _, right in moving) == pytest.approx(-300.4, abs=0.15)
        assert [v for _, v in sent[-3:]] == [(0, 0)] * 3  # the drive ends with three stops
        assert fake.frames(x80.DID_SYSTEM)  # ACKs for the sensor packets
        # The fake's left wheel turned at 200 counts/s from the first command to the stop, on its clock
        # (however long the drive took on a busy machine).
        began = next(t for t, v in sent if v != (0, 0))
        stopped = next(t for t, v in sent if t > began and v == (0, 0))
        assert fake.positions[0] == pytest.approx(200 * (stopped - began), rel=0.25)


def test_a_silent_robot_stops_the_drive() -> None:
    # How fast: benchmarks/bench_stop_latency.py (timing does not belong in unit tests).
    with FakeX80() as fake, _base(fake) as base:
        threading.Timer(0.2, lambda: setattr(fake, "silent", True)).start()
        start = time.monotonic()
        with pytest.raises(LinkLostError, match="no datagram"):
            base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 60.0))
        flush(base, fake)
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
        flush(base, fake)
        sent = _positions(fake, start)
        lefts = [x80.encoder_delta(start_left, left) for _, (left, _, _) in sent]
        assert len(sent) >= 2 and lefts == sorted(lefts)  # the plan only moves forward
        arrived, (left, right, time_ms) = sent[0]
        # The first target: where the wheels must be 0.25 s after the tick, reached in 0.25 s. The tick
        # came between `start` and the target's arrival: 200 counts/s over 0.25 s plus that delay, the
        # plan 1 / 0.875 faster for its final ramp.
        assert time_ms == 250
        late = arrived - start
        assert (
            200 * 0.25 / 0.875 - 1 <= x80.encoder_delta(start_left, left) <= 200 * (0.25 + late) / 0.875 + 1
        )
        assert (
            -300 * (0.25 + late) / 0.875 - 1
            <= x80.encoder_delta(start_right, right)
            <= -300 * 0.25 / 0.875 + 1
        )
        _, (left, right, _) = sent[-1]
        # The last: the whole drive's distance, which the board holds (no velocity stop after it).
        assert x80.encoder_delta(start_left, left) == 200 and x80.encoder_delta(start_right, right) == -300
        assert not [v for t, v in _velocities(fake) if t > sent[-1][0]]
        assert fake.positions[0] - start_left == pytest.approx(200, abs=5)


def test_in_position_mode_a_dead_host_leaves_the_robot_stopped() -> None:
    """The host freezes mid-drive (no stop is ever sent): position targets bound the motion."""
    travelled = {}
    for mode in ("position", "velocity"):
        frozen, hung = threading.Event(), threading.Event()
        with FakeX80() as fake:
            base = _base(fake, command_mode=mode)
            base.open()
            start = time.monotonic()

            def sleep(
                seconds: float,
                start: float = start,
                frozen: threading.Event = frozen,
                hung: threading.Event = hung,
            ) -> None:
                if time.monotonic() - start > 0.5:
                    hung.set()
                    frozen.wait()  # the host hangs: no more commands, no stops
                time.sleep(seconds)

            base._sleep = sleep

            def run(base: X80DriveBase = base) -> None:
                with contextlib.suppress(HaltedError):
                    base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 10.0))

            drive = threading.Thread(target=run)
            drive.start()
            assert hung.wait(PATIENCE)
            flush(base, fake)  # the fake has the last target ...
            time.sleep(2 * base.settings.position_horizon)  # ... and has reached it (it ramps one horizon)
            before = fake.positions[0]
            time.sleep(1.0)  # a second of silence watched (longer on a busy machine: the same outcome)
            travelled[mode] = fake.positions[0] - before
            frozen.set()
            base.halt("test over")
            drive.join(timeout=5.0)
            base.close()
    assert abs(travelled["position"]) < 1.0  # stopped at the last target, 0.25 s after the last command
    assert travelled["velocity"] > 500  # 5 rad/s = 600 counts/s for a second or more: driving on


def test_encoders_read_the_wheels_rotation_in_their_own_directions() -> None:
    from rlsdrive.ports import WheelOdometry

    with FakeX80() as fake, _base(fake) as base:
        assert isinstance(base, WheelOdometry)
        before = base.read_encoders()
        base.drive(DriveCommand(WheelSpeeds(300.0 * COUNT, 200.0 * COUNT), 1.0))
        wait_for(_packets(base, base.packets + 2), "two more motor-sensor packets")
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
        flush(base, fake)
        sent = [v for _, v in _velocities(fake, start)]
        sent = sent[next(i for i, v in enumerate(sent) if v != (0, 0)) :]  # from the first slice on
        assert (0, 0) not in sent  # no stop between the slices: velocity commands only
        assert [left for left, _ in sent] == [100] * len(sent)
        assert {-100, -120, -140} <= {right for _, right in sent}  # the right wheel is inverted by default
        assert not _positions(fake, start)  # a slice has no position target
        base.come_to_rest()
        flush(base, fake)
        assert [v for _, v in _velocities(fake, start)[-3:]] == [(0, 0)] * 3


def test_streamed_speeds_are_resent_until_the_next_call_and_stop_ends_them() -> None:
    """`set_wheels` returns at once; a thread re-sends the speeds at the command rate (dithered) while
    the caller does something else, the next call changes them, `stop` ends the stream with stops only."""
    with FakeX80() as fake, _base(fake) as base:
        assert isinstance(base, VelocityDrive)
        start = time.monotonic()
        base.set_wheels(WheelSpeeds(150.5 * COUNT, 100.0 * COUNT))
        flush(base, fake)
        assert _moving(fake, start)  # the first send came with the call
        # It returned; the caller sends nothing more, and the re-sends go on.
        wait_for(lambda: len(_moving(fake, start)) >= 8, "eight sends of the first speeds")
        first = _moving(fake, start)
        assert {left for left, _ in first} == {100}
        assert statistics.mean(right for _, right in first) == pytest.approx(-150.5, abs=0.2)
        base.set_wheels(WheelSpeeds(80.0 * COUNT, 80.0 * COUNT))
        wait_for(lambda: _moving(fake, start)[-3:] == [(80, -80)] * 3, "three sends of the new speeds")
        sent = _moving(fake, start)
        changed = sent.index((80, -80))
        assert set(sent[changed:]) == {(80, -80)}  # from the first new speeds on, nothing but them
        base.stop()
        time.sleep(0.3)  # several beats of the stream's thread watched (longer when busy: the same outcome)
        flush(base, fake)
        assert set(_from_the_stop(fake)) == {(0, 0)}
        assert fake.positions[0] > 0


def test_a_halt_ends_the_stream_and_latches() -> None:
    with FakeX80() as fake, _base(fake) as base:
        base.set_wheels(WheelSpeeds(5.0, 5.0))
        wait_for(lambda: len(_moving(fake)) >= 2, "the stream under way")
        base.halt("operator")
        time.sleep(0.3)  # several beats of the stream's thread watched
        flush(base, fake)
        assert set(_from_the_stop(fake)) == {(0, 0)}
        with pytest.raises(HaltedError, match="operator"):
            base.set_wheels(WheelSpeeds(1.0, 1.0))
        flush(base, fake)
        assert set(_from_the_stop(fake)) == {(0, 0)}


def test_a_silent_robot_stops_the_stream_and_the_next_call_says_so() -> None:
    """The control loop may be busy elsewhere: the stream's own thread watches the link."""
    with FakeX80() as fake, _base(fake) as base:
        base.set_wheels(WheelSpeeds(5.0, 5.0))
        wait_for(lambda: len(_moving(fake)) >= 2, "the stream under way")
        fake.silent = True
        # link_timeout 0.3 s: the stream's thread stops the wheels, nothing moves them after.
        wait_for(lambda: [v for _, v in _velocities(fake)[-3:]] == [(0, 0)] * 3, "the stream's stops")
        assert base.link_lost_at is not None
        time.sleep(0.3)  # several beats of the stream's thread watched
        flush(base, fake)
        assert set(_from_the_stop(fake)) == {(0, 0)}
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
