import math

import numpy as np
import pytest

from rlsdrive.datatypes import Pose
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity


def test_straight_segment_speed() -> None:
    v = measure_velocity(Pose(0, 0, 0), Pose(0.5, 0, 0), 1.0)
    assert (v.linear, v.angular) == pytest.approx((0.5, 0.0))


def test_heading_change_is_wrapped() -> None:
    v = measure_velocity(Pose(0, 0, math.radians(179)), Pose(0, 0, math.radians(-179)), 0.5)
    assert v.angular == pytest.approx(math.radians(2) / 0.5)


def test_signed_speed_is_negative_when_backing_up() -> None:
    v = measure_velocity(Pose(0, 0, 0), Pose(-0.2, 0, 0), 1.0)
    assert v.linear == pytest.approx(-0.2)
    assert measure_velocity(
        Pose(0, 0, 0), Pose(-0.2, 0, 0), 1.0, SpeedMeasure.UNSIGNED
    ).linear == pytest.approx(0.2)


def test_signed_projection_is_unbiased_for_rotations_in_place() -> None:
    # A rotation in place seen through 1 cm of position noise: the signed
    # measure averages to zero, the thesis's norm to a spurious forward speed.
    rng = np.random.default_rng(0)
    signed, unsigned = [], []
    for _ in range(4000):
        before = Pose(*rng.normal(0, 0.01, 2), 0.0)
        after = Pose(*rng.normal(0, 0.01, 2), math.pi / 2)
        signed.append(measure_velocity(before, after, 0.5).linear)
        unsigned.append(measure_velocity(before, after, 0.5, SpeedMeasure.UNSIGNED).linear)
    assert abs(np.mean(signed)) < 3 * np.std(signed) / math.sqrt(len(signed))
    assert np.mean(unsigned) > 0.02  # about 0.0177 m / 0.5 s, always >= 0


def test_duration_must_be_positive() -> None:
    with pytest.raises(ValueError, match="duration"):
        measure_velocity(Pose(0, 0, 0), Pose(1, 0, 0), 0.0)
