"""The count dither: whole counts/s whose running mean follows the wanted speed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlsdrive.dither import CountDither, dither_slices, dither_state

QUANTUM = 2.0 * math.pi / 756  # rad/s per count/s
TICK = 0.001  # s


@pytest.mark.parametrize("seed", range(6))
def test_the_running_mean_stays_within_half_a_count_of_the_wanted_speed(seed: int) -> None:
    """The oracle: after every slice, the counts x ticks sent are within half a count x the slice of
    what the wanted speed asks (first-order sigma-delta), half counts (ties) included."""
    rng = np.random.default_rng(seed)
    right, left = float(rng.uniform(-500.0, 500.0)), 0.5 + int(rng.integers(-5, 6))
    ticks, per_slice = int(rng.integers(1, 3000)), int(rng.integers(1, 120))
    slices = dither_slices(dither_state(right, left), ticks, per_slice, QUANTUM, TICK)
    weights = np.rint(slices[:, 2] / TICK)
    assert weights.sum() == ticks and (weights[:-1] == per_slice).all()
    for column, wanted in ((0, right), (1, left)):
        counts = slices[:, column] / QUANTUM
        assert np.allclose(counts, np.rint(counts), atol=1e-9)  # whole counts/s
        sent, asked = np.cumsum(np.rint(counts) * weights), wanted * np.cumsum(weights)
        assert np.all(np.abs(sent - asked) <= 0.5 * weights + 1e-9)


def test_the_slices_are_the_drivers_count_dither_slice_by_slice() -> None:
    """Both wheels' slices are what `CountDither` (the real driver's) sends, and a second call carries
    the running mean on."""
    state = dither_state(123.4, -7.5)
    right, left = CountDither(123.4), CountDither(-7.5)
    for ticks in (170, 33):
        for slice_ in dither_slices(state, ticks, 50, QUANTUM, TICK):
            n = round(slice_[2] / TICK)
            assert (slice_[0], slice_[1]) == (right.next(n) * QUANTUM, left.next(n) * QUANTUM)


def test_a_slice_must_weigh_something() -> None:
    with pytest.raises(ValueError, match="slice weight must be > 0"):
        CountDither(1.0).next(0)
