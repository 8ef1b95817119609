"""Faults injected through the fake bench: the real drivers ride out what they can, stop on the rest.

Every test drives the simulated X80Pro through `X80DriveBase`, reads it
through `MarvelmindSensor` and `CompassBridge` on pseudo-terminals, with the
watchdog armed (`fake_bench`).
"""

from __future__ import annotations

import math
import struct
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from rlsdrive import run_experiment
from rlsdrive.bench.session import BenchSession, fake_bench
from rlsdrive.datatypes import DriveCommand, Point, WheelSpeeds
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import HaltedError
from rlsdrive.paths import WaypointPath
from rlsdrive.run.options import RobotSetup, RunLog
from rlsdrive.run.record import RunRecord
from tests.waiting import flush, wait_for

MOVE = DriveCommand(WheelSpeeds(2.0, 2.0), 2.0)  # 0.17 m/s straight ahead for 2 s
HALTED = DriveCommand(WheelSpeeds(2.0, 2.0), 60.0)  # a drive the fault ends, however late on a busy machine
LEG = WaypointPath("leg", (Point(0.0, 0.0), Point(0.4, 0.0)), 0.0)


@pytest.fixture(scope="module")
def session() -> Iterator[BenchSession]:
    with fake_bench("cement", 0, signals=False) as session:
        yield session


@pytest.fixture(autouse=True)
def healthy(session: BenchSession) -> Iterator[None]:
    """Each test starts from a healthy, re-armed bench at the origin and leaves it so."""
    fake = session.fake
    assert fake is not None
    yield
    fake.position_fault = fake.compass_fault = None
    fake.x80.silent = False
    fake.x80.loss = fake.x80.delay = fake.x80.corrupt = fake.x80.truncate = 0.0
    _wait_for_the_link(session)
    session.rearm()
    session.to_start("next", 0)


def _wait_for_the_link(session: BenchSession) -> None:
    """Return once the robot is heard again after the faults were cleared."""
    cleared = time.monotonic()
    drive = session.drive

    def heard() -> bool:
        drive.poll()
        return drive.last_heard > cleared

    wait_for(heard, "a datagram from the fake X80Pro")


def _fresh(session: BenchSession) -> bool:
    """Whether both sensors' readings are fresh (read now)."""
    return max(session.sensor.ages()) < session.sensor.max_age


def _zeros_after(session: BenchSession, since: float) -> list[float]:
    assert session.fake is not None
    return [
        t
        for t, f in session.fake.x80.frames(x80.DID_VELOCITY_ALL)
        if t >= since and struct.unpack_from("<2h", f.data) == (0, 0)
    ]


def _moves_after_the_stop(session: BenchSession, since: float) -> list[float]:
    """Arrival times of motion commands (position targets, non-zero velocities) after the first stop
    that followed `since`: none when the robot was halted and stayed so."""
    assert session.fake is not None
    zeros = _zeros_after(session, since)
    if not zeros:
        return []
    moves = []
    for t, f in session.fake.x80.received:
        if t <= zeros[0]:
            continue
        if f.did == x80.DID_POSITION_ALL or (
            f.did == x80.DID_VELOCITY_ALL and struct.unpack_from("<2h", f.data) != (0, 0)
        ):
            moves.append(t)
    return moves


def _inject_later(delay: float, action: object, *args: object) -> list[float]:
    at: list[float] = []

    def fire() -> None:
        at.append(time.monotonic())
        action(*args)  # type: ignore[operator]

    threading.Timer(delay, fire).start()
    return at


def _travelled(session: BenchSession, drive: DriveCommand) -> float:
    assert session.truth is not None
    start = session.truth.true_pose()
    session.drive.drive(drive)
    end = session.truth.true_pose()
    return math.hypot(end.x - start.x, end.y - start.y)


