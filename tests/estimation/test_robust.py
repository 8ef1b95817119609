"""The robust estimator against the truth: long simulated missions, noise it does not assume, multipath."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from rlsdrive.datatypes import X80PRO, BodyVelocity, MotionSample, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.sim.surface_presets import get_surface
from rlsdrive.studies.scenarios import (
    Mission,
    health_violations,
    recovery_updates,
    scenario_samples,
    simulated_mission,
)
from tests.kinematic_robot import FrozenEstimator

UPDATES = 72_000  # an hour at 20 Hz
SETTINGS = RobustSettings()
RECOVERY_BOUND = 40  # updates (20 rotations and 20 translations)


TOLERANCE = 0.015  # largest |estimate - truth| of alpha..psi accepted at the end of a mission


@pytest.fixture(scope="module")
def missions() -> dict[tuple[str, float, float], Mission]:
    """Half an hour of turn-and-go each on the simulator, measured with noise the estimator
    does not assume (x0.3, x1, x3 the sensors' own) and with 5 % multipath jumps of 0.3-1 m."""
    cases = [("cement", 0.3, 0.0), ("cement", 1.0, 0.0), ("cement", 3.0, 0.0), ("cement", 1.0, 0.05)]
    cases += [("plywood", 1.0, 0.05)]
    return {c: simulated_mission(get_surface(c[0]), 1, 300, c[1], c[2]) for c in cases}


@pytest.mark.parametrize(
    "case",
    [
        ("cement", 0.3, 0.0),
        ("cement", 1.0, 0.0),
        ("cement", 3.0, 0.0),
        ("cement", 1.0, 0.05),
        ("plywood", 1.0, 0.05),
    ],
)
def test_robust_estimator_ends_a_long_mission_at_the_true_parameters(
    missions: dict[tuple[str, float, float], Mission], case: tuple[str, float, float]
) -> None:
    mission = missions[case]
    assert len(mission.samples) > 500 and (mission.jumps > 10) == (case[2] > 0)
    assert mission.final_error(RobustKinematicRLS(X80PRO, SETTINGS)) < TOLERANCE
    # Negative control: the nominal model is farther than the tolerance from the truth.
    assert mission.final_error(FrozenEstimator()) > 3 * TOLERANCE


@pytest.mark.parametrize("floor", ["cement", "plywood"])
def test_multipath_jumps_throw_the_seeds_plain_rls_but_not_the_robust_one(
    missions: dict[tuple[str, float, float], Mission], floor: str
) -> None:
    mission = missions[(floor, 1.0, 0.05)]
    robust = mission.final_error(RobustKinematicRLS(X80PRO, SETTINGS))
    plain = mission.final_error(KinematicRLS(X80PRO), gate=0.25)
    assert plain > TOLERANCE > robust
    # Without the jumps the plain RLS is as good: it is the jumps that throw it.
    if floor == "cement":
        assert missions[("cement", 1.0, 0.0)].final_error(KinematicRLS(X80PRO), gate=0.25) < TOLERANCE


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
