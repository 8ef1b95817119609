"""Simulated indoor positioning system and compass.

Both sample the plant's true trajectory at their own rate; a reading returns
the newest sample old enough to be available (latency), with its noise. A
sample read twice reads the same.
"""

from __future__ import annotations

import copy
import math
from typing import Self

import numpy as np

from rlsdrive.sim.floor import FloorField
from rlsdrive.sim.plant import Plant
from rlsdrive.sim.sensor_models import SensorModel

__all__ = ["Compass", "PositioningSystem"]


class _Sampled:
    def __init__(self, rate: float, latency: float, rng: np.random.Generator) -> None:
        self._period = 1.0 / rate
        self._latency = latency
        self._phase = float(rng.uniform(0.0, self._period))
        self._rng = rng
        self._cache: tuple[int, tuple[float, ...]] | None = None

    def listener(self, rng: np.random.Generator) -> Self:
        """Return a second reader of this sensor: the same sampling and systematic errors, its own jitter from
        `rng` (drawing from it leaves this sensor's readings unchanged)."""
        other = copy.copy(self)
        other._rng = rng
        other._cache = None
        return other

    def _sample_index(self, now: float) -> int:
        return math.floor((now - self._latency - self._phase) / self._period)

    def _sample_time(self, index: int) -> float:
        return max(0.0, self._phase + index * self._period)


class PositioningSystem(_Sampled):
    """A Marvelmind-like beacon system.

    A reading is the true position plus a smooth error field (a
    `FloorField` per coordinate, scaled by ``position_bias``) plus white
    jitter, sampled at ``position_rate`` and available ``position_latency``
    later.
    """

    def __init__(self, plant: Plant, model: SensorModel, rng: np.random.Generator) -> None:
        super().__init__(model.position_rate, model.position_latency, rng)
        self._plant = plant
        self._noise = model.position_noise
        self._bias = model.position_bias
        self._bias_x = FloorField(model.position_bias_length, rng)
        self._bias_y = FloorField(model.position_bias_length, rng)
        self._model = model

    def read(self) -> tuple[float, float]:
        """Return the newest available position sample, in m."""
        index = self._sample_index(self._plant.time)
        if self._cache is None or self._cache[0] != index:
            true = self._plant.pose_at(self._sample_time(index))
            if self._cache is not None and not self._model.sees(true.x, true.y):
                stale_x, stale_y = self._cache[1]  # behind an obstacle: nothing new, the last sample stays
                return stale_x, stale_y
            noise = self._rng.normal(0.0, self._noise, size=2) if self._noise > 0.0 else (0.0, 0.0)
            x = true.x + self._bias * self._bias_x(true.x, true.y) + float(noise[0])
            y = true.y + self._bias * self._bias_y(true.x, true.y) + float(noise[1])
            self._cache = (index, (x, y))
        x, y = self._cache[1]
        return x, y


class Compass(_Sampled):
    """An HMC5883L-like compass: heading with noise, a constant bias and a deviation curve."""

    def __init__(self, plant: Plant, model: SensorModel, rng: np.random.Generator) -> None:
        super().__init__(model.heading_rate, 0.0, rng)
        self._plant = plant
        self._noise = model.heading_noise
        self.bias = float(rng.normal(0.0, model.heading_bias)) if model.heading_bias > 0 else 0.0
        self._deviation = model.heading_deviation
        self._deviation_phase = float(rng.uniform(0.0, 2.0 * math.pi))

    def read(self) -> float:
        """Return the newest available heading sample, in rad (not wrapped)."""
        index = self._sample_index(self._plant.time)
        if self._cache is None or self._cache[0] != index:
            theta = self._plant.pose_at(self._sample_time(index)).theta
            noise = float(self._rng.normal(0.0, self._noise)) if self._noise > 0.0 else 0.0
            error = self.bias + self._deviation * math.sin(theta + self._deviation_phase)
            self._cache = (index, (theta + error + noise,))
        return self._cache[1][0]
