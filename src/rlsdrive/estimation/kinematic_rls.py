"""The seed's kinematic estimator: two 2-parameter RLS (SPEC §6).

V        = w1 . u1,   w1 = [alpha, beta],   u1 = [r_R phi_R, r_L phi_L] / 2
thetadot = w2 . u2,   w2 = [gamma, -psi],   u2 = [r_R phi_R, r_L phi_L] / b
"""

from __future__ import annotations

import numpy as np

from rlsdrive.datatypes import KinematicParams, MotionSample, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.rls import FloatArray, RecursiveLeastSquares

__all__ = ["KinematicRLS"]


class KinematicRLS:
    """Online estimate of {alpha, beta, gamma, psi} from measured segment speeds.

    Parameters
    ----------
    geometry : RobotGeometry
        Nominal radii (m) and wheelbase (m) that build the regressors.
    lam : float
        Forgetting factor lambda of both estimators (seed: 0.99).
    delta : float
        Regularisation, P(0) = I / delta (seed: 0.01).
    initial : KinematicParams, optional
        Initial estimate (seed: all 1).
    """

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

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        w1, w2 = self._linear.w, self._angular.w
        return KinematicParams(float(w1[0]), float(w1[1]), float(w2[0]), float(-w2[1]))

    @property
    def covariances(self) -> tuple[FloatArray, FloatArray]:
        """P1 (alpha, beta) and P2 (gamma, -psi), copies."""
        return self._linear.P, self._angular.P

    def regressors(self, wheels: WheelSpeeds) -> tuple[FloatArray, FloatArray]:
        """u1 and u2 for commanded wheel speeds (rad/s)."""
        g = self._geometry
        rims = np.array([g.wheel_radius_right * wheels.right, g.wheel_radius_left * wheels.left])
        return rims / 2.0, rims / g.wheelbase

    def update(self, sample: MotionSample) -> KinematicParams:
        """One update of each estimator from a measured segment; returns the new estimate."""
        u1, u2 = self.regressors(sample.wheels)
        self._linear.update(u1, sample.measured.linear)
        self._angular.update(u2, sample.measured.angular)
        return self.params
