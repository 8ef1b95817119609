"""The increment-based RLS of the appended paper (SPEC §13)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlsdrive import Method, run_experiment
from rlsdrive.datatypes import (
    X80PRO,
    BodyVelocity,
    KinematicParams,
    MotionSample,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.estimation.increments import IncrementRLS, batch_increment_fit, increment_regressors
from rlsdrive.paths import thesis_path
from rlsdrive.run.options import Parts, RobotSetup
from tests.kinematic_robot import FrozenEstimator, KinematicRobot

GEOMETRY = RobotGeometry(0.0825, 0.0825, 0.287, 20.0, 3.5)


def _paper_step(pose: Pose, wheels: WheelSpeeds, dt: float, r_right: float, r_left: float, b: float) -> Pose:
    """The paper's eqs. 9-11: the increments of a step, midpoint heading."""
    dtheta = dt * (r_right * wheels.right - r_left * wheels.left) / b
    v = (r_right * wheels.right + r_left * wheels.left) / 2.0
    mid = pose.theta + dtheta / 2.0
    return Pose(pose.x + dt * v * math.cos(mid), pose.y + dt * v * math.sin(mid), pose.theta + dtheta)


def _samples(count: int, noise: float = 0.0, seed: int = 0) -> list[MotionSample]:
    rng = np.random.default_rng(seed)
    pose, out = Pose(0.0, 0.0, 0.0), []
    for _ in range(count):
        wheels = WheelSpeeds(*rng.uniform(-4.0, 4.0, 2))
        dt = float(rng.uniform(0.2, 0.8))  # |dtheta| < pi: no wrap
        after = _paper_step(pose, wheels, dt, 0.0850, 0.0810, 0.301)
        after = Pose(*(np.array([after.x, after.y, after.theta]) + rng.normal(0.0, noise, 3)))
        out.append(MotionSample(wheels, dt, BodyVelocity(0.0, 0.0), pose, after))
        pose = after
    return out


def test_noise_free_increments_give_the_radii_and_wheel_separation_exactly() -> None:
    estimator = IncrementRLS(GEOMETRY, lam=1.0, delta=1e-9)
    for sample in _samples(12):
        estimator.update(sample)
    c1, c2 = estimator.c1_c2
    assert c1 == pytest.approx([0.0850 / 2, 0.0810 / 2], abs=1e-9)
    assert c2 == pytest.approx([0.0850 / 0.301, -0.0810 / 0.301], abs=1e-8)
    p = estimator.params
    assert (p.alpha, p.beta) == pytest.approx((0.0850 / 0.0825, 0.0810 / 0.0825), abs=1e-8)
    assert (p.gamma, p.psi) == pytest.approx(
        (0.0850 / 0.0825 * 0.287 / 0.301, 0.0810 / 0.0825 * 0.287 / 0.301)
    )


def test_with_lambda_one_it_is_the_batch_least_squares_solution() -> None:
    samples = _samples(40, noise=0.01, seed=3)
    estimator = IncrementRLS(GEOMETRY, lam=1.0, delta=1e-10)
    for sample in samples:
        estimator.update(sample)
    batch = batch_increment_fit(samples, GEOMETRY)
    assert estimator.params.as_tuple() == pytest.approx(batch.as_tuple(), abs=1e-7)
    # ... and a forgetting estimator is not (it weighs the last samples more).
    forgetting = IncrementRLS(GEOMETRY, lam=0.8, delta=1e-10)
    for sample in samples:
        forgetting.update(sample)
    assert forgetting.params.as_tuple() != pytest.approx(batch.as_tuple(), abs=1e-4)


def test_the_regressors_use_the_midpoint_heading() -> None:
    before, after = Pose(0.0, 0.0, 0.2), Pose(1.0, 0.5, 0.6)
    phi_x, phi_y, phi_theta, increments = increment_regressors(
        WheelSpeeds(2.0, 1.0), 0.5, before, after, GEOMETRY
    )
    assert phi_x == pytest.approx(0.5 * 0.0825 / 2 * np.array([2.0, 1.0]) * math.cos(0.4))
    assert phi_y == pytest.approx(0.5 * 0.0825 / 2 * np.array([2.0, 1.0]) * math.sin(0.4))
    assert phi_theta == pytest.approx(0.5 * 0.0825 / 0.287 * np.array([2.0, 1.0]))
    assert increments == pytest.approx((1.0, 0.5, 0.4))


def test_it_needs_the_poses() -> None:
    with pytest.raises(ValueError, match="needs the segment's measured poses"):
        IncrementRLS(GEOMETRY).update(MotionSample(WheelSpeeds(1.0, 1.0), 1.0, BodyVelocity(0.1, 0.0)))
    with pytest.raises(ValueError, match="at least 2 segments"):
        batch_increment_fit([], GEOMETRY)


def test_as_a_navigation_method_it_learns_the_robot() -> None:
    truth = KinematicParams(1.04, 1.01, 0.97, 0.95)
    robot = KinematicRobot(params=truth, position_noise=0.002, heading_noise=0.002)
    record = run_experiment(
        "rls-increments", robot, robot, thesis_path(), robot=RobotSetup(geometry=X80PRO, clock=robot)
    )
    assert record.header.method == Method.RLS_INCREMENTS
    # The same duration gate as rls: the short re-aiming turns do not update it.
    updated = [s for s in record.segments if s.estimate is not None]
    assert updated and all(s.command.duration >= 0.25 for s in updated)
    assert record.estimates[-1][1].as_tuple() == pytest.approx(truth.as_tuple(), abs=0.02)
    # Negative control: an estimator that does not learn is not within 0.02 of the truth.
    robot = KinematicRobot(params=truth, position_noise=0.002, heading_noise=0.002)
    frozen = run_experiment(
        "rls-increments",
        robot,
        robot,
        thesis_path(),
        robot=RobotSetup(clock=robot),
        parts=Parts(estimator=FrozenEstimator()),
    )
    assert frozen.estimates[-1][1].as_tuple() != pytest.approx(truth.as_tuple(), abs=0.02)
