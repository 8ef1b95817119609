"""Long-mission scenarios: the robust estimator stays healthy where the seed's plain RLS breaks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rlsdrive.datatypes import X80PRO, BodyVelocity, MotionSample, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.studies.scenarios import (
    SCENARIOS,
    TRUE_PARAMS,
    health_violations,
    recovery_updates,
    scenario_samples,
)

UPDATES = 72_000  # an hour at 20 Hz
SETTINGS = RobustSettings()
RECOVERY_BOUND = 40  # updates (20 rotations and 20 translations)


@pytest.mark.parametrize("kind", SCENARIOS)
def test_robust_estimator_stays_healthy_for_an_hour(kind: str) -> None:
    estimator = RobustKinematicRLS(X80PRO, SETTINGS)
    assert health_violations(estimator, kind, UPDATES) == []
    if kind == "standstill":
        assert estimator.rejections == {"linear: no excitation": UPDATES, "angular: no excitation": UPDATES}
    if kind == "outliers":
        assert estimator.rejections["linear: outlier"] > 0 and estimator.rejections["angular: outlier"] > 0
        np.testing.assert_allclose(estimator.params.as_tuple(), TRUE_PARAMS.as_tuple(), atol=0.01)


@pytest.mark.parametrize("kind", ["standstill", "straight", "outliers"])
def test_the_same_scenarios_break_the_seeds_plain_rls(kind: str) -> None:
    assert health_violations(KinematicRLS(X80PRO), kind, UPDATES) != []


def test_robust_estimator_recovers_from_a_change_of_floor_quickly() -> None:
    updates = [recovery_updates(RobustKinematicRLS(X80PRO, SETTINGS), seed) for seed in range(10)]
    assert max(updates) <= RECOVERY_BOUND, updates
    plain = [recovery_updates(KinematicRLS(X80PRO), seed) for seed in range(3)]
    assert min(plain) > RECOVERY_BOUND, plain


def test_rejected_samples_leave_the_state_untouched() -> None:
    estimator = RobustKinematicRLS(X80PRO, SETTINGS)
    for sample in scenario_samples("random", 200):
        estimator.update(sample)
    params, covariance = estimator.params, estimator.covariances[0].copy()
    estimator.update(MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(9.0, 0.0)))
    assert estimator.rejections["linear: outlier"] == 1
    assert (estimator.params.alpha, estimator.params.beta) == (params.alpha, params.beta)
    np.testing.assert_array_equal(estimator.covariances[0], covariance)


def test_short_segments_weigh_little() -> None:
    # A 10 ms turn that read as garbage barely moves the estimate; a 0.5 s one does.
    short, long = RobustKinematicRLS(X80PRO, SETTINGS), RobustKinematicRLS(X80PRO, SETTINGS)
    wrong = BodyVelocity(0.0, 1.0)  # a third of the true rate
    short.update(MotionSample(WheelSpeeds(5.3, -5.3), 0.01, wrong))
    long.update(MotionSample(WheelSpeeds(5.3, -5.3), 0.5, wrong))
    assert abs(short.params.gamma - 1.0) < 0.01 < abs(long.params.gamma - 1.0)


def test_without_directional_forgetting_straight_driving_winds_up() -> None:
    off = RobustKinematicRLS(X80PRO, replace(SETTINGS, directional=False, bounded=False))
    assert health_violations(off, "straight", UPDATES) != []


def test_without_the_innovation_test_outliers_throw_the_estimate() -> None:
    off = RobustKinematicRLS(X80PRO, replace(SETTINGS, outliers=False, projection=False))
    assert health_violations(off, "outliers", UPDATES) != []


def test_without_change_detection_recovery_is_slow() -> None:
    off = RobustKinematicRLS(X80PRO, replace(SETTINGS, change_detection=False))
    assert recovery_updates(off, 1) > RECOVERY_BOUND


def test_projection_keeps_the_estimate_plausible() -> None:
    on = RobustKinematicRLS(X80PRO, replace(SETTINGS, change_detection=False, outliers=False))
    off = RobustKinematicRLS(
        X80PRO, replace(SETTINGS, change_detection=False, outliers=False, projection=False)
    )
    for estimator in (on, off):
        for _ in range(50):  # a right wheel that does a third of what it should
            estimator.update(MotionSample(WheelSpeeds(6.0, 0.0), 1.0, BodyVelocity(0.0825 * 6.0 / 6, 0.0)))
    assert on.params.alpha >= SETTINGS.param_min
    assert off.params.alpha < SETTINGS.param_min
