"""How a run is localized: by name, by object, the method's own filter; and what the filters need."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from rlsdrive import run_experiment
from rlsdrive.datatypes import KinematicParams, Pose
from rlsdrive.localization import EkfSettings, JointEKF, NoEncodersError, PoseEKF, RestAverage
from rlsdrive.paths import SegmentKind
from rlsdrive.ports import OutcomeKind, UpdateOutcome
from rlsdrive.run.methods import Method
from rlsdrive.run.options import Parts, RobotSetup
from rlsdrive.run.simulate import sensor_noise, simulate
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim import SimulatedRobot
from rlsdrive.sim.sensor_models import SENSOR_MODELS, SENSORS
from tests.kinematic_robot import KinematicRobot


class _Counting:
    """A localizer of a user's own: counts its calls, returns the sensor's reading."""

    follows_motion = False

    def __init__(self, robot: KinematicRobot) -> None:
        self.robot, self.calls = robot, 0

    def locate(self) -> Pose:
        self.calls += 1
        return self.robot.read_pose()

    def track(self) -> Pose:
        return self.robot.read_pose()


def test_a_localizer_is_taken_by_name_or_as_an_object() -> None:
    robot = KinematicRobot()
    own = _Counting(robot)
    record = run_experiment(
        "feedback", robot, robot, robot=RobotSetup(clock=robot), parts=Parts(localizer=own)
    )
    assert own.calls == len(record.segments) + 1  # one locate at the start and after every segment
    # By name, the rest window runs on the run's clock.
    timed = KinematicRobot()
    run_experiment(
        "feedback", timed, timed, robot=RobotSetup(clock=timed), parts=Parts(localizer="rest-average")
    )
    untimed = KinematicRobot()
    run_experiment("feedback", untimed, untimed, robot=RobotSetup(clock=untimed))
    stops = len(record.segments) + 1
    assert timed.time - untimed.time == pytest.approx(
        stops * ExperimentConfig().localizer.rest_window, abs=0.1 * stops
    )
    with pytest.raises(ValueError, match="'kalman' is not a valid Localization"):
        run_experiment(
            "feedback", robot, robot, robot=RobotSetup(clock=robot), parts=Parts(localizer="kalman")
        )


def test_the_filters_need_encoders_and_say_so() -> None:
    robot = KinematicRobot()  # no read_encoders
    with pytest.raises(NoEncodersError, match=r"the ekf localization needs wheel encoders.*WheelOdometry"):
        run_experiment("feedback", robot, robot, robot=RobotSetup(clock=robot), parts=Parts(localizer="ekf"))
    with pytest.raises(NoEncodersError, match="ekf-joint needs wheel encoders"):
        run_experiment("ekf-joint", robot, robot, robot=RobotSetup(clock=robot))


def test_ekf_joint_localizes_with_its_own_filter_and_estimates_with_it() -> None:
    record, _ = simulate("ekf-joint", "cement", 1)
    assert {s.update for s in record.segments} == {UpdateOutcome(OutcomeKind.JOINT)}
    final = record.estimates[-1][1]
    assert final != KinematicParams.nominal()
    robot = SimulatedRobot("cement", 1)
    with pytest.raises(ValueError, match="ekf-joint localizes with its own filter"):
        run_experiment(
            "ekf-joint",
            robot,
            robot,
            robot=RobotSetup(clock=robot, sensor_timeout=None),
            parts=Parts(localizer="raw"),
        )


def test_the_filter_follows_every_leg_and_its_odometry_runs_on_the_current_estimate() -> None:
    seen: list[KinematicParams] = []
    original = PoseEKF._odometry_params

    def spy(self: PoseEKF) -> KinematicParams:
        params = original(self)
        seen.append(params)
        return params

    PoseEKF._odometry_params = spy  # type: ignore[method-assign]
    try:
        record, _ = simulate("rls-robust", "cement", 2, config=ExperimentConfig.of(localization="ekf"))
    finally:
        PoseEKF._odometry_params = original  # type: ignore[method-assign]
    assert seen[0] == KinematicParams.nominal()
    # The RLS estimates calibrate the odometry: the last prediction ran on one of them.
    assert seen[-1] != KinematicParams.nominal() and seen[-1] in [e for _, e in record.estimates]


def test_corrective_moves_do_not_update_the_estimator() -> None:
    robot = KinematicRobot(params=KinematicParams(0.9, 0.9, 1.0, 1.0))
    config = ExperimentConfig.of(arrival_tolerance=0.005, max_corrections=3)
    record = run_experiment(Method.RLS_ROBUST, robot, robot, config=config, robot=RobotSetup(clock=robot))
    skipped = [
        s for s in record.segments if s.update == UpdateOutcome(OutcomeKind.SKIPPED, "corrective move")
    ]
    assert skipped and all(s.kind in (SegmentKind.ROTATION, SegmentKind.TRANSLATION) for s in skipped)
    assert all(s.estimate is None for s in skipped)


def test_in_simulation_the_filters_are_told_the_sensors_noise() -> None:
    told = sensor_noise(ExperimentConfig(), SENSORS).localizer.ekf
    # The thesis hardware's defaults are the thesis sensors' noise, written once each way.
    defaults = EkfSettings()
    assert told.position_sigma == pytest.approx(defaults.position_sigma, rel=0.01)
    assert told.heading_sigma == pytest.approx(defaults.heading_sigma, rel=0.01)
    assert told.position_latency == defaults.position_latency
    white = sensor_noise(
        ExperimentConfig.of(ekf=replace(defaults, wheel_noise=0.07)), SENSOR_MODELS["white"]
    ).localizer.ekf
    assert white.position_sigma == pytest.approx(0.02) and white.heading_sigma == pytest.approx(
        math.radians(2)
    )
    assert white.wheel_noise == 0.07  # the tuning is kept


def test_rest_average_is_a_localizer_that_does_not_follow_motion() -> None:
    robot = SimulatedRobot("cement", 0)
    assert not RestAverage(robot.read_pose, robot).follows_motion
    assert JointEKF.follows_motion and PoseEKF.follows_motion
