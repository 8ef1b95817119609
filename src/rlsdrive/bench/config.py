"""The bench file: where the devices are, how the robot is wired, the safety limits.

A TOML file with one table per device (all keys optional; defaults in
brackets are the factory settings or the thesis's values)::

    [robot]            # the X80Pro's WiFi module: X80Settings
    host = "192.168.0.201"
    port = 10001
    counts_per_rev = 756
    invert_left = false          # [L] check on the robot
    invert_right = true          # [L] check on the robot
    command_rate = 20.0
    link_timeout = 1.0

    [geometry]         # the nominal model the navigator uses
    wheel_radius = 0.0825
    wheel separation = 0.28
    max_wheel_speed = 9.09
    mass = 3.5

    [positioning]      # Marvelmind hedgehog on a serial port
    device = "/dev/ttyACM0"
    baudrate = 500000
    address = 0                  # 0: any hedgehog
    max_speed = 2.0              # m/s, plausibility

    [compass]          # HMC5883L over a serial bridge or I2C
    transport = "serial"         # or "i2c"
    device = "/dev/ttyUSB0"      # serial
    baudrate = 115200            # serial
    i2c_bus = 1                  # i2c: /dev/i2c-1
    i2c_address = 0x1E           # i2c
    gain = 1
    offset_x = 0.0               # hard-iron offsets, gauss (rlsdrive compass calibrate)
    offset_y = 0.0
    scale_x = 1.0
    scale_y = 1.0
    declination_deg = 0.0
    heading_sign = -1.0          # yaw = sign * heading + offset
    heading_offset_deg = 90.0    # magnetic north along the world's +y
    max_turn_rate = 8.0          # rad/s, plausibility

    [safety]
    max_age = 0.3                # s without a new reading: halt
    link_timeout = 0.3           # s without a datagram from the robot: halt

Unknown keys, values of the wrong type, numbers beyond a float, and text
that is not printable (a NUL, a newline in a host name) are errors that name
the file, the table and the key.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

from rlsdrive import checks
from rlsdrive.datatypes import X80PRO, RobotGeometry
from rlsdrive.hw.hmc5883l import GAINS, CompassCalibration
from rlsdrive.hw.x80_settings import X80Settings

__all__ = [
    "BenchConfig",
    "BenchFileError",
    "CompassConfig",
    "PositioningConfig",
    "SafetyConfig",
    "load_bench_config",
]


class BenchFileError(ValueError):
    """A bench file that cannot be used; the message names the file, table and key."""


MAX_BENCH_FILE_BYTES = 64 * 1024
"""A bench file is a few dozen lines; anything larger is not one."""


def _device(owner: str, device: str) -> None:
    if not device or "\x00" in device:
        raise ValueError(f"{owner}.device must name a serial port, got {device!r}")


@dataclass(frozen=True, slots=True)
class PositioningConfig:
    """The Marvelmind hedgehog's serial port."""

    device: str = "/dev/ttyACM0"
    baudrate: int = 500_000
    address: int = 0
    max_speed: float = 2.0

    def __post_init__(self) -> None:
        _device("PositioningConfig", self.device)
        checks.in_range("PositioningConfig", "baudrate", self.baudrate, 300, 10_000_000, "baud")
        checks.in_range("PositioningConfig", "address", self.address, 0, 255)
        checks.in_range("PositioningConfig", "max_speed", self.max_speed, 0.0, 20.0, "m/s", low_open=True)


@dataclass(frozen=True, slots=True)
class CompassConfig:
    """The compass: a serial bridge or the HMC5883L on an I2C bus."""

    transport: str = "serial"
    device: str = "/dev/ttyUSB0"
    baudrate: int = 115_200
    i2c_bus: int = 1
    i2c_address: int = 0x1E
    gain: int = 1
    offset_x: float = 0.0
    offset_y: float = 0.0
    scale_x: float = 1.0
    scale_y: float = 1.0
    declination_deg: float = 0.0
    heading_sign: float = -1.0
    heading_offset_deg: float = 90.0
    max_turn_rate: float = 8.0

    def __post_init__(self) -> None:
        owner = "CompassConfig"
        if self.transport not in ("serial", "i2c"):
            raise ValueError(f"{owner}.transport must be 'serial' or 'i2c', got {self.transport!r}")
        _device(owner, self.device)
        checks.in_range(owner, "baudrate", self.baudrate, 300, 10_000_000, "baud")
        checks.in_range(owner, "i2c_bus", self.i2c_bus, 0, 255)
        checks.in_range(owner, "i2c_address", self.i2c_address, 0x03, 0x77)
        if self.gain not in GAINS:
            raise ValueError(f"{owner}.gain must be one of {sorted(GAINS)}, got {self.gain!r}")
        if self.heading_sign not in (-1.0, 1.0):
            raise ValueError(f"{owner}.heading_sign must be 1 or -1, got {self.heading_sign!r}")
        checks.in_range(owner, "heading_offset_deg", self.heading_offset_deg, -360.0, 360.0, "deg")
        checks.in_range(owner, "declination_deg", self.declination_deg, -180.0, 180.0, "deg")
        checks.in_range(owner, "max_turn_rate", self.max_turn_rate, 0.0, 50.0, "rad/s", low_open=True)
        _ = self.calibration  # its offsets and scales check themselves

    @property
    def calibration(self) -> CompassCalibration:
        """The hard-iron calibration and declination."""
        return CompassCalibration(
            self.offset_x, self.offset_y, self.scale_x, self.scale_y, math.radians(self.declination_deg)
        )


