"""The rest window at a stop: poll a sensor over so many seconds of the run's clock."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from rlsdrive.ports import Clock
from rlsdrive.settings.localizer import REST_WINDOW

__all__ = ["REST_POLL_PERIOD", "REST_WINDOW", "poll_window"]

REST_POLL_PERIOD = 1.0 / 32.0
"""s between two polls: faster than the positioning system's 16 Hz, so that no reading is missed."""

T = TypeVar("T")


def poll_window(clock: Clock, window: float, period: float, poll: Callable[[], T]) -> list[T]:
    """`poll()` at once, then every `period` s until `window` s of `clock` have passed; its answers."""
    start = clock.now()
    answers = [poll()]
    while clock.now() - start < window - 1e-9:
        clock.sleep(period)
        answers.append(poll())
    return answers
