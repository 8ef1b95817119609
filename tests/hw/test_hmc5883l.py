import math
import struct

import pytest

from rlsdrive.hw import hmc5883l as hmc


def test_setup_writes_the_datasheet_example() -> None:
    assert hmc.setup_writes(gain=5) == [(0x00, 0x70), (0x01, 0xA0), (0x02, 0x00)]
    assert hmc.setup_writes() == [(0x00, 0x70), (0x01, 0x20), (0x02, 0x00)]
    with pytest.raises(ValueError, match="gain"):
        hmc.setup_writes(gain=8)


def test_decoding_reads_x_z_y_big_endian() -> None:
    sample = hmc.decode_sample(struct.pack(">3h", 1090, -545, 218))  # X, Z, Y
    assert (sample.x, sample.y, sample.z) == pytest.approx((1.0, 0.2, -0.5))


def test_overflow_is_flagged() -> None:
    sample = hmc.decode_sample(struct.pack(">3h", -4096, 10, 10))
    assert sample.overflow and sample.x is None
    with pytest.raises(ValueError, match="overflow"):
        hmc.heading(sample)


def test_heading_with_hard_iron_offsets_and_declination() -> None:
    true = [math.radians(d) for d in range(0, 360, 10)]
    # A distorted circle: offsets (0.1, -0.05) gauss, y axis 20 % weaker.
    samples = [hmc.MagneticSample(0.1 + 0.3 * math.cos(t), -0.05 + 0.24 * math.sin(t), 0.4) for t in true]
    calibration = hmc.hard_iron_calibration(samples, declination=math.radians(-14.0))
    assert (calibration.offset_x, calibration.offset_y) == pytest.approx((0.1, -0.05), abs=1e-9)
    for t, s in zip(true, samples, strict=True):
        got = hmc.heading(s, calibration)
        expected = (t + math.radians(-14.0)) % (2 * math.pi)
        assert math.cos(got - expected) == pytest.approx(1.0, abs=1e-9)


def test_calibration_needs_a_turn() -> None:
    with pytest.raises(ValueError, match="at least 8"):
        hmc.hard_iron_calibration([hmc.MagneticSample(0.1, 0.1, 0.1)] * 3)
