"""The pose filters' noise model and bookkeeping (`PoseEKF`, `JointEKF`)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from rlsdrive import checks
from rlsdrive.values import Frozen

__all__ = ["EkfSettings"]


@dataclass(frozen=True, slots=True)
class EkfSettings(Frozen):
    """Noise model and bookkeeping of the pose filter (defaults: the thesis's Marvelmind and HMC5883L).

    Attributes
    ----------
    position_sigma : float
        Standard deviation of one position coordinate, in m: the thesis
        system's 1 cm smooth error and 3 mm jitter together, sqrt(1^2 + 0.3^2) cm.
    heading_sigma : float
        Standard deviation of one compass heading around theta + b, in rad:
        its 0.3 deg noise and the RMS of its 1 deg deviation curve, 0.71 deg, together.
    position_latency : float
        Age of a position when it is read, in s (Marvelmind: 0.1 s).
    wheel_noise : float
        k of Q_u: the standard deviation of an encoder increment's ground
        effect, relative to the increment (slip not explained by the
        parameters). 5 %: with 2 % the filter is over-confident along the
        path on the simulator (NEES of x twice its expectation).
    initial_position_sigma, initial_heading_sigma, compass_bias_sigma : float
        Prior standard deviations of the first pose (m, rad) and of the compass bias (rad).
    params_sigma : float
        Prior standard deviation of each kinematic parameter (`JointEKF`).
    params_walk : float
        Random walk of each parameter, standard deviation per square-root
        metre driven (`JointEKF`: floors change along the path).
    gate : float
        Probability inside the Mahalanobis gate (E7); readings beyond are outliers.
    max_rejections : int
        Positions in a row outside the gate after which the position restarts from the readings.
    history : float
        Seconds of states kept for the delayed positions (> `position_latency`).
    """

    position_sigma: float = 0.0104
    heading_sigma: float = math.radians(0.77)
    position_latency: float = 0.1
    wheel_noise: float = 0.05
    initial_position_sigma: float = 0.05
    initial_heading_sigma: float = math.radians(3.0)
    compass_bias_sigma: float = math.radians(2.0)
    params_sigma: float = 0.1
    params_walk: float = 0.01
    gate: float = 0.999
    max_rejections: int = 16
    history: float = 0.5

    def __post_init__(self) -> None:
        for name, unit in (
            ("position_sigma", "m"),
            ("heading_sigma", "rad"),
            ("initial_position_sigma", "m"),
            ("initial_heading_sigma", "rad"),
            ("compass_bias_sigma", "rad"),
            ("params_sigma", ""),
            ("history", "s"),
        ):
            checks.positive("EkfSettings", name, getattr(self, name), unit)
        checks.non_negative("EkfSettings", "position_latency", self.position_latency, "s")
        checks.non_negative("EkfSettings", "wheel_noise", self.wheel_noise)
        checks.non_negative("EkfSettings", "params_walk", self.params_walk)
        checks.in_range("EkfSettings", "gate", self.gate, 0.5, 1.0, high_open=True)
        checks.positive("EkfSettings", "max_rejections", self.max_rejections)
        if self.history <= self.position_latency:
            raise ValueError(
                f"EkfSettings.history must exceed position_latency ({self.position_latency} s), "
                f"got {self.history} s"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EkfSettings:
        """Inverse of `to_dict`."""
        return cls(**data)
