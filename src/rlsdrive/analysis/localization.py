"""Each method's best localization, beside the first one compared (the seed's ``raw``).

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
from rlsdrive.localization import Localization
from rlsdrive.run.methods import Method
from rlsdrive.sim.models import SensorModel

__all__ = ["LocalizationChoice", "best_localizations", "sensor_floor"]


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
    baseline : Localization
        The first localization of the comparison (the seed's ``raw``).
    baseline_error : Estimate or None
        Mean position error with it, in m, and its 95 % interval (None: no completed run).
    best : Localization
        The localization with the smallest mean position error.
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
    baseline: Localization
    baseline_error: Estimate | None
    best: Localization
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


def best_localizations(comparisons: Mapping[Localization, Comparison]) -> list[LocalizationChoice]:
    """Per floor and method, the localization with the smallest mean position error (true when known)."""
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


def _position_error(result: MethodResult, kind: str) -> Estimate | None:
    return (result.true if kind == "true" else result.measured)["mean_position_error_m"]
