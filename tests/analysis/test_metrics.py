import math
from dataclasses import replace

import pytest

from rlsdrive import evaluate, run_experiment
from rlsdrive.analysis.metrics import kinetic_energy
from rlsdrive.datatypes import Pose
from rlsdrive.run.options import RobotSetup, RunLog
from rlsdrive.run.record import RunRecord, WaypointRecord
from tests.kinematic_robot import KinematicRobot


def _perfect() -> RunRecord:
    robot = KinematicRobot()
    return run_experiment("open-loop", robot, robot, robot=RobotSetup(truth=robot, clock=robot))


def test_errors_against_the_reference_poses() -> None:
    record = _perfect()
    # Shift the measured pose of waypoint 14 by (3 cm, 4 cm) and 2 deg.
    last = record.waypoints[-1]
    moved = WaypointRecord(
        14,
        last.time,
        Pose(last.measured.x + 0.03, last.measured.y + 0.04, last.measured.theta + math.radians(2)),
        last.true,
    )
    shifted = RunRecord(record.header, (*record.waypoints[:-1], moved), record.segments)
    m = evaluate(shifted)
    assert m.measured.final_position_error_m == pytest.approx(0.05)
    assert m.measured.final_orientation_error_deg == pytest.approx(2.0)
    assert m.measured.mean_position_error_m == pytest.approx(0.05 / 14)  # eq. 4.1 over l = 14
    assert m.true is not None and m.true.final_position_error_m == pytest.approx(0.0, abs=1e-12)


def test_kinetic_energy_of_the_perfect_run() -> None:
    record = _perfect()
    # 14 s at 0.5 m/s and 1 s of rotation in place: mean of m V^2 / 2 over 15 s.
    expected = 0.5 * 3.5 * 0.5**2 * 14.0 / 15.0
    assert kinetic_energy(record) == pytest.approx(expected)
    assert evaluate(record).measured.kinetic_energy_j == pytest.approx(expected)


def test_an_incomplete_run_is_refused() -> None:
    record = _perfect()
    partial = RunRecord(record.header, record.waypoints[:5], record.segments[:5])
    with pytest.raises(ValueError, match="incomplete"):
        evaluate(partial)


def test_motor_energy_is_rolling_resistance_plus_acceleration_work() -> None:
    from rlsdrive.analysis.metrics import motor_energy
    from rlsdrive.datatypes import GRAVITY
    from rlsdrive.run.record import FloorResistance

    robot = KinematicRobot()
    c_rr = 0.03
    record = run_experiment(
        "open-loop",
        robot,
        robot,
        robot=RobotSetup(truth=robot, clock=robot),
        log=RunLog(surface="cement", floor_resistance=FloorResistance((c_rr,))),
    )
    g = record.header.geometry
    expected = 0.0
    for segment in record.segments:
        w, dt = segment.command.wheels, segment.command.duration
        expected += c_rr * g.mass * GRAVITY / 2 * dt * (abs(w.right) + abs(w.left)) * g.wheel_radius
        v = g.wheel_radius * (w.right + w.left) / 2
        omega = g.wheel_radius * (w.right - w.left) / g.wheel_separation
        expected += 0.5 * g.mass * v**2 + 0.5 * g.mass * (g.wheel_separation / 2) ** 2 * omega**2
    assert motor_energy(record) == pytest.approx(expected)
    metrics = evaluate(record)
    assert metrics.measured.motor_energy_j == metrics.true.motor_energy_j == pytest.approx(expected)  # type: ignore[union-attr]
    # The resistance is the record's, not a preset looked up by the floor's label: a bench run
    # labelled "carpet" with no resistance given counts none; a rougher floor counts more.
    unknown = RunRecord(
        replace(record.header, surface="carpet", floor_resistance=None), record.waypoints, record.segments
    )
    assert motor_energy(unknown) < motor_energy(record)
    rough = RunRecord(
        replace(record.header, floor_resistance=FloorResistance((0.06,))), record.waypoints, record.segments
    )
    assert motor_energy(rough) > motor_energy(record)


def test_banded_floor_resistance_follows_the_bands_across_x() -> None:
    from rlsdrive.run.record import FloorResistance

    bands = FloorResistance((0.06, 0.03, 0.02), band=11.0)
    assert [bands.at(x, 0.0) for x in (0.0, 10.99, 11.0, 25.0, 33.0, -0.5)] == [
        0.06,
        0.06,
        0.03,
        0.02,
        0.06,
        0.02,
    ]
    assert FloorResistance((0.04,)).at(1e3, -7.0) == 0.04
    with pytest.raises(ValueError, match=r"FloorResistance\.values must be >= 0"):
        FloorResistance((-0.1,))
