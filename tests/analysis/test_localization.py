"""Each method's best localization and the dropout split, against the per-run errors themselves."""

from __future__ import annotations

import math
import statistics

import pytest

from rlsdrive.analysis.localization import best_localizations, dropout_split, sensor_floor
from rlsdrive.analysis.metrics import evaluate
from rlsdrive.run.methods import Method
from rlsdrive.sim.sensor_models import SENSOR_MODELS, SENSORS
from rlsdrive.studies.comparison import compare_localizations


@pytest.fixture(scope="module")
def comparisons() -> dict[str, object]:
    return compare_localizations(
        ["raw", "rest-average"], surfaces=["cement"], methods=[Method.FEEDBACK, Method.RLS], runs=3, jobs=1
    )


def test_the_best_is_the_smallest_mean_of_the_runs_true_errors(comparisons: dict) -> None:  # type: ignore[type-arg]
    choices = best_localizations(comparisons)
    assert [(c.surface, c.method) for c in choices] == [("cement", Method.FEEDBACK), ("cement", Method.RLS)]
    for choice in choices:
        means = {
            label: statistics.mean(
                evaluate(r).true.mean_position_error_m  # type: ignore[union-attr]
                for r in comparison.result("cement", choice.method).records
            )
            for label, comparison in comparisons.items()
        }
        assert choice.baseline == "raw" and choice.kind == "true"
        assert choice.best == min(means, key=means.__getitem__)
        assert choice.best_error is not None and choice.best_error.mean == pytest.approx(means[choice.best])
        assert choice.gain == pytest.approx(means["raw"] / means[choice.best])


def test_the_dropout_split_averages_the_blind_waypoints_apart(comparisons: dict) -> None:  # type: ignore[type-arg]
    sensors = SENSOR_MODELS["dropouts"]
    comparison = comparisons["raw"]
    blind = [i for i, p in enumerate(comparison.path.waypoints) if i > 0 and not sensors.sees(p.x, p.y)]
    assert blind == [5, 6, 7, 8, 9]
    split = next(s for s in dropout_split(comparison, sensors) if s.method is Method.RLS)
    runs = [evaluate(r).true.position_errors for r in comparison.result("cement", Method.RLS).records]  # type: ignore[union-attr]
    inside = statistics.mean(statistics.mean(e[i - 1] for i in blind) for e in runs)
    assert split.inside is not None and split.inside.mean == pytest.approx(inside)
    with pytest.raises(ValueError, match="no dropout zone"):
        dropout_split(comparison, SENSORS)


def test_the_sensor_floor_is_the_rayleigh_mean() -> None:
    assert sensor_floor(SENSORS) == pytest.approx(0.01 * math.sqrt(math.pi / 2))
    assert sensor_floor(SENSOR_MODELS["white"]) == 0.0
