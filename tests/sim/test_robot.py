import math

import numpy as np
import pytest

from rlsdrive.datatypes import DriveCommand, Pose, WheelSpeeds
from rlsdrive.experiments.simulate import simulate
from rlsdrive.ports import DriveBase, PoseSensor, TruthSource
from rlsdrive.sim import SimulatedRobot, surface_names
from rlsdrive.sim.models import SENSORS


def test_simulated_robot_implements_the_ports() -> None:
    robot = SimulatedRobot("carpet", 0)
    assert isinstance(robot, DriveBase)
    assert isinstance(robot, PoseSensor)
    assert isinstance(robot, TruthSource)


def test_presets_exist() -> None:
    assert {"carpet", "cement", "plywood", "ice", "sand"} <= set(surface_names())
    with pytest.raises(ValueError, match="unknown surface 'lava'"):
        SimulatedRobot("lava", 0)


def test_same_seed_same_run_bit_for_bit() -> None:
    a, _ = simulate("rls", "plywood", 11)
    b, _ = simulate("rls", "plywood", 11)
    assert list(a.to_lines())[1:] == list(b.to_lines())[1:]  # all but the wall-clock start time


def test_different_seeds_differ() -> None:
    a, _ = simulate("open-loop", "plywood", 1)
    b, _ = simulate("open-loop", "plywood", 2)
    assert a.waypoints[-1].true != b.waypoints[-1].true


def test_drive_blocks_until_the_robot_is_at_rest() -> None:
    robot = SimulatedRobot("cement", 0)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 1.0))
    assert robot.plant.at_rest
    assert robot.clock() > 1.0
    assert robot.true_pose().x == pytest.approx(0.5, rel=0.1)


def test_position_and_heading_noise_have_the_configured_spread() -> None:
    xs, headings = [], []
    for seed in range(300):
        robot = SimulatedRobot("carpet", seed, start=Pose(0.0, 0.0, 0.0))
        robot.plant.wait(1.0)
        pose = robot.read_pose()
        xs.append(pose.x)
        headings.append(pose.theta)
    sd_position = math.hypot(SENSORS.position_noise, SENSORS.position_bias)
    assert np.std(xs) == pytest.approx(sd_position, rel=0.2)
    sd_heading = math.sqrt(
        SENSORS.heading_noise**2 + SENSORS.heading_bias**2 + SENSORS.heading_deviation**2 / 2
    )
    assert np.std(headings) == pytest.approx(sd_heading, rel=0.2)


def test_repeated_reads_of_one_sample_agree() -> None:
    robot = SimulatedRobot("carpet", 5)
    robot.plant.wait(1.0)
    assert robot.read_pose() == robot.read_pose()


def test_positioning_latency_reports_where_the_robot_was() -> None:
    robot = SimulatedRobot("cement", 0, ideal=False)
    robot.plant.hold(WheelSpeeds(6.0, 6.0), 2.0)  # still moving at ~0.5 m/s
    measured = robot.read_pose().x
    assert measured < robot.true_pose().x - 0.5 * SENSORS.position_latency * 0.5


def test_ideal_sensors_read_the_truth() -> None:
    robot = SimulatedRobot("plywood", 3, ideal=True)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 5.0), 1.0))
    robot.plant.wait(1.0)
    measured, true = robot.read_pose(), robot.true_pose()
    assert (measured.x, measured.y, measured.theta) == pytest.approx((true.x, true.y, true.theta), abs=1e-12)
