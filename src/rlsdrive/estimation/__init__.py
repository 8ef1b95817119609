"""Online estimation of the kinematic parameters {alpha, beta, gamma, psi}."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.estimation.kinematic_rls import KinematicRLS as KinematicRLS
    from rlsdrive.estimation.measurement import SpeedMeasure as SpeedMeasure
    from rlsdrive.estimation.measurement import measure_velocity as measure_velocity
    from rlsdrive.estimation.rls import RecursiveLeastSquares as RecursiveLeastSquares

__all__, __getattr__, __dir__ = exports(__name__, __file__)
