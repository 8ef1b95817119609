"""RLS on pose increments: the appended paper's variant (Kachour et al., VPPC 2017; SPEC §13).

After Antonelli et al.'s least-squares odometry calibration, the pose
increments of a segment of duration dt driven at wheel speeds phi_R, phi_L
are linear in the parameters (the paper's eqs. 9-11, midpoint heading)::

    dx     = dt (C1 . [phi_R, phi_L]) cos(theta_mid)
    dy     = dt (C1 . [phi_R, phi_L]) sin(theta_mid)
    dtheta = dt (C2 . [phi_R, phi_L])
    theta_mid = theta_(k-1) + dtheta / 2 (the measured increment)

with C1 = [r_R/2, r_L/2] and C2 = [r_R/b, -r_L/b]. In the improved model's
terms (SPEC §3) C1 = (r/2) [alpha, beta] and C2 = (r/b) [gamma, -psi], so the
estimator works on w1 = [alpha, beta] with the regressors
Phi_x = dt (r/2) [phi_R cos, phi_L cos] (likewise Phi_y with sin) and on
w2 = [gamma, -psi] with Phi_theta = dt (r/b) [phi_R, phi_L]: one RLS for w1
fed with the x and the y increment, one for w2 with the heading increment.
The wheel speeds then come from the estimate by the model's inverse
kinematics (`rlsdrive.kinematics.wheel_speeds`), as for the speed-based RLS.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from rlsdrive.angles import wrap_angle
from rlsdrive.datatypes import KinematicParams, MotionSample, Pose, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS, params_from_weights
from rlsdrive.estimation.rls import FloatArray
from rlsdrive.kinematics import rim_speeds
from rlsdrive.ports import APPLIED

__all__ = ["IncrementRLS", "batch_increment_fit", "c1_c2", "increment_regressors"]


def c1_c2(geometry: RobotGeometry, params: KinematicParams) -> tuple[FloatArray, FloatArray]:
    """Return the paper's C1 = (1/2)[alpha r_R, beta r_L] (m) and C2 = (1/b)[gamma r_R, -psi r_L] (m/m)."""
    radii = np.array([geometry.wheel_radius_right, geometry.wheel_radius_left])
    return np.array([params.alpha, params.beta]) * radii / 2.0, (
        np.array([params.gamma, -params.psi]) * radii / geometry.wheel_separation
    )


def increment_regressors(
    wheels: WheelSpeeds, duration: float, before: Pose, after: Pose, geometry: RobotGeometry
) -> tuple[FloatArray, FloatArray, FloatArray, tuple[float, float, float]]:
    """Phi_x, Phi_y, Phi_theta and the increments (dx, dy, dtheta) of one segment."""
    dtheta = wrap_angle(after.theta - before.theta)
    mid = before.theta + 0.5 * dtheta
    rims = duration * np.array(rim_speeds(wheels, geometry))
    linear = rims / 2.0
    phi_x, phi_y = linear * np.cos(mid), linear * np.sin(mid)
    phi_theta = rims / geometry.wheel_separation
    return phi_x, phi_y, phi_theta, (after.x - before.x, after.y - before.y, dtheta)


def _increments(
    sample: MotionSample, geometry: RobotGeometry
) -> tuple[FloatArray, FloatArray, FloatArray, tuple[float, float, float]]:
    if sample.before is None or sample.after is None:
        raise ValueError(
            "the increment estimator needs the segment's measured poses (MotionSample.before/after)"
        )
    return increment_regressors(sample.wheels, sample.duration, sample.before, sample.after, geometry)


class IncrementRLS(KinematicRLS):
    """Online estimate of {alpha, beta, gamma, psi} from measured pose increments.

    The two estimators, the parameters and their covariances are those of
    `KinematicRLS`; only what they are fed differs.

    Parameters
    ----------
    geometry : RobotGeometry
        Nominal radii (m) and wheel separation (m) that scale the regressors.
    lam : float
        Forgetting factor of both estimators; the thesis's 0.99 by default, as
        `KinematicRLS` and the runner (the paper: 1, which
        `rlsdrive.studies.paper` passes).
    delta : float
        Regularisation, P(0) = I / delta; the thesis's 0.01 by default (the paper: 1).
    initial : KinematicParams, optional
        Initial estimate (all 1: the nominal C1, C2 of the paper's table I).
    """

    def __init__(
        self,
        geometry: RobotGeometry,
        lam: float = 0.99,
        delta: float = 0.01,
        initial: KinematicParams | None = None,
    ) -> None:
        super().__init__(geometry, lam, delta, initial)

    @property
    def c1_c2(self) -> tuple[FloatArray, FloatArray]:
        """The paper's C1 = [r_R/2, r_L/2] and C2 = [r_R/b, -r_L/b], in m and 1/s per rad/s."""
        return c1_c2(self._geometry, self.params)

    def update(self, sample: MotionSample) -> KinematicParams:
        """Fold in one segment's increments (x and y into w1, heading into w2)."""
        phi_x, phi_y, phi_theta, (dx, dy, dtheta) = _increments(sample, self._geometry)
        self._linear.update(phi_x, dx)
        self._linear.update(phi_y, dy)
        self._angular.update(phi_theta, dtheta)
        self.last_outcome = APPLIED
        return self.params


def batch_increment_fit(samples: Iterable[MotionSample], geometry: RobotGeometry) -> KinematicParams:
    """Solve the same equations by batch least squares (Antonelli et al.), without a prior."""
    rows_linear, targets_linear, rows_angular, targets_angular = [], [], [], []
    for sample in samples:
        phi_x, phi_y, phi_theta, (dx, dy, dtheta) = _increments(sample, geometry)
        rows_linear += [phi_x, phi_y]
        targets_linear += [dx, dy]
        rows_angular.append(phi_theta)
        targets_angular.append(dtheta)
    if len(rows_angular) < 2:
        raise ValueError(f"the batch fit needs at least 2 segments, got {len(rows_angular)}")
    w1 = np.linalg.lstsq(np.array(rows_linear), np.array(targets_linear), rcond=None)[0]
    w2 = np.linalg.lstsq(np.array(rows_angular), np.array(targets_angular), rcond=None)[0]
    return params_from_weights(w1, w2)
