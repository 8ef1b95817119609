"""Settings of one navigation experiment."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from rlsdrive import checks
from rlsdrive.estimation.measurement import SpeedMeasure
from rlsdrive.paths import THESIS_ANGULAR_SPEED, THESIS_LINEAR_SPEED

__all__ = ["ExperimentConfig"]


@dataclass(frozen=True, slots=True)
class ExperimentConfig:
    """Parameters of the navigator and the estimator (defaults: the seed's table 4.1).

    Attributes
    ----------
    linear_speed : float
        V_ref, in m/s.
    angular_speed : float
        |thetadot_ref|, in rad/s.
    lam : float
        RLS forgetting factor lambda.
    delta : float
        RLS regularisation, P(0) = I / delta.
    speed_measure : SpeedMeasure
        How V_m is measured: ``signed`` projection (default) or the seed's ``unsigned`` norm.
    min_update_duration : float
        Segments shorter than this (s) do not update the estimator: their
        measured speeds are dominated by sensor noise (a 2 deg compass error
        over a 20 ms re-aiming turn reads as 1.7 rad/s). 0 updates after every
        segment, as the seed did. ``rls-robust`` ignores it: it weighs every
        sample by its information instead.
    min_rotation : float
        Rotations by less than this angle (rad) are not driven.
    max_segment_duration : float
        A planned segment longer than this (s) stops the run with
        `SegmentTooLongError`: it means the estimates have diverged, so the
        inverse kinematics asks for wheel speeds far beyond the limit.
    guard_kinematics : bool
        Plan with the last plausible parameters (flagged ``fallback`` in the
        record) when the estimate leaves `PLAUSIBLE_PARAMS` or nears a singular
        inverse kinematics. False reproduces the seed, which used whatever
        the estimator gave.
    """

    linear_speed: float = THESIS_LINEAR_SPEED
    angular_speed: float = THESIS_ANGULAR_SPEED
    lam: float = 0.99
    delta: float = 0.01
    speed_measure: SpeedMeasure = SpeedMeasure.SIGNED
    min_update_duration: float = 0.25
    min_rotation: float = 0.0
    max_segment_duration: float = 30.0
    guard_kinematics: bool = True

    def __post_init__(self) -> None:
        checks.positive("ExperimentConfig", "linear_speed", self.linear_speed, "m/s")
        checks.positive("ExperimentConfig", "angular_speed", self.angular_speed, "rad/s")
        checks.positive("ExperimentConfig", "max_segment_duration", self.max_segment_duration, "s")
        checks.in_range("ExperimentConfig", "lam", self.lam, 0.0, 1.0, low_open=True)
        checks.positive("ExperimentConfig", "delta", self.delta)
        checks.non_negative("ExperimentConfig", "min_update_duration", self.min_update_duration, "s")
        checks.non_negative("ExperimentConfig", "min_rotation", self.min_rotation, "rad")
        object.__setattr__(self, "speed_measure", SpeedMeasure(self.speed_measure))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        data = asdict(self)
        data["speed_measure"] = str(self.speed_measure)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ExperimentConfig:
        """Inverse of `to_dict`."""
        return cls(**data)
