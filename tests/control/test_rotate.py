"""Nav2's rotate-to-heading step (R.1)-(R.2), against the time-optimal turn worked by hand."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import pytest

from rlsdrive.control.rotate import rotate_rate

RATE, ACCEL, DT = 1.8, 3.2, 0.05


def _turn(target: float, step: Callable[..., float] = rotate_rate) -> tuple[list[float], list[float]]:
    """Turn from rest at heading 0 towards `target`, integrating the rate; the headings and the rates."""
    heading, rate = 0.0, 0.0
    headings, rates = [heading], [rate]
    for _ in range(100):
        rate = step(rate, target - heading, RATE, ACCEL, DT)
        heading += rate * DT
        headings.append(heading)
        rates.append(rate)
    return headings, rates


def _accelerating_only(previous: float, error: float, rate: float, accel: float, dt: float) -> float:
    """(R.1) without (R.2): the law pursuit had before."""
    step = accel * dt
    return max(previous - step, min(previous + step, math.copysign(rate, error)))


@pytest.mark.parametrize("target", [0.3, math.pi / 2, math.pi, -2.5])
def test_a_turn_ends_on_its_heading_near_the_time_optimal_turns_time(target: float) -> None:
    """The rest-to-rest turn of least time under |w| <= w_max, |dw/dt| <= a (bang-bang, a trapezoid or a
    triangle of rate) takes 2 w_max / a + (e - w_max^2 / a) / w_max, or 2 sqrt(e / a) when e < w_max^2 / a.
    The step reaches it (to 0.01 rad) at most four ticks before that (the step integrates ahead, and
    (R.2) brakes harder than a on the last periods) or one after, overshoots it by less than a degree
    and stays within 0.01 rad of it from then on (it dithers there by about a dt^2: the trackers stop
    turning at a threshold before)."""
    e = abs(target)
    optimal = (
        2 * RATE / ACCEL + (e - RATE**2 / ACCEL) / RATE if e >= RATE**2 / ACCEL else 2 * math.sqrt(e / ACCEL)
    )
    headings, rates = _turn(target)
    reached = next(k for k, h in enumerate(headings) if abs(target - h) < 0.01)
    assert optimal - 4 * DT <= reached * DT <= optimal + DT
    overshoot = max(math.copysign(1.0, target) * (h - target) for h in headings)
    assert overshoot < math.radians(1.0)
    assert all(abs(target - h) < 0.01 for h in headings[reached:])
    assert max(abs(r) for r in rates) <= RATE + 1e-12
    # Speeding up never exceeds the acceleration limit (braking may: (R.2) is applied last).
    assert all(abs(b) - abs(a) <= ACCEL * DT + 1e-12 for a, b in itertools.pairwise(rates))


def test_without_the_stopping_limit_the_turn_overshoots() -> None:
    """The negative control: (R.1) alone arrives at full rate and swings past the heading by about
    w_max^2 / (2 a) = 0.51 rad before it turns back."""
    headings, _ = _turn(math.pi / 2, _accelerating_only)
    assert max(h - math.pi / 2 for h in headings) > 0.3


def test_a_direction_of_its_own_is_kept() -> None:
    """A target straight behind: the turn goes the way it was going (`direction`), not the error's side."""
    assert rotate_rate(1.0, -math.pi + 0.01, RATE, ACCEL, DT, direction=1.0) == pytest.approx(
        1.0 + ACCEL * DT
    )
    assert rotate_rate(1.0, -math.pi + 0.01, RATE, ACCEL, DT) == pytest.approx(1.0 - ACCEL * DT)
