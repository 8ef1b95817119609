"""The thesis's kinematic estimator: two 2-parameter RLS (SPEC §6).

V        = w1 . u1,   w1 = [alpha, beta],   u1 = [r_R phi_R, r_L phi_L] / 2
thetadot = w2 . u2,   w2 = [gamma, -psi],   u2 = [r_R phi_R, r_L phi_L] / b
"""

from __future__ import annotations

from typing import Self

import numpy as np

from rlsdrive.datatypes import KinematicParams, MotionSample, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.rls import FloatArray, RecursiveLeastSquares
from rlsdrive.kinematics import rim_speeds
from rlsdrive.ports import APPLIED, NO_UPDATE, Localizer, UpdateOutcome
from rlsdrive.settings import ExperimentConfig

__all__ = ["KinematicRLS", "params_from_weights", "regressors"]


def regressors(wheels: WheelSpeeds, geometry: RobotGeometry) -> tuple[FloatArray, FloatArray]:
    """u1 = [r_R phi_R, r_L phi_L] / 2 and u2 = [r_R phi_R, r_L phi_L] / b (SPEC §6)."""
    rims = np.array(rim_speeds(wheels, geometry))
    return rims / 2.0, rims / geometry.wheel_separation


def params_from_weights(w1: FloatArray, w2: FloatArray) -> KinematicParams:
    """{alpha, beta, gamma, psi} from w1 = [alpha, beta] and w2 = [gamma, -psi]."""
    return KinematicParams(float(w1[0]), float(w1[1]), float(w2[0]), float(-w2[1]))


class KinematicRLS:
    """Online estimate of {alpha, beta, gamma, psi} from measured segment speeds.

    Parameters
    ----------
    geometry : RobotGeometry
        Nominal radii (m) and wheel separation (m) that build the regressors.
    lam : float
        Forgetting factor lambda of both estimators (thesis: 0.99).
    delta : float
        Regularisation, P(0) = I / delta (thesis: 0.01).
    initial : KinematicParams, optional
        Initial estimate (thesis: all 1).

    Attributes
    ----------
    last_outcome : UpdateOutcome
        What the last update did (applied; none before the first).
    """

    @classmethod
    def from_settings(
        cls, geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
    ) -> Self:
        """Make the estimator with the config's lambda and delta, starting at `initial`."""
        return cls(geometry, config.estimator.lam, config.estimator.delta, initial)

    def __init__(
        self,
        geometry: RobotGeometry,
        lam: float = 0.99,
        delta: float = 0.01,
        initial: KinematicParams | None = None,
    ) -> None:
        start = initial or KinematicParams.nominal()
        self._geometry = geometry
        self._linear = RecursiveLeastSquares([start.alpha, start.beta], lam, delta)
        self._angular = RecursiveLeastSquares([start.gamma, -start.psi], lam, delta)
        self.last_outcome: UpdateOutcome = NO_UPDATE

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        return params_from_weights(self._linear.w, self._angular.w)

    @property
    def covariances(self) -> tuple[FloatArray, FloatArray]:
        """P1 (alpha, beta) and P2 (gamma, -psi), copies."""
        return self._linear.P, self._angular.P

    def regressors(self, wheels: WheelSpeeds) -> tuple[FloatArray, FloatArray]:
        """u1 and u2 for commanded wheel speeds (rad/s)."""
        return regressors(wheels, self._geometry)

    def update(self, sample: MotionSample) -> KinematicParams:
        """One update of each estimator from a measured segment; returns the new estimate."""
        u1, u2 = self.regressors(sample.wheels)
        self._linear.update(u1, sample.measured.linear)
        self._angular.update(u2, sample.measured.angular)
        self.last_outcome = APPLIED
        return self.params
