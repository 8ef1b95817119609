"""The seed's estimator step in closed form: two 2x2 RLS updates and the inverse kinematics, in floats.

`RecursiveLeastSquares` is general (n parameters, numpy); the seed's
estimator is two of size 2, where numpy's call overhead is most of the
cost. Written out for n = 2 with the same equations (eq. numbers of
`rlsdrive.estimation.rls`), with P symmetric (three numbers)::

    P u     = (p00 u0 + p01 u1,  p01 u0 + p11 u1)
    G       = P u / (lam + u . P u)                        gain
    xi      = y - w . u                                    a priori error
    w      += G xi
    P       = (P - G (P u)^T) / lam, symmetrised           (as the general one)

`FastKinematicStep.step` folds in one segment (both estimators) and returns
the wheel speeds for the next wanted body velocity through eq. 3.27-3.28
(`kinematics.inverse`, the one place they are written).
It equals `KinematicRLS` + `kinematics.wheel_speeds` to 1e-12
(`tests/estimation/test_fast.py`); `benchmarks/bench_estimator.py` times it
beside them and padasip's `FilterRLS`.
"""

from __future__ import annotations

from rlsdrive.datatypes import BodyVelocity, KinematicParams, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.rls import check_settings
from rlsdrive.kinematics import inverse

__all__ = ["FastKinematicStep", "Rls2"]


class Rls2:
    """Exponentially-weighted RLS for y = w0 u0 + w1 u1, in plain floats (the equations above)."""

    __slots__ = ("lam", "p00", "p01", "p11", "w0", "w1")

    def __init__(self, w0: float, w1: float, lam: float, delta: float) -> None:
        check_settings(lam, delta)
        self.w0, self.w1, self.lam = float(w0), float(w1), float(lam)
        self.p00, self.p01, self.p11 = 1.0 / delta, 0.0, 1.0 / delta

    def update(self, u0: float, u1: float, y: float) -> None:
        """Fold in one observation y = w . u."""
        p00, p01, p11, lam = self.p00, self.p01, self.p11, self.lam
        pu0 = p00 * u0 + p01 * u1
        pu1 = p01 * u0 + p11 * u1
        denominator = lam + (u0 * pu0 + u1 * pu1)
        g0, g1 = pu0 / denominator, pu1 / denominator
        xi = y - (self.w0 * u0 + self.w1 * u1)
        self.w0 += g0 * xi
        self.w1 += g1 * xi
        self.p00 = (p00 - g0 * pu0) / lam
        self.p01 = 0.5 * ((p01 - g0 * pu1) / lam + (p01 - g1 * pu0) / lam)
        self.p11 = (p11 - g1 * pu1) / lam


class FastKinematicStep:
    """The seed's estimator (`KinematicRLS`) and the inverse kinematics, one call per segment.

    Parameters
    ----------
    geometry : RobotGeometry
        Nominal radii and wheelbase (m).
    lam, delta : float
        The two estimators' forgetting factor and regularisation.
    initial : KinematicParams, optional
        Initial estimate (all 1 by default).
    """

    __slots__ = ("_angular", "_b", "_linear", "_r_left", "_r_right")

    def __init__(
        self,
        geometry: RobotGeometry,
        lam: float = 0.99,
        delta: float = 0.01,
        initial: KinematicParams | None = None,
    ) -> None:
        start = initial or KinematicParams.nominal()
        self._r_right, self._r_left, self._b = (
            geometry.wheel_radius_right,
            geometry.wheel_radius_left,
            geometry.wheelbase,
        )
        self._linear = Rls2(start.alpha, start.beta, lam, delta)
        self._angular = Rls2(start.gamma, -start.psi, lam, delta)

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        return KinematicParams(self._linear.w0, self._linear.w1, self._angular.w0, -self._angular.w1)

    def step(self, wheels: WheelSpeeds, measured: BodyVelocity, wanted: BodyVelocity) -> WheelSpeeds:
        """Update both estimators from a segment driven at `wheels` that measured `measured`; return the
        wheel speeds (rad/s) for `wanted` with the new estimate (unsaturated)."""
        rim_r, rim_l = self._r_right * wheels.right, self._r_left * wheels.left
        b = self._b
        # u1 = [r_R phi_R, r_L phi_L] / 2, u2 = [r_R phi_R, r_L phi_L] / b (SPEC §6)
        self._linear.update(rim_r / 2.0, rim_l / 2.0, measured.linear)
        self._angular.update(rim_r / b, rim_l / b, measured.angular)
        linear, angular = self._linear, self._angular
        right, left = inverse(
            wanted.linear,
            wanted.angular,
            linear.w0,
            linear.w1,
            angular.w0,
            -angular.w1,
            self._r_right,
            self._r_left,
            b,
        )
        return WheelSpeeds(right, left)
