import math

import pytest

from rlsdrive import evaluate, run_experiment
from rlsdrive.datatypes import Pose
from rlsdrive.experiments.metrics import kinetic_energy
from rlsdrive.experiments.record import RunRecord, WaypointRecord
from tests.fakes import KinematicRobot


def _perfect() -> RunRecord:
    robot = KinematicRobot()
    return run_experiment("open-loop", robot, robot, truth=robot, clock=robot.clock)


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
