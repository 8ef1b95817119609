import numpy as np
import pytest

from rlsdrive.analysis.stats import bootstrap_ci, mean_ci


def test_t_interval_of_known_data() -> None:
    e = mean_ci([1.0, 2.0, 3.0, 4.0])
    # mean 2.5, sd 1.291, t(0.975, 3) = 3.182
    assert e.mean == 2.5
    assert e.ci95 == pytest.approx((2.5 - 3.1824 * 1.2910 / 2, 2.5 + 3.1824 * 1.2910 / 2), abs=1e-3)


def test_t_interval_covers_the_mean_about_95_percent_of_the_time() -> None:
    rng = np.random.default_rng(0)
    hits = sum(lo <= 0.0 <= hi for lo, hi in (mean_ci(list(rng.normal(0, 1, 20))).ci95 for _ in range(2000)))
    assert 0.93 < hits / 2000 < 0.97


def test_single_value_has_no_spread() -> None:
    assert mean_ci([3.0]).ci95 == (3.0, 3.0)
    with pytest.raises(ValueError):
        mean_ci([])


def test_bootstrap_is_reproducible_and_brackets_the_estimate() -> None:
    data = np.random.default_rng(1).normal(5, 1, 30)

    def stat(idx: np.ndarray) -> np.ndarray:
        return data[idx].mean(axis=-1)  # type: ignore[no-any-return]

    a, b = bootstrap_ci(stat, 30, seed=3), bootstrap_ci(stat, 30, seed=3)
    assert a == b
    assert a.ci95[0] < a.mean < a.ci95[1]


def test_the_bootstrap_resamples_as_drawn_one_at_a_time() -> None:
    """Every resample at once gives the interval that drawing them in turn gives (the same draws, the
    same means): an independent loop over resamples, percentiles by numpy."""
    data = np.random.default_rng(2).lognormal(0.0, 0.5, 40)
    rng = np.random.default_rng(9)
    one_by_one = [data[rng.integers(0, 40, 40)].mean() for _ in range(500)]
    low, high = np.quantile(one_by_one, [0.025, 0.975])
    got = bootstrap_ci(lambda idx: data[idx].mean(axis=-1), 40, resamples=500, seed=9)
    assert got.ci95 == (float(low), float(high))
    assert got.mean == float(data.mean())


def test_a_statistic_that_does_not_reduce_the_last_axis_is_refused() -> None:
    """One number for the whole matrix of resamples would give an interval of zero width: refused."""
    data = np.random.default_rng(3).normal(0.0, 1.0, 20)
    with pytest.raises(ValueError, match="last axis"):
        bootstrap_ci(lambda idx: float(data[idx].mean()), 20)
