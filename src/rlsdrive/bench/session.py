"""Open the bench: the devices behind the ports, with the watchdog armed.

`open_bench(config)` opens the X80Pro's UDP link, the Marvelmind's serial
port and the compass (serial bridge or I2C), waits for fresh readings, and
yields a `BenchSession` whose drive base is guarded by a `Watchdog` (stale or
implausible readings, lost link, SIGINT, SIGTERM). Everything is stopped and
closed on the way out, whatever happened. `fake_bench(...)` does the same
against the loopback fakes of `rlsdrive.fakes.bench`: the same drivers, the
same code path, a simulated robot.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, replace

from rlsdrive.bench.config import BenchConfig, CompassConfig, PositioningConfig
from rlsdrive.datatypes import Pose, RobotGeometry
from rlsdrive.fakes.bench import FakeBench
from rlsdrive.hw.i2c_compass import I2CCompass, open_i2c
from rlsdrive.hw.serial_sensors import (
    CombinedPoseSensor,
    CompassBridge,
    HeadingSource,
    MarvelmindSensor,
    open_serial,
)
from rlsdrive.hw.watchdog import Watchdog
from rlsdrive.hw.x80 import X80DriveBase
from rlsdrive.ports import TruthSource
from rlsdrive.run.record import FloorResistance
from rlsdrive.run.simulate import floor_resistance

__all__ = ["BenchSession", "ask_operator", "fake_bench", "open_bench", "open_compass"]


def ask_operator(direction: str, index: int) -> None:
    """Ask the operator to carry the robot back to the start and confirm."""
    input(f"Put the robot at the start pose for {direction} run {index + 1}, then press Enter: ")


@dataclass
class BenchSession:
    """An open bench.

    Attributes
    ----------
    drive : X80DriveBase
        The robot, guarded by `watchdog`.
    sensor : CombinedPoseSensor
        Position and heading.
    watchdog : Watchdog
        Its trips, with their times and reasons.
    geometry : RobotGeometry
        The nominal model.
    reset : callable
        ``reset(label, index)`` puts the robot back at the start before a run
        (the operator on the real bench).
    truth : TruthSource or None
        The simulated robot's true pose on the fake bench; None on the real one.
    floor_resistance : FloorResistance or None
        The floor's rolling resistance for the motor energy: the simulated
        floor's on the fake bench; unknown (None) on the real one.
    fake : FakeBench or None
        The fakes, for fault injection.
    """

    drive: X80DriveBase
    sensor: CombinedPoseSensor
    watchdog: Watchdog
    geometry: RobotGeometry
    reset: Callable[[str, int], None]
    truth: TruthSource | None = None
    floor_resistance: FloorResistance | None = None
    fake: FakeBench | None = None

    def to_start(self, label: str, index: int) -> None:
        """Put the stopped robot back at the start (`reset`), then take fresh readings.

        The sensors see the robot jump while it is carried: their checks are
        off meanwhile, and their faults and last readings are cleared after.
        A latched halt stays latched.
        """
        with self.watchdog.sensors_ignored():
            self.reset(label, index)
            self.sensor.clear_fault()
            self.sensor.wait_ready()

    def rearm(self) -> None:
        """Clear the sensors' faults, wait for fresh readings, clear the latch (an operator's decision)."""
        with self.watchdog.sensors_ignored():
            self.sensor.clear_fault()
            self.sensor.wait_ready()
        self.drive.rearm()


def open_compass(config: CompassConfig, stack: ExitStack) -> HeadingSource:
    """Open the compass of `config`, its port or bus closed with `stack`."""
    if config.transport == "i2c":
        bus = open_i2c(config.i2c_bus)
        close = getattr(bus, "close", None)
        if close is not None:
            stack.callback(close)
        return I2CCompass(
            bus, config.i2c_address, config.calibration, config.gain, max_turn_rate=config.max_turn_rate
        )
    port = open_serial(config.device, config.baudrate)
    stack.callback(port.close)
    return CompassBridge(port, config.calibration, config.gain, config.max_turn_rate)


def open_position(config: PositioningConfig, stack: ExitStack) -> MarvelmindSensor:
    """Open the Marvelmind hedgehog of `config`, its port closed with `stack`."""
    port = open_serial(config.device, config.baudrate)
    stack.callback(port.close)
    return MarvelmindSensor(port, config.address or None, config.max_speed)


@contextmanager
def open_bench(
    config: BenchConfig,
    reset: Callable[[str, int], None] = ask_operator,
    *,
    ready_timeout: float = 5.0,
    signals: bool = True,
) -> Iterator[BenchSession]:
    """Open every device of `config` and arm the watchdog (see the module docstring).

    Raises
    ------
    OSError
        A serial port or the I2C bus cannot be opened.
    StaleSensorError
        No fresh position or heading within `ready_timeout` s.
    LinkLostError
        The robot does not answer.
    """
    with ExitStack() as stack:
        position = open_position(config.positioning, stack)
        compass = open_compass(config.compass, stack)
        sensor = CombinedPoseSensor(
            position,
            compass,
            max_age=config.safety.max_age,
            heading_sign=config.compass.heading_sign,
            heading_offset=math.radians(config.compass.heading_offset_deg),
        )
        sensor.wait_ready(ready_timeout)
        drive = stack.enter_context(X80DriveBase(config.robot))
        watchdog = stack.enter_context(
            Watchdog(drive, sensor, link_timeout=config.safety.link_timeout, signals=signals)
        )
        yield BenchSession(drive, sensor, watchdog, config.geometry, reset)


def fake_config(bench: FakeBench, base: BenchConfig | None = None) -> BenchConfig:
    """Point `base` (defaults otherwise) at the fakes of `bench`."""
    base = base or BenchConfig()
    return replace(
        base,
        robot=replace(base.robot, host="127.0.0.1", port=bench.x80.port),
        positioning=replace(base.positioning, device=bench.marvelmind_device),
        compass=replace(base.compass, transport="serial", device=bench.compass_device),
        source=f"fake bench ({bench.surface}, seed {bench.seed})",
    )


@contextmanager
def fake_bench(
    surface: str = "cement",
    seed: int = 0,
    config: BenchConfig | None = None,
    *,
    signals: bool = True,
    compass_lines: str = "H",
) -> Iterator[BenchSession]:
    """Open a `BenchSession` on the loopback fakes around a simulated robot on `surface`.

    Between runs, `reset` carries the simulated robot back to the origin.
    """
    with FakeBench(surface, seed, compass_lines=compass_lines) as bench:
        start = Pose(0.0, 0.0, 0.0)

        def reset(label: str, index: int) -> None:
            bench.place(start)
            time.sleep(0.25)  # the sensors' next readings show the new pose

        with open_bench(fake_config(bench, config), reset, signals=signals) as session:
            session.truth = bench
            session.floor_resistance = floor_resistance(bench.robot)
            session.fake = bench
            yield session
