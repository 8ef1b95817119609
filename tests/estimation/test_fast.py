"""The closed-form 2x2 step against the general RLS and the inverse kinematics it replaces."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, MotionSample, WheelSpeeds
from rlsdrive.estimation.fast import FastKinematicStep, rls2_update
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.rls import RecursiveLeastSquares
from rlsdrive.kinematics import SingularKinematicsError, wheel_speeds


@settings(max_examples=50)
@given(st.floats(0.5, 1.0), st.floats(1e-4, 10.0), st.integers(0, 2**32 - 1))
def test_rls2_update_equals_the_general_rls(lam: float, delta: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    general = RecursiveLeastSquares([1.0, -1.0], lam, delta)
    w0, w1, p00, p01, p11 = 1.0, -1.0, 1.0 / delta, 0.0, 1.0 / delta
    for _ in range(300):
        u = rng.normal(0.0, 0.3, 2)
        y = float(u @ [1.05, -0.93] + rng.normal(0.0, 0.01))
        general.update(u, y)
        w0, w1, p00, p01, p11 = rls2_update(w0, w1, p00, p01, p11, lam, float(u[0]), float(u[1]), y)
    scale = max(1.0, float(np.abs(general.P).max()))
    assert (w0, w1) == pytest.approx(tuple(general.w), abs=1e-12)
    assert (p00, p01, p11) == pytest.approx(
        (general.P[0, 0], general.P[0, 1], general.P[1, 1]), abs=1e-12 * scale
    )


@pytest.mark.parametrize("compiled", [False, True])
def test_the_step_equals_the_seeds_estimator_and_the_inverse_kinematics(compiled: bool) -> None:
    """Interpreted and compiled (numba, from the same source): the general RLS and eq. 3.27-3.28."""
    rng = np.random.default_rng(7)
    thesis_rls = KinematicRLS(X80PRO, 0.99, 0.01)
    fast = FastKinematicStep(X80PRO, 0.99, 0.01, compiled=compiled)
    truth = KinematicParams(1.03, 0.98, 0.95, 0.97)
    for _ in range(500):
        wheels = WheelSpeeds(*rng.uniform(-8.0, 8.0, 2))
        right, left = X80PRO.wheel_radius_right * wheels.right, X80PRO.wheel_radius_left * wheels.left
        measured = BodyVelocity(
            0.5 * (truth.alpha * right + truth.beta * left) + rng.normal(0.0, 0.005),
            (truth.gamma * right - truth.psi * left) / X80PRO.wheel_separation + rng.normal(0.0, 0.02),
        )
        wanted = BodyVelocity(*rng.uniform(-0.5, 0.5, 2))
        expected = wheel_speeds(wanted, X80PRO, thesis_rls.update(MotionSample(wheels, 1.0, measured)))
        got = fast.step(wheels, measured, wanted)
        assert (got.right, got.left) == pytest.approx((expected.right, expected.left), abs=1e-12)
    assert fast.params.as_tuple() == pytest.approx(thesis_rls.params.as_tuple(), abs=1e-12)
    assert fast.params.as_tuple() == pytest.approx(truth.as_tuple(), abs=0.01)  # and it found the truth


@pytest.mark.parametrize("compiled", [False, True])
def test_a_singular_estimate_is_refused_as_the_inverse_kinematics_refuses_it(compiled: bool) -> None:
    fast = FastKinematicStep(X80PRO, initial=KinematicParams(1.0, 1.0, 1.0, -1.0), compiled=compiled)
    with pytest.raises(SingularKinematicsError, match="singular"):
        fast.step(WheelSpeeds(0.0, 0.0), BodyVelocity(0.0, 0.0), BodyVelocity(0.3, 0.0))


def test_a_broken_step_fails_the_comparison() -> None:
    """Negative control: the same comparison finds a step whose forgetting factor is off by 1e-9."""
    rng = np.random.default_rng(7)
    thesis_rls = KinematicRLS(X80PRO, 0.99, 0.01)
    broken = FastKinematicStep(X80PRO, 0.99 + 1e-9, 0.01, compiled=True)
    for _ in range(500):
        wheels = WheelSpeeds(*rng.uniform(-8.0, 8.0, 2))
        measured = BodyVelocity(*rng.normal(0.0, 0.3, 2))
        thesis_rls.update(MotionSample(wheels, 1.0, measured))
        broken.step(wheels, measured, BodyVelocity(0.3, 0.1))
    assert broken.params.as_tuple() != pytest.approx(thesis_rls.params.as_tuple(), abs=1e-12)


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match="lam"):
        FastKinematicStep(X80PRO, 1.5, 0.01)
    with pytest.raises(ValueError, match="delta"):
        FastKinematicStep(X80PRO, 0.99, 0.0)
    with pytest.raises(ValueError, match="lam"):
        FastKinematicStep(X80PRO, 1.5, 0.01, compiled=True)
