"""Spatially correlated floor irregularities (seams, patches: the thesis's "difformités")."""

from __future__ import annotations

import math

import numpy as np

from rlsdrive.sim.arrays import Rows

__all__ = ["FloorField", "wave_sum"]

Waves = tuple[tuple[float, float, float], ...]
"""Planar waves (k_x in rad/m, k_y in rad/m, phase in rad)."""


class FloorField:
    """A smooth random field over the floor, zero mean and unit variance.

    A sum of random planar waves (random Fourier features), whose covariance
    tends to exp(-d^2 / (2 l^2)) between two points d apart: two wheels 0.28 m
    apart feel different floor when l is of that order, so the irregularities
    both slow the robot and turn it.

    Parameters
    ----------
    correlation_length : float
        l, in m (> 0).
    rng : numpy.random.Generator
        Source of the realisation.
    waves : int
        Number of planar waves.
    """

    def __init__(self, correlation_length: float, rng: np.random.Generator, waves: int = 12) -> None:
        if not (correlation_length > 0.0 and math.isfinite(correlation_length)):
            raise ValueError(f"correlation_length must be > 0, got {correlation_length!r} m")
        if waves < 1:
            raise ValueError(f"waves must be >= 1, got {waves!r}")
        k = rng.normal(0.0, 1.0 / correlation_length, size=(waves, 2))
        phase = rng.uniform(0.0, 2.0 * math.pi, size=waves)
        self.waves: Waves = tuple((float(a), float(b), float(c)) for (a, b), c in zip(k, phase, strict=True))
        self.scale = math.sqrt(2.0 / waves)

    def __call__(self, x: float, y: float) -> float:
        """Return the field's value at (x, y) in m (dimensionless)."""
        return wave_sum(self.waves, self.scale, x, y)


def wave_sum(waves: Rows, scale: float, x: float, y: float) -> float:
    """scale * sum of cos(k . (x, y) + phase) over `waves`, at (x, y) in m (a numpy array of rows, too)."""
    total = 0.0
    for i in range(len(waves)):
        wave = waves[i]
        total += math.cos(wave[0] * x + wave[1] * y + wave[2])
    return scale * total
