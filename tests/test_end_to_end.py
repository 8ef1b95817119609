"""One comparison per floor: feedback and RLS beat open loop clearly."""

import pytest

from rlsdrive import DriveCommand, Pose, evaluate, run_experiment
from rlsdrive.analysis.stats import mean_ci
from rlsdrive.kinematics import body_velocity, integrate_pose
from rlsdrive.paths import reference_poses, thesis_path
from rlsdrive.run.options import RobotSetup
from rlsdrive.sim import SimulatedRobot
from rlsdrive.studies.comparison import compare

# Position errors at least halved, orientation errors cut by at least 30 %.
MARGINS = {
    "mean_position_error_m": 0.5,
    "final_position_error_m": 0.5,
    "mean_orientation_error_deg": 0.7,
    "final_orientation_error_deg": 0.7,
}


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_feedback_and_rls_beat_open_loop(surface: str) -> None:
    comparison = compare([surface], ["open-loop", "feedback", "rls"], runs=10, seed=100)
    open_loop = comparison.result(surface, "open-loop").true
    for method in ("feedback", "rls"):
        true = comparison.result(surface, method).true
        for metric, ratio in MARGINS.items():
            ours, theirs = true[metric], open_loop[metric]
            assert ours is not None and theirs is not None
            assert ours.mean < ratio * theirs.mean, (method, metric)
            assert ours.ci95[1] < theirs.ci95[0], (method, metric)  # intervals apart
        convergence = comparison.result(surface, method).measured["convergence_position_pct"]
        assert convergence is not None and convergence.mean > 50.0


class _Blind:
    """Negative control: the robot, but a "sensor" that reports where the nominal model believes
    the robot is (dead reckoning of the commands): feedback on it is open loop in disguise."""

    def __init__(self, robot: SimulatedRobot, start: Pose) -> None:
        self.robot, self.believed = robot, start

    def drive(self, command: DriveCommand) -> None:
        self.robot.drive(command)
        velocity = body_velocity(command.wheels, self.robot.physics.geometry)
        self.believed = integrate_pose(self.believed, velocity, command.duration)

    def stop(self) -> None:
        self.robot.stop()

    def read_pose(self) -> Pose:
        return self.believed


@pytest.mark.parametrize("surface", ["cement"])
def test_feedback_that_does_not_see_the_robot_does_not_beat_open_loop(surface: str) -> None:
    start = reference_poses(thesis_path())[0]
    errors = []
    for seed in range(100, 110):
        robot = SimulatedRobot(surface, seed, start=start)
        blind = _Blind(robot, start)
        record = run_experiment(
            "feedback", blind, blind, robot=RobotSetup(truth=robot, clock=robot, sensor_timeout=None)
        )
        true = evaluate(record).true
        assert true is not None
        errors.append(true.mean_position_error_m)
    open_loop = compare([surface], ["open-loop"], runs=10, seed=100).result(surface, "open-loop").true
    assert open_loop["mean_position_error_m"] is not None
    assert (
        not mean_ci(errors).mean < MARGINS["mean_position_error_m"] * open_loop["mean_position_error_m"].mean
    )
