"""Each method's best localization, beside the first one compared (the thesis's ``raw``).

The positioning system's smooth error is a floor no localization at rest can
go under: a 2-D error with standard deviation sigma per coordinate has the
mean (Rayleigh) sigma sqrt(pi / 2), 0.0125 m for the thesis's 1 cm
(`sensor_floor`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from rlsdrive.analysis.stats import Estimate, mean_ci
from rlsdrive.analysis.summary import Comparison, MethodResult
from rlsdrive.run.methods import Method
from rlsdrive.sim.sensor_models import SensorModel

__all__ = ["DropoutSplit", "LocalizationChoice", "best_localizations", "dropout_split", "sensor_floor"]


def sensor_floor(sensors: SensorModel) -> float:
    """Mean 2-D error of the positioning system's smooth field, in m: sigma sqrt(pi / 2)."""
    return sensors.position_bias * math.sqrt(0.5 * math.pi)


@dataclass(frozen=True, slots=True)
class LocalizationChoice:
    """One method on one floor: its error with the first localization, and with its best.

    Attributes
    ----------
    surface : str
        The floor.
    method : Method
        The method.
    kind : str
        ``true`` (simulation) or ``measured``: which error the choice is made on.
    baseline : str
        The first localization of the comparison (the thesis's ``raw``), or
        the label of the first set of runs.
    baseline_error : Estimate or None
        Mean position error with it, in m, and its 95 % interval (None: no completed run).
    best : str
        The localization (or label) with the smallest mean position error.
    best_error : Estimate or None
        Its mean position error, in m.
    best_duration : Estimate or None
        Its mean run time, in s (first to last waypoint).
    best_motor_energy : Estimate or None
        Its motor energy, in J.
    """

    surface: str
    method: Method
    kind: str
    baseline: str
    baseline_error: Estimate | None
    best: str
    best_error: Estimate | None
    best_duration: Estimate | None
    best_motor_energy: Estimate | None

    @property
    def gain(self) -> float | None:
        """Baseline error over the best's (x times better)."""
        if self.baseline_error is None or self.best_error is None or self.best_error.mean <= 0.0:
            return None
        return self.baseline_error.mean / self.best_error.mean


def _duration(result: MethodResult) -> Estimate | None:
    times = [r.waypoints[-1].time - r.waypoints[0].time for r in result.records if r.waypoints]
    return mean_ci(times) if times else None


def best_localizations(comparisons: Mapping[str, Comparison]) -> list[LocalizationChoice]:
    """Per floor and method, the localization with the smallest mean position error (true when known).

    `comparisons` are the same runs (floors, seeds) under each localization,
    keyed by its name (or any label: a localization with other navigator
    settings, say), the first being the baseline and holding every method;
    a later one may leave a method out (``ekf-joint``, which localizes with
    its own filter whatever the localization).
    """
    if not comparisons:
        raise ValueError("give at least one comparison")
    baseline, first = next(iter(comparisons.items()))
    kind = "true" if any(r.true["mean_position_error_m"] for r in first.results.values()) else "measured"
    choices = []
    for surface in first.surfaces:
        for method in first.methods:
            errors = {
                loc: _position_error(comparison.result(surface, method), kind)
                for loc, comparison in comparisons.items()
                if method in comparison.methods
            }
            known = {loc: e.mean for loc, e in errors.items() if e is not None}
            best = min(known, key=known.__getitem__) if known else baseline
            result = comparisons[best].result(surface, method)
            choices.append(
                LocalizationChoice(
                    surface,
                    method,
                    kind,
                    baseline,
                    errors[baseline],
                    best,
                    errors[best],
                    _duration(result),
                    result.measured["motor_energy_j"],
                )
            )
    return choices


@dataclass(frozen=True, slots=True)
class DropoutSplit:
    """A method's true position errors at the waypoints where the positioning system is blind, and elsewhere.

    Attributes
    ----------
    surface : str
        The floor.
    method : Method
        The method.
    inside, outside : Estimate or None
        Mean true position error (m) at the waypoints inside the dropout
        zones, and at the others, over the runs (each run's mean).
    """

    surface: str
    method: Method
    inside: Estimate | None
    outside: Estimate | None

    @property
    def ratio(self) -> float | None:
        """Inside over outside."""
        if self.inside is None or self.outside is None or self.outside.mean <= 0.0:
            return None
        return self.inside.mean / self.outside.mean


def dropout_split(comparison: Comparison, sensors: SensorModel) -> list[DropoutSplit]:
    """Per floor and method, the true errors inside the dropout zones of `sensors` and outside them."""
    blind = {
        i for i, point in enumerate(comparison.path.waypoints) if i > 0 and not sensors.sees(point.x, point.y)
    }
    if not blind:
        raise ValueError("the sensors have no dropout zone on the path's waypoints")
    splits = []
    for surface in comparison.surfaces:
        for method in comparison.methods:
            inside, outside = [], []
            for metrics in comparison.result(surface, method).metrics:
                if metrics.true is None:
                    continue
                errors = list(enumerate(metrics.true.position_errors, start=1))
                inside.append(sum(e for i, e in errors if i in blind) / len(blind))
                outside.append(sum(e for i, e in errors if i not in blind) / (len(errors) - len(blind)))
            splits.append(
                DropoutSplit(
                    surface,
                    method,
                    mean_ci(inside) if inside else None,
                    mean_ci(outside) if outside else None,
                )
            )
    return splits


def _position_error(result: MethodResult, kind: str) -> Estimate | None:
    return (result.true if kind == "true" else result.measured)["mean_position_error_m"]
