"""Settings of the online estimators: forgetting, prior, how speeds are measured, the duration gate."""

from __future__ import annotations

from dataclasses import dataclass

from rlsdrive.settings.choices import SpeedMeasure
from rlsdrive.settings.declare import setting, validate
from rlsdrive.values import Frozen

__all__ = ["DELTA_RANGE", "LAM_RANGE", "MAX_UPDATE_DURATION", "EstimatorSettings"]

LAM_RANGE = (0.5, 1.0)
"""The forgetting factors that make sense for a kinematic RLS: below 0.5 an estimate remembers
less than two samples."""

DELTA_RANGE = (1e-6, 1e6)
"""The regularisations that make sense: P(0) = I / delta from 1e6 (no prior) to 1e-6 (a fixed prior)."""

MAX_UPDATE_DURATION = 10.0
"""s: a duration gate longer than any segment of a path would switch the estimator off."""


@dataclass(frozen=True, slots=True)
class EstimatorSettings(Frozen):
    """How the RLS estimators learn (defaults: the thesis's table 4.1)."""

    lam: float = setting(0.99, "RLS forgetting factor lambda", low=LAM_RANGE[0], high=LAM_RANGE[1])
    delta: float = setting(
        0.01, "RLS regularisation, P(0) = I / delta", low=DELTA_RANGE[0], high=DELTA_RANGE[1]
    )
    speed_measure: SpeedMeasure = setting(
        SpeedMeasure.SIGNED,
        "how the measured speed V_m is taken: the signed projection, the thesis's unsigned norm, or "
        "the arc through a turning window",
    )
    min_update_duration: float = setting(
        0.25,
        "segments shorter than this do not update the gated estimators (their measured speeds are "
        "mostly sensor noise); 0 updates after every segment, as the thesis did",
        "s",
        low=0.0,
        high=MAX_UPDATE_DURATION,
    )

    def __post_init__(self) -> None:
        validate(self)
