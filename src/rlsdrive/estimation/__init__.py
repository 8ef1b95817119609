"""Online estimation of the kinematic parameters {alpha, beta, gamma, psi}."""

from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity
from rlsdrive.estimation.rls import RecursiveLeastSquares

__all__ = ["KinematicRLS", "RecursiveLeastSquares", "SpeedMeasure", "measure_velocity"]
