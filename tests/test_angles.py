import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rlsdrive.angles import angle_diff, wrap_angle

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)


@given(finite)
def test_wrap_angle_lands_in_half_open_interval(angle: float) -> None:
    wrapped = wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi


@given(finite)
def test_wrap_angle_keeps_the_direction(angle: float) -> None:
    wrapped = wrap_angle(angle)
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-6)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-6)


def test_wrap_angle_maps_minus_pi_to_pi() -> None:
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)


def test_angle_diff_takes_the_short_way_round() -> None:
    assert angle_diff(math.radians(179), math.radians(-179)) == pytest.approx(math.radians(-2))
    assert angle_diff(math.radians(-179), math.radians(179)) == pytest.approx(math.radians(2))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_wrap_angle_rejects_non_finite(bad: float) -> None:
    with pytest.raises(ValueError, match="finite"):
        wrap_angle(bad)
