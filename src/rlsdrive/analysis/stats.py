"""Confidence intervals over runs."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import stats

__all__ = ["Estimate", "bootstrap_ci", "mean_ci"]


@dataclass(frozen=True, slots=True)
class Estimate:
    """A mean over runs and its 95 % confidence interval."""

    mean: float
    ci95: tuple[float, float]

    def to_dict(self) -> dict[str, float | list[float]]:
        """``{"mean": x, "ci95": [lo, hi]}``."""
        return {"mean": self.mean, "ci95": [self.ci95[0], self.ci95[1]]}


def mean_ci(values: Sequence[float], level: float = 0.95) -> Estimate:
    """Mean and Student-t confidence interval of independent runs.

    With a single value the interval is that value (no spread can be estimated).
    """
    data = np.asarray(values, dtype=np.float64)
    if data.size == 0:
        raise ValueError("no values to average")
    mean = float(data.mean())
    if data.size == 1:
        return Estimate(mean, (mean, mean))
    half = float(stats.t.ppf(0.5 + level / 2.0, data.size - 1) * data.std(ddof=1) / math.sqrt(data.size))
    return Estimate(mean, (mean - half, mean + half))


def bootstrap_ci(
    statistic: Callable[[NDArray[np.intp]], NDArray[np.float64] | float],
    runs: int,
    resamples: int = 2000,
    seed: int = 0,
    level: float = 0.95,
) -> Estimate:
    """Percentile-bootstrap interval of a statistic of paired runs.

    Parameters
    ----------
    statistic : callable
        Maps run indices (with repetitions) along the last axis to the statistic: a vector of
        indices to a number, a matrix of them (one resample a row) to one number a row, as
        ``data[idx].mean(axis=-1)`` does (every resample at once: a thousand times fewer calls).
    runs : int
        Number of runs; ``statistic(arange(runs))`` is the point estimate.
    resamples : int
        Bootstrap resamples.
    seed : int
        Seed of the resampling, so the interval is reproducible.
    """
    if runs < 1:
        raise ValueError("no runs to resample")
    point = float(statistic(np.arange(runs)))
    if runs == 1:
        return Estimate(point, (point, point))
    # The same draws as `resamples` vectors of `runs` drawn in turn, one a row.
    samples = np.asarray(statistic(np.random.default_rng(seed).integers(0, runs, (resamples, runs))))
    if samples.shape != (resamples,):
        raise ValueError(
            f"bootstrap_ci: the statistic must reduce the last axis (one value per resample, "
            f"{resamples}), got shape {samples.shape}"
        )
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(samples, [alpha, 1.0 - alpha])
    return Estimate(point, (float(low), float(high)))
