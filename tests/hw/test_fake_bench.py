"""End to end through the real drivers: UDP drive base, serial sensors, watchdog, on the fake bench."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from rlsdrive import evaluate, run_experiment
from rlsdrive.datatypes import Point, WheelSpeeds
from rlsdrive.fakes.bench import FakeBench
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.serial_sensors import CombinedPoseSensor, CompassBridge, MarvelmindSensor, open_serial
from rlsdrive.hw.watchdog import Watchdog
from rlsdrive.hw.x80 import X80DriveBase
from rlsdrive.hw.x80_settings import X80Settings
from rlsdrive.paths import WaypointPath
from rlsdrive.run.options import RunLog
from rlsdrive.settings import ExperimentConfig

PATH = WaypointPath("ell", (Point(0.0, 0.0), Point(0.5, 0.0), Point(0.5, 0.5)), 0.0)


class _CountingBase(X80DriveBase):
    """The UDP drive base, counting the control loop's calls of `set_wheels`."""

    def __init__(self, settings: X80Settings) -> None:
        super().__init__(settings)
        self.streamed = 0

    def set_wheels(self, wheels: WheelSpeeds) -> None:
        self.streamed += 1
        super().set_wheels(wheels)


@contextmanager
def _drivers(bench: FakeBench) -> Iterator[tuple[_CountingBase, CombinedPoseSensor, Watchdog]]:
    """The real drivers on the fake bench's devices, the watchdog armed."""
    position = MarvelmindSensor(open_serial(bench.marvelmind_device, 500_000))
    compass = CompassBridge(open_serial(bench.compass_device, 115_200))
    sensor = CombinedPoseSensor(position, compass, max_age=0.3, heading_offset=math.pi / 2)
    sensor.wait_ready()
    with (
        _CountingBase(X80Settings(host="127.0.0.1", port=bench.x80.port)) as base,
        Watchdog(base, sensor) as dog,
    ):
        yield base, sensor, dog


def test_a_run_through_the_real_drivers_follows_the_path(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with FakeBench("cement", 0) as bench:
        with _drivers(bench) as (base, sensor, _):
            record = run_experiment("rls", base, sensor, PATH, log=RunLog(journal=tmp_path / "bench.jsonl"))
        final = bench.pose()
    assert record.end == "completed"
    assert len(record.waypoints) == 3
    # The simulated X80 has its real geometry (wheels 3.6 % large): feedback keeps it near the path.
    assert math.hypot(final.x - 0.5, final.y - 0.5) < 0.08
    metrics = evaluate(record).measured
    assert metrics.final_position_error_m < 0.08


def test_the_filter_and_steered_legs_run_through_the_real_drivers() -> None:
    # The X80's encoders (its motor-sensor packets) feed the filter, its velocity slices steer the leg.
    config = ExperimentConfig.of(
        localization="ekf", heading_hold=True, arrival_tolerance=0.01, min_move_duration=0.5
    )
    with FakeBench("cement", 0) as bench:
        with _drivers(bench) as (base, sensor, _):
            record = run_experiment("rls-robust", base, sensor, PATH, config=config)
        final = bench.pose()
    assert record.end == "completed" and [w.index for w in record.waypoints] == [0, 1, 2]
    assert math.hypot(final.x - 0.5, final.y - 0.5) < 0.03  # the true pose, within a few cm


@pytest.mark.parametrize("method", ["pursuit-rls-robust", "mpc-rls-robust"])
def test_continuous_tracking_runs_through_the_real_drivers(method: str) -> None:
    """Each tracker streams wheel speeds to the UDP driver at 20 Hz (its re-send thread keeps
    them alive) from the filter on the encoders and serial sensors, in real time, to the path's end."""
    config = ExperimentConfig.of(localization="ekf")
    with FakeBench("cement", 0) as bench:
        with _drivers(bench) as (base, sensor, watchdog):
            record = run_experiment(method, base, sensor, PATH, config=config)
        final = bench.pose()
        streamed = [f for _, f in bench.x80.frames(x80.DID_VELOCITY_ALL) if f.data[:4] != bytes(4)]
    assert record.end == "completed" and [w.index for w in record.waypoints] == [0, 1, 2]
    assert watchdog.trips == []
    ticks = [t for s in record.segments for t in s.track]
    assert len(ticks) > 20 and all(s.kind == "tracking" for s in record.segments)
    # One command streamed a control tick, each reached the robot (with the re-sends between them).
    assert base.streamed == len(ticks) and len(streamed) >= len(ticks)
    # The ticks in order, and a period each at least on the whole (each tick's own work is taken from its
    # wait, so two ticks' poses may be read a little less than a period apart; a busy machine: more).
    period = 1.0 / config.tracker.control_rate
    assert all(b.time > a.time for a, b in itertools.pairwise(ticks))
    assert ticks[-1].time - ticks[0].time >= (len(ticks) - 1) * period - period
    assert math.hypot(final.x - 0.5, final.y - 0.5) < 0.05  # the true pose at the goal
