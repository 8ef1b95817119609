"""Whole-count speed commands whose running mean follows a real-valued speed.

Motor boards such as the X80's take speeds in whole encoder counts per
second. A driver that re-sends the command every slice can alternate between
neighbouring counts so that the mean over the command is the wanted speed
(first-order sigma-delta modulation). Used by the simulated driver and the
real one alike; `dither_counts` and `dither_slices` run as they are in
Python and compiled, from the same source, in the simulated robot's kernels
(`rlsdrive.sim.compiled`).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = ["CountDither", "DitherState", "dither_counts", "dither_slices", "dither_state"]

DitherState = npt.NDArray[np.float64]
"""Both wheels' dither: (wanted counts/s, units done, counts/s x units sent) right, then left."""


def dither_counts(wanted: float, done: float, sent: float, weight: int) -> tuple[int, float, float]:
    """One step of the sigma-delta: the whole counts/s to send for the next slice of `weight` (> 0)
    time units, `wanted` counts/s being wanted, `done` units and `sent` counts/s x units sent so far;
    with the new `done` and `sent`.

    The count is the one that brings the running mean closest to `wanted`:
    round((wanted (done + weight) - sent) / weight).
    """
    counts = round((wanted * (done + weight) - sent) / weight)
    return counts, done + weight, sent + counts * weight


def dither_state(right: float, left: float) -> DitherState:
    """Start a fresh dither of both wheels, `right` and `left` wanted in counts/s (`DitherState`)."""
    return np.array([right, 0.0, 0.0, left, 0.0, 0.0])


def dither_slices(
    state: DitherState, ticks: int, per_slice: int, quantum: float, tick: float
) -> npt.NDArray[np.float64]:
    """Return the slices that hold both wheels' dithered speeds for `ticks` timer ticks of `tick` s, each
    `per_slice` ticks long (the last one shorter): rows of (right, left in rad/s, duration in s),
    `quantum` rad/s a count/s. `state` (`DitherState`) is carried on in place."""
    slices = np.empty((math.ceil(ticks / per_slice), 3))
    done = 0
    for k in range(len(slices)):
        n = min(per_slice, ticks - done)
        right, state[1], state[2] = dither_counts(state[0], state[1], state[2], n)
        left, state[4], state[5] = dither_counts(state[3], state[4], state[5], n)
        slices[k, 0], slices[k, 1], slices[k, 2] = right * quantum, left * quantum, n * tick
        done += n
    return slices


class CountDither:
    """Sigma-delta over slices of one command, for one wheel (`dither_counts`).

    Parameters
    ----------
    wanted : float
        The wanted speed, in counts/s (any real number).
    """

    def __init__(self, wanted: float) -> None:
        self._wanted = wanted
        self._done = 0.0  # slice weights (e.g. timer ticks) so far
        self._sent = 0.0  # counts/s x weight sent so far

    def next(self, weight: int) -> int:
        """Return the whole counts/s to send for the next slice of `weight` (> 0) time units."""
        if weight <= 0:
            raise ValueError(f"slice weight must be > 0, got {weight!r}")
        counts, self._done, self._sent = dither_counts(self._wanted, self._done, self._sent, weight)
        return counts
