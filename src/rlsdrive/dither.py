"""Whole-count speed commands whose running mean follows a real-valued speed.

Motor boards such as the X80's take speeds in whole encoder counts per
second. A driver that re-sends the command every slice can alternate between
neighbouring counts so that the mean over the command is the wanted speed
(first-order sigma-delta modulation). Used by the simulated driver and the
real one alike.
"""

from __future__ import annotations

__all__ = ["CountDither"]


class CountDither:
    """Sigma-delta over slices of one command, for one wheel.

    Parameters
    ----------
    wanted : float
        The wanted speed, in counts/s (any real number).
    """

    def __init__(self, wanted: float) -> None:
        self._wanted = wanted
        self._done = 0  # slice weights (e.g. timer ticks) so far
        self._sent = 0.0  # counts/s x weight sent so far

    def next(self, weight: int) -> int:
        """The whole counts/s to send for the next slice of `weight` (> 0) time units."""
        if weight <= 0:
            raise ValueError(f"slice weight must be > 0, got {weight!r}")
        counts = round((self._wanted * (self._done + weight) - self._sent) / weight)
        self._sent += counts * weight
        self._done += weight
        return counts
