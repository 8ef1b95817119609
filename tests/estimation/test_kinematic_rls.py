import math

import numpy as np
import pytest

from rlsdrive.datatypes import X80PRO, KinematicParams, MotionSample, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.kinematics import body_velocity

TRUE = KinematicParams(1.04, 0.95, 0.91, 0.97)


def _sample(wheels: WheelSpeeds, params: KinematicParams = TRUE) -> MotionSample:
    return MotionSample(wheels, 1.0, body_velocity(wheels, X80PRO, params))


def test_starts_at_the_seeds_initial_values() -> None:
    assert KinematicRLS(X80PRO).params == KinematicParams(1.0, 1.0, 1.0, 1.0)


def test_alternating_rotations_and_translations_identify_all_four() -> None:
    estimator = KinematicRLS(X80PRO, lam=0.99, delta=0.01)
    for _ in range(100):
        estimator.update(_sample(WheelSpeeds(6.0, 6.0)))
        estimator.update(_sample(WheelSpeeds(5.3, -5.3)))
    # What is left is the prior's weight lambda^N delta, forgotten geometrically.
    np.testing.assert_allclose(estimator.params.as_tuple(), TRUE.as_tuple(), atol=1e-4)


def test_translations_alone_inform_only_the_sums() -> None:
    estimator = KinematicRLS(X80PRO)
    for _ in range(20):
        estimator.update(_sample(WheelSpeeds(6.0, 6.0)))
    p = estimator.params
    assert p.alpha + p.beta == pytest.approx(TRUE.alpha + TRUE.beta, abs=1e-4)
    assert p.gamma - p.psi == pytest.approx(TRUE.gamma - TRUE.psi, abs=1e-4)
    # The differences keep their initial value: a straight line cannot tell them.
    assert p.alpha - p.beta == pytest.approx(0.0, abs=1e-6)


def test_regressors_follow_the_seed() -> None:
    u1, u2 = KinematicRLS(X80PRO).regressors(WheelSpeeds(2.0, 3.0))
    r, b = X80PRO.wheel_radius, X80PRO.wheel_separation
    np.testing.assert_allclose(u1, [r / 2 * 2.0, r / 2 * 3.0])
    np.testing.assert_allclose(u2, [r / b * 2.0, r / b * 3.0])


def test_rotation_sample_updates_the_yaw_parameters() -> None:
    estimator = KinematicRLS(X80PRO)
    wheels = WheelSpeeds(5.0, -5.0)
    slow = body_velocity(wheels, X80PRO, KinematicParams(1.0, 1.0, 0.9, 0.9))
    estimator.update(MotionSample(wheels, 0.5, slow))
    assert estimator.params.gamma < 1.0
    assert estimator.params.psi < 1.0
    assert math.isclose(estimator.params.gamma, estimator.params.psi, rel_tol=1e-9)
