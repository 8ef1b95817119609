"""Long-mission scenarios: the robust estimator stays healthy where the seed's plain RLS breaks."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

import numpy as np
import pytest

from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, MotionSample, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.kinematics import body_velocity

UPDATES = 72_000  # an hour at 20 Hz
TRUE = KinematicParams(1.03, 0.99, 0.95, 0.96)
SETTINGS = RobustSettings()
SIGMA_V = math.sqrt(2) * SETTINGS.position_noise  # over a 1 s segment
SIGMA_W = math.sqrt(2) * SETTINGS.heading_noise


def _samples(kind: str, seed: int = 0) -> Iterator[MotionSample]:
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=(UPDATES, 2)) * [SIGMA_V, SIGMA_W]
    wheels_random = rng.uniform(-8.0, 8.0, size=(UPDATES, 2))
    burst = rng.random(UPDATES) < 0.002
    for k in range(UPDATES):
        if kind == "standstill":
            wheels = WheelSpeeds(0.0, 0.0)
        elif kind == "straight":
            wheels = WheelSpeeds(6.0, 6.0)
        elif kind == "random":
            wheels = WheelSpeeds(*wheels_random[k])
        else:  # turn-and-go with bursts of wild positions (a beacon losing line of sight)
            wheels = WheelSpeeds(6.0, 6.0) if k % 2 == 0 else WheelSpeeds(5.3, -5.3)
        v = body_velocity(wheels, X80PRO, TRUE)
        linear, angular = v.linear + noise[k, 0], v.angular + noise[k, 1]
        if kind == "outliers" and (burst[k] or burst[k - 1] or burst[k - 2]):
            linear += rng.choice([-1, 1]) * rng.uniform(1.0, 5.0)
            angular += rng.choice([-1, 1]) * rng.uniform(2.0, 10.0)
        yield MotionSample(wheels, 1.0, BodyVelocity(linear, angular))


def _violations(estimator: KinematicRLS | RobustKinematicRLS, kind: str) -> list[str]:
    """Run a scenario; the first way the estimator's state went wrong, if any."""
    low, high = SETTINGS.param_min, SETTINGS.param_max
    trace_bound = 10 * 2.0 / SETTINGS.info_min  # ten times the prior's trace
    condition_bound = 1.01 * SETTINGS.info_max / SETTINGS.info_min
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the plain RLS overflows
        for k, sample in enumerate(_samples(kind)):
            estimator.update(sample)
            p = estimator.params.as_tuple()
            if not all(math.isfinite(v) and low <= v <= high for v in p):
                return [f"parameters {p} left the plausible set at update {k}"]
            if k % 500 and k != UPDATES - 1:
                continue
            for P in estimator.covariances:
                if not np.all(np.isfinite(P)):
                    return [f"P not finite at update {k}"]
                if np.max(np.abs(P - P.T)) > 1e-12 * max(1.0, np.max(np.abs(P))):
                    return [f"P not symmetric at update {k}"]
                if np.trace(P) > trace_bound or np.linalg.cond(P) > condition_bound:
                    return [f"P unbounded at update {k}: trace {np.trace(P):.3g}"]
    return []


SCENARIOS = ["standstill", "straight", "random", "outliers"]


@pytest.mark.parametrize("kind", SCENARIOS)
def test_robust_estimator_stays_healthy_for_an_hour(kind: str) -> None:
    estimator = RobustKinematicRLS(X80PRO, SETTINGS)
    assert _violations(estimator, kind) == []
    if kind == "standstill":
        assert estimator.rejections == {"linear: no excitation": UPDATES, "angular: no excitation": UPDATES}
    if kind == "outliers":
        assert estimator.rejections["linear: outlier"] > 0 and estimator.rejections["angular: outlier"] > 0
        np.testing.assert_allclose(estimator.params.as_tuple(), TRUE.as_tuple(), atol=0.01)


@pytest.mark.parametrize("kind", ["standstill", "straight", "outliers"])
def test_the_same_scenarios_break_the_seeds_plain_rls(kind: str) -> None:
    assert _violations(KinematicRLS(X80PRO), kind) != []


def _recovery(estimator: RobustKinematicRLS | KinematicRLS, seed: int = 1) -> int:
    """Updates until alpha and gamma are back within 5 % after the right radius drops 20 %."""
    rng = np.random.default_rng(seed)
    after = KinematicParams(TRUE.alpha * 0.8, TRUE.beta, TRUE.gamma * 0.8, TRUE.psi)
    for k in range(-400, 2000):
        params = TRUE if k < 0 else after
        wheels = WheelSpeeds(6.0, 6.0) if k % 2 == 0 else WheelSpeeds(5.3, -5.3)
        v = body_velocity(wheels, X80PRO, params)
        measured = BodyVelocity(v.linear + rng.normal(0, SIGMA_V), v.angular + rng.normal(0, SIGMA_W))
        estimator.update(MotionSample(wheels, 1.0, measured))
        p = estimator.params
        if k >= 0 and abs(p.alpha / after.alpha - 1) < 0.05 and abs(p.gamma / after.gamma - 1) < 0.05:
            return k + 1
    return 10**9


RECOVERY_BOUND = 40


def test_robust_estimator_recovers_from_a_change_of_floor_quickly() -> None:
    updates = [_recovery(RobustKinematicRLS(X80PRO, SETTINGS), seed) for seed in range(10)]
    assert max(updates) <= RECOVERY_BOUND, updates
    plain = [_recovery(KinematicRLS(X80PRO), seed) for seed in range(3)]
    assert min(plain) > RECOVERY_BOUND, plain


def test_rejected_samples_leave_the_state_untouched() -> None:
    estimator = RobustKinematicRLS(X80PRO, SETTINGS)
    for sample in list(_samples("random"))[:200]:
        estimator.update(sample)
    before = (estimator.params, *[P.copy() for P in estimator.covariances])
    wild = MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(9.0, 0.0))
    estimator.update(wild)
    assert estimator.rejections["linear: outlier"] == 1
    assert estimator.params.alpha == before[0].alpha and estimator.params.beta == before[0].beta
    np.testing.assert_array_equal(estimator.covariances[0], before[1])


@pytest.mark.parametrize("remedy", ["directional", "bounded", "outliers", "projection", "change_detection"])
def test_each_remedy_can_be_switched_off(remedy: str) -> None:
    from dataclasses import replace

    estimator = RobustKinematicRLS(X80PRO, replace(SETTINGS, **{remedy: False}))
    assert getattr(estimator.settings, remedy) is False
