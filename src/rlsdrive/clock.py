"""The wall clock, as the `rlsdrive.ports.Clock` a real robot runs on."""

from __future__ import annotations

import time

__all__ = ["WALL_CLOCK", "WallClock"]


class WallClock:
    """Monotonic time in s, and real sleeps: the bench's clock (`rlsdrive.ports.Clock`)."""

    def now(self) -> float:
        """`time.monotonic()`, in s."""
        return time.monotonic()

    def sleep(self, duration: float) -> None:
        """`time.sleep(duration)`."""
        time.sleep(duration)


WALL_CLOCK = WallClock()
"""The one wall clock (it has no state)."""
