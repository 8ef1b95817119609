"""UMBmark's settings, and the record of one procedure: its squares and the correction they give."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from rlsdrive import checks
from rlsdrive.calibration.formulas import UmbmarkResult, _true_params
from rlsdrive.datatypes import KinematicParams, Pose

__all__ = [
    "CORRECTIONS",
    "DIRECTIONS",
    "MAX_UMBMARK_RUNS",
    "UMBMARK_SIDES",
    "Correction",
    "SquareRun",
    "UmbmarkRecord",
    "UmbmarkSettings",
]

DIRECTIONS = ("cw", "ccw")


UMBMARK_SIDES = (0.25, 50.0)
"""m: the squares' sides that make sense (Borenstein and Feng use 4 m)."""

MAX_UMBMARK_RUNS = 100
"""Squares per direction at most."""


class Correction(StrEnum):
    """How the squares are solved: exactly (`umbmark_exact`) or with the first-order formulas."""

    EXACT = "exact"
    FIRST_ORDER = "first-order"


CORRECTIONS = tuple(Correction)


@dataclass(frozen=True, slots=True)
class UmbmarkSettings:
    """The procedure's settings (defaults: Borenstein & Feng's 4 m, 5 + 5 runs, slow).

    Attributes
    ----------
    side : float
        L, in m.
    runs : int
        Runs per direction.
    linear_speed : float
        Speed on the legs, in m/s.
    angular_speed : float
        Turning rate at the corners, in rad/s.
    correction : str
        ``"exact"`` (default): `umbmark_exact` with the measured legs;
        ``"first-order"``: Borenstein & Feng's formulas with the nominal side.
    """

    side: float = 4.0
    runs: int = 5
    linear_speed: float = 0.2
    angular_speed: float = math.pi / 4
    correction: Correction = Correction.EXACT

    def __post_init__(self) -> None:
        checks.in_range("UmbmarkSettings", "side", self.side, *UMBMARK_SIDES, "m")
        checks.positive("UmbmarkSettings", "linear_speed", self.linear_speed, "m/s")
        checks.positive("UmbmarkSettings", "angular_speed", self.angular_speed, "rad/s")
        checks.in_range("UmbmarkSettings", "runs", self.runs, 1, MAX_UMBMARK_RUNS)
        if self.correction not in CORRECTIONS:
            raise ValueError(
                f"UmbmarkSettings.correction must be one of {', '.join(CORRECTIONS)}, got {self.correction!r}"
            )
        object.__setattr__(self, "correction", Correction(self.correction))


@dataclass(frozen=True, slots=True)
class SquareRun:
    """One square: measured start and end, end-position error (m, start frame), legs (m)."""

    direction: str
    index: int
    start: Pose
    end: Pose
    error: tuple[float, float]
    legs: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class UmbmarkRecord:
    """All squares of one procedure and the correction they give.

    ``result`` is the correction of ``settings.correction``; ``first_order``
    is Borenstein & Feng's, kept for reference (the same when that is the
    setting). ``seed`` is the simulator's seed (None on a real robot).
    """

    settings: UmbmarkSettings
    params: KinematicParams
    runs: tuple[SquareRun, ...]
    result: UmbmarkResult
    first_order: UmbmarkResult
    seed: int | None = None

    def errors(self, direction: str) -> list[tuple[float, float]]:
        """End-position errors of one direction."""
        return [r.error for r in self.runs if r.direction == direction]

    @property
    def leg_length(self) -> float | None:
        """Mean measured leg length, in m (None when no run measured its legs)."""
        legs = [leg for r in self.runs for leg in r.legs]
        return sum(legs) / len(legs) if legs else None

    @property
    def scaled_params(self) -> KinematicParams:
        """`UmbmarkResult.scaled_params` of the exact solution; with the first-order formulas, their
        correction with the mean measured leg over the side as the scale."""
        if self.settings.correction is Correction.EXACT or self.leg_length is None:
            return self.result.scaled_params
        r = self.result
        return _true_params(r.e_d, r.e_b, self.leg_length / self.settings.side)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (see docs/calibration.md)."""
        r = self.result
        data: dict[str, Any] = {} if self.seed is None else {"seed": self.seed}
        return data | {
            "settings": {
                "side_m": self.settings.side,
                "runs": self.settings.runs,
                "linear_speed_m_s": self.settings.linear_speed,
                "angular_speed_rad_s": self.settings.angular_speed,
                "correction": str(self.settings.correction),
            },
            "driven_with": self.params.to_dict(),
            "errors_m": {d: [list(e) for e in self.errors(d)] for d in DIRECTIONS},
            "leg_length_m": self.leg_length,
            "leg_scale": r.leg_scale,
            "alpha_rad": r.alpha,
            "beta_rad": r.beta,
            "radius_m": None if math.isinf(r.radius) else r.radius,
            "e_d": r.e_d,
            "e_b": r.e_b,
            "c_l": r.c_l,
            "c_r": r.c_r,
            "e_max_syst_m": r.e_max_syst,
            "cg_cw_m": list(r.cg_cw),
            "cg_ccw_m": list(r.cg_ccw),
            "params": r.params.to_dict(),
            "scaled_params": self.scaled_params.to_dict(),
            "first_order": {
                "e_d": self.first_order.e_d,
                "e_b": self.first_order.e_b,
                "params": self.first_order.params.to_dict(),
            },
        }