@dataclass(frozen=True, slots=True)
class SafetyConfig:
    """The watchdog's limits."""

    max_age: float = 0.3
    link_timeout: float = 0.3

    def __post_init__(self) -> None:
        for name in ("max_age", "link_timeout"):
            checks.in_range("SafetyConfig", name, getattr(self, name), 0.01, 10.0, "s")


@dataclass(frozen=True, slots=True)
class _GeometryConfig:
    wheel_radius: float = X80PRO.wheel_radius
    wheel_separation: float = X80PRO.wheel_separation
    max_wheel_speed: float = X80PRO.max_wheel_speed
    mass: float = X80PRO.mass


@dataclass(frozen=True, slots=True)
class BenchConfig:
    """The whole bench."""

    robot: X80Settings = field(default_factory=X80Settings)
    geometry: RobotGeometry = X80PRO
    positioning: PositioningConfig = field(default_factory=PositioningConfig)
    compass: CompassConfig = field(default_factory=CompassConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    source: str = "<defaults>"


def _table(data: dict[str, Any], name: str, kind: type[Any], file: str) -> Any:
    raw = data.get(name, {})
    if not isinstance(raw, dict):
        raise BenchFileError(f"{file}: [{name}] must be a table")
    known = {f.name: f for f in fields(kind)}
    values: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in known:
            raise BenchFileError(f"{file}: [{name}] unknown key {key!r} (known: {', '.join(known)})")
        default = known[key].default
        expected = type(default) if default is not MISSING else str
        if (default is None or isinstance(default, tuple)) and isinstance(value, list):
            if not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
                raise BenchFileError(
                    f"{file}: [{name}] {key} must be a list of integers, got {checks.shown(value)}"
                )
            value, expected = tuple(value), tuple
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            if not checks.in_float_range(value):
                raise BenchFileError(f"{file}: [{name}] {key} is too large: {checks.shown(value)}")
            value = float(value)
        if type(value) is not expected:
            raise BenchFileError(
                f"{file}: [{name}] {key} must be {expected.__name__}, "
                f"got {type(value).__name__} {checks.shown(value)}"
            )
        if isinstance(value, str) and not value.isprintable():
            raise BenchFileError(
                f"{file}: [{name}] {key} must be printable text (no NUL, newline or other control "
                f"character), got {checks.shown(value)}"
            )
        values[key] = value
    try:
        return kind(**values)
    except ValueError as error:
        raise BenchFileError(f"{file}: [{name}] {error}") from error


def load_bench_config(file: str | Path) -> BenchConfig:
    """Read a bench file (see the module docstring).

    Raises
    ------
    BenchFileError
        Unreadable file, invalid TOML, an unknown table or key, a wrong type
        or value.
    """
    path = Path(file)
    try:
        if not path.exists():
            raise BenchFileError(f"{file}: cannot read: no such file")
        problem = checks.file_problem(path, MAX_BENCH_FILE_BYTES)
        if problem:
            raise BenchFileError(f"{file}: {problem}")
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise BenchFileError(f"{file}: cannot read: {error.strerror}") from error
    except UnicodeDecodeError as error:
        raise BenchFileError(f"{file}: not UTF-8 text (byte {error.start})") from error
    try:
        data = checks.toml_document(text)
    except ValueError as error:
        raise BenchFileError(f"{file}: {error}") from None
    tables = ("robot", "geometry", "positioning", "compass", "safety")
    for name in data:
        if name not in tables:
            raise BenchFileError(f"{file}: unknown table [{name}] (known: {', '.join(tables)})")
    g: _GeometryConfig = _table(data, "geometry", _GeometryConfig, str(file))
    try:
        geometry = RobotGeometry(
            g.wheel_radius, g.wheel_radius, g.wheel_separation, g.max_wheel_speed, g.mass
        )
    except ValueError as error:
        raise BenchFileError(f"{file}: [geometry] {error}") from error
    return BenchConfig(
        robot=_table(data, "robot", X80Settings, str(file)),
        geometry=geometry,
        positioning=_table(data, "positioning", PositioningConfig, str(file)),
        compass=_table(data, "compass", CompassConfig, str(file)),
        safety=_table(data, "safety", SafetyConfig, str(file)),
        source=str(file),
    )
