"""HMC5883L magnetometer: register set-up, sample decoding and heading (pure).

The data registers are big-endian and ordered X, Z, Y; -4096 on an axis
means ADC overflow. Heading = atan2(Y_c, X_c) + declination, with hard-iron
offsets (and optional per-axis scales) removed first; the compass heading
grows clockwise, so the robot's counter-clockwise yaw is its negative plus a
mounting offset (configuration). Facts from the project's hardware notes,
section 3.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Iterable
from dataclasses import dataclass

from rlsdrive import checks

__all__ = [
    "ADDRESS",
    "GAINS",
    "IDENTITY",
    "CompassCalibration",
    "MagneticSample",
    "decode_sample",
    "hard_iron_calibration",
    "heading",
    "sample_from_counts",
    "setup_writes",
]

ADDRESS = 0x1E
REG_CONFIG_A, REG_CONFIG_B, REG_MODE, REG_DATA, REG_STATUS, REG_ID = 0x00, 0x01, 0x02, 0x03, 0x09, 0x0A
IDENTITY = b"H43"
OVERFLOW = -4096
GAINS = {0: 1370, 1: 1090, 2: 820, 3: 660, 4: 440, 5: 390, 6: 330, 7: 230}
"""LSB per gauss of each gain setting GN (HMC5883L, not the older HMC5883)."""
_RATES = {0.75: 0, 1.5: 1, 3.0: 2, 7.5: 3, 15.0: 4, 30.0: 5, 75.0: 6}
_AVERAGES = {1: 0, 2: 1, 4: 2, 8: 3}


def setup_writes(gain: int = 1, rate_hz: float = 15.0, averaging: int = 8) -> list[tuple[int, int]]:
    """(register, value) writes for continuous measurement (CRA, CRB, mode)."""
    if gain not in GAINS:
        raise ValueError(f"gain must be 0..7, got {gain!r}")
    if rate_hz not in _RATES:
        raise ValueError(f"rate must be one of {sorted(_RATES)} Hz, got {rate_hz!r}")
    if averaging not in _AVERAGES:
        raise ValueError(f"averaging must be 1, 2, 4 or 8, got {averaging!r}")
    config_a = (_AVERAGES[averaging] << 5) | (_RATES[rate_hz] << 2)
    return [(REG_CONFIG_A, config_a), (REG_CONFIG_B, gain << 5), (REG_MODE, 0x00)]


@dataclass(frozen=True, slots=True)
class MagneticSample:
    """One reading, in gauss; None on an axis that overflowed."""

    x: float | None
    y: float | None
    z: float | None

    @property
    def overflow(self) -> bool:
        """Whether any axis overflowed."""
        return self.x is None or self.y is None or self.z is None


def decode_sample(data: bytes, gain: int = 1) -> MagneticSample:
    """Decode the six data bytes read from register 0x03 (X, Z, Y; big-endian)."""
    if len(data) != 6:
        raise ValueError(f"expected the 6 data bytes, got {len(data)}")
    x, z, y = struct.unpack(">3h", data)
    return sample_from_counts(x, y, z, gain)


def sample_from_counts(x: int, y: int, z: int, gain: int = 1) -> MagneticSample:
    """Raw counts of the three axes at a gain setting, in gauss (None where -4096: overflow)."""
    lsb = GAINS[gain]
    return MagneticSample(*(None if c == OVERFLOW else c / lsb for c in (x, y, z)))


@dataclass(frozen=True, slots=True)
class CompassCalibration:
    """Hard-iron offsets and per-axis scales (gauss), declination and mounting (rad)."""

    offset_x: float = 0.0
    offset_y: float = 0.0
    scale_x: float = 1.0
    scale_y: float = 1.0
    declination: float = 0.0

    def __post_init__(self) -> None:
        # Offsets within the sensor's +/-8.1 gauss range; scales positive and far from 0 (a
        # zero scale would read every heading along one axis).
        checks.in_range("CompassCalibration", "offset_x", self.offset_x, -8.1, 8.1, "gauss")
        checks.in_range("CompassCalibration", "offset_y", self.offset_y, -8.1, 8.1, "gauss")
        checks.in_range("CompassCalibration", "scale_x", self.scale_x, 0.1, 10.0)
        checks.in_range("CompassCalibration", "scale_y", self.scale_y, 0.1, 10.0)
        checks.in_range("CompassCalibration", "declination", self.declination, -math.pi, math.pi, "rad")


def hard_iron_calibration(samples: Iterable[MagneticSample], declination: float = 0.0) -> CompassCalibration:
    """Offsets (max + min)/2 and scales (mean radius / axis radius) from a full turn of samples."""
    xs, ys = [], []
    for s in samples:
        if s.x is not None and s.y is not None:
            xs.append(s.x)
            ys.append(s.y)
    if len(xs) < 8:
        raise ValueError(f"need at least 8 valid samples of a full turn, got {len(xs)}")
    radius_x, radius_y = (max(xs) - min(xs)) / 2.0, (max(ys) - min(ys)) / 2.0
    if radius_x <= 0.0 or radius_y <= 0.0:
        raise ValueError("the samples do not span a turn: an axis did not change")
    mean = 0.5 * (radius_x + radius_y)
    return CompassCalibration(
        offset_x=(max(xs) + min(xs)) / 2.0,
        offset_y=(max(ys) + min(ys)) / 2.0,
        scale_x=mean / radius_x,
        scale_y=mean / radius_y,
        declination=declination,
    )


def heading(sample: MagneticSample, calibration: CompassCalibration | None = None) -> float:
    """Compass heading (clockwise from magnetic north + declination), in [0, 2 pi) rad."""
    if sample.x is None or sample.y is None:
        raise ValueError("the sample overflowed: no heading")
    c = calibration or CompassCalibration()
    x = (sample.x - c.offset_x) * c.scale_x
    y = (sample.y - c.offset_y) * c.scale_y
    return (math.atan2(y, x) + c.declination) % (2.0 * math.pi)