def test_the_drive_base_rides_out_loss_delay_corruption_and_truncation(session: BenchSession) -> None:
    fake = session.fake
    assert fake is not None
    trips = len(session.watchdog.trips)
    healthy = _travelled(session, MOVE)
    session.to_start("faulty", 0)
    rejected = session.drive.rejected_bytes
    fake.x80.loss, fake.x80.delay, fake.x80.corrupt, fake.x80.truncate = 0.2, 0.03, 0.2, 0.2
    faulty = _travelled(session, MOVE)
    assert session.watchdog.trips[trips:] == []
    assert fake.x80.dropped > 0
    assert session.drive.rejected_bytes > rejected  # corrupt and cut frames thrown away, not decoded
    # Lost velocity commands are re-sent at 20 Hz: the robot drives as far as without faults.
    assert faulty == pytest.approx(healthy, rel=0.05)


def test_a_run_completes_on_corrupted_sensor_streams(session: BenchSession, tmp_path: Path) -> None:
    fake = session.fake
    assert fake is not None
    fake.position_fault = fake.compass_fault = "corrupt"
    trips = len(session.watchdog.trips)
    written = dict(fake.corrupted)
    record = run_experiment("rls", session.drive, session.sensor, LEG, robot=RobotSetup(truth=session.truth))
    assert record.end == "completed"
    assert all(fake.corrupted[name] > written[name] for name in written)  # both streams were corrupted
    assert session.sensor.compass.rejected > 0
    # No corrupted message got through as a reading (it would be implausible or not finite).
    assert not [reason for _, reason in session.watchdog.trips[trips:] if "stale" not in reason]
    final = record.waypoints[-1].true
    assert final is not None and math.hypot(final.x - 0.4, final.y) < 0.08


@pytest.mark.parametrize(
    ("target", "fault", "reason"),
    [
        ("position_fault", "silent", "position reading stale"),
        ("position_fault", "frozen", "position reading stale"),
        ("compass_fault", "silent", "heading reading stale"),
        ("position_fault", "jump", "implausible position jump"),
        ("compass_fault", "jump", "implausible heading jump"),
    ],
)
def test_a_sensor_fault_halts_within_the_window(
    session: BenchSession, target: str, fault: str, reason: str
) -> None:
    assert session.fake is not None
    at = _inject_later(0.3, setattr, session.fake, target, fault)
    with pytest.raises(HaltedError, match=reason):
        session.drive.drive(HALTED)
    flush(session.drive, session.fake.x80)
    # Order, not timing (benchmarks/bench_stop_latency.py measures how soon): the stops went out
    # after the fault, and nothing moved the robot after them.
    assert len(_zeros_after(session, at[0])) >= 3
    # Latched: the sensor is healthy again, the robot stays stopped until re-armed.
    setattr(session.fake, target, None)
    wait_for(lambda: _fresh(session), "fresh readings of both sensors")
    with pytest.raises(HaltedError):
        session.drive.drive(DriveCommand(WheelSpeeds(2.0, 2.0), 0.1))
    assert _moves_after_the_stop(session, at[0]) == []


def test_a_robot_that_stops_answering_halts(session: BenchSession) -> None:
    assert session.fake is not None
    at = _inject_later(0.3, setattr, session.fake.x80, "silent", True)
    with pytest.raises(HaltedError, match="robot link lost"):
        session.drive.drive(HALTED)
    flush(session.drive, session.fake.x80)
    assert len(_zeros_after(session, at[0])) >= 3
    with pytest.raises(HaltedError):  # latched
        session.drive.drive(DriveCommand(WheelSpeeds(2.0, 2.0), 0.1))
    assert _moves_after_the_stop(session, at[0]) == []


def test_a_halted_run_is_on_disk_with_its_reason(session: BenchSession, tmp_path: Path) -> None:
    assert session.fake is not None
    journal = tmp_path / "run.jsonl"
    _inject_later(1.0, setattr, session.fake, "position_fault", "silent")
    # Halted while driving (HaltedError) or refused while reading the stopped robot (StaleSensorError).
    with pytest.raises((HaltedError, StaleSensorError)):
        run_experiment(
            "rls",
            session.drive,
            session.sensor,
            LEG,
            robot=RobotSetup(truth=session.truth),
            log=RunLog(journal=journal),
        )
    record = RunRecord.load(journal)
    assert record.end is not None and "position reading" in record.end
    assert record.waypoints  # what was done before the fault is there
