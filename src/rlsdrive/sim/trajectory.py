"""The true trajectory a plant logs: (time, x, y, theta) after every step, wait and placement."""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Sequence
from typing import TYPE_CHECKING

from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import Pose
from rlsdrive.sim.step import PlantState

__all__ = ["TrajectoryLog"]


class TrajectoryLog:
    """The log of a plant's true poses and its reading (a base of `rlsdrive.sim.plant.Plant`): in
    lists here; `rlsdrive.sim.compiled.CompiledPlant` keeps it in the array its loops write, by
    overriding the private accessors."""

    time: float
    _state: PlantState

    if TYPE_CHECKING:

        @property
        def pose(self) -> Pose:
            """The true pose now (the plant's)."""
            ...

    def _start_log(self, start: Pose) -> None:
        """Begin the log at time 0 and `start`."""
        self._times, self._xs, self._ys, self._thetas = [0.0], [start.x], [start.y], [start.theta]

    @property
    def times(self) -> Sequence[float]:
        """The log's times since the start, in s: after every step, wait and placement."""
        return self._column(0)

    @property
    def xs(self) -> Sequence[float]:
        """The true x at each of `times`, in m."""
        return self._column(1)

    @property
    def ys(self) -> Sequence[float]:
        """The true y at each of `times`, in m."""
        return self._column(2)

    @property
    def thetas(self) -> Sequence[float]:
        """The true heading at each of `times`, in rad."""
        return self._column(3)

    def pose_at(self, t: float) -> Pose:
        """Return the true pose at time `t` (s) from the log, linearly interpolated."""
        i = self._logged_until(t)
        if i == 0:
            return Pose(*self._entry(0)[1:])
        if i >= self._logged():
            return self.pose
        t0, x0, y0, th0 = self._entry(i - 1)
        t1, x1, y1, th1 = self._entry(i)
        a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        return Pose(x0 + a * (x1 - x0), y0 + a * (y1 - y0), th0 + a * angle_diff(th1, th0))

    def _logged(self) -> int:
        """How many entries the log holds."""
        return len(self._times)

    def _logged_until(self, t: float) -> int:
        """How many of the log's entries are at or before `t` (s)."""
        return bisect_right(self._times, t)

    def _entry(self, i: int) -> tuple[float, float, float, float]:
        """Return the log's entry `i`: time (s), x, y (m), theta (rad)."""
        return self._times[i], self._xs[i], self._ys[i], self._thetas[i]

    def _column(self, index: int) -> Sequence[float]:
        """One of the log's columns (time, x, y, theta), as a list."""
        return (self._times, self._xs, self._ys, self._thetas)[index]

    def _log(self) -> None:
        state = self._state
        self._times.append(self.time)
        self._xs.append(state.x)
        self._ys.append(state.y)
        self._thetas.append(state.theta)
