"""What estimators and sensors of one's own hand the record: a NaN is refused where it arises and the
journal still loads; numpy's numbers are floats; a bool is no coordinate; a header's seed is a seed."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from rlsdrive import KinematicParams, run_experiment
from rlsdrive.datatypes import Pose, WheelSpeeds
from rlsdrive.ports import APPLIED
from rlsdrive.run.options import Parts, RobotSetup, RunLog
from rlsdrive.run.record import RunRecord
from rlsdrive.run.runner import SensorReadingError
from tests.kinematic_robot import KinematicRobot


class _NanEstimator:
    """Returns alpha = NaN from its second update (a division by zero in one's own filter)."""

    last_outcome = APPLIED

    def __init__(self) -> None:
        self.params = KinematicParams.nominal()
        self.updates = 0

    def update(self, sample: object) -> SimpleNamespace:
        self.updates += 1
        alpha = math.nan if self.updates >= 2 else 1.0
        return SimpleNamespace(alpha=alpha, beta=1.0, gamma=1.0, psi=1.0)


def test_an_estimate_of_nan_ends_the_run_naming_it_and_the_journal_loads(tmp_path: Path) -> None:
    robot = KinematicRobot()
    journal = tmp_path / "j.jsonl"
    words = "SegmentRecord.estimate: KinematicParams.alpha must be finite, got nan"
    with pytest.raises(ValueError, match=words):
        run_experiment(
            "rls",
            robot,
            robot,
            robot=RobotSetup(clock=robot),
            parts=Parts(estimator=_NanEstimator()),
            log=RunLog(journal=journal),
        )
    partial = RunRecord.load(journal)
    assert partial.end == f"ValueError: {words}"
    estimates = [s.estimate for s in partial.segments if s.estimate is not None]
    assert estimates == [KinematicParams.nominal()]  # the first update's; the NaN one never written
    assert robot.stops >= 1


class _NumpySensor(KinematicRobot):
    """Answers in numpy's scalars, as many drivers do."""

    def read_pose(self) -> SimpleNamespace:  # type: ignore[override]
        p = super().read_pose()
        return SimpleNamespace(x=np.float64(p.x), y=np.float32(p.y), theta=np.float64(p.theta))


def test_a_sensor_answering_numpy_floats_is_recorded_as_floats(tmp_path: Path) -> None:
    robot = _NumpySensor()
    record = run_experiment(
        "rls", robot, robot, robot=RobotSetup(clock=robot), log=RunLog(journal=tmp_path / "j.jsonl")
    )
    assert record.end == "completed"
    measured = [w.measured for w in record.waypoints] + [s.after for s in record.segments]
    assert {type(v) for p in measured for v in (p.x, p.y, p.theta)} == {float}
    assert RunRecord.load(tmp_path / "j.jsonl") == record


def test_real_numbers_of_any_type_become_floats_and_a_bool_is_refused_by_name() -> None:
    pose = Pose(np.float64(1.5), np.int64(2), np.float32(0.25))
    assert (pose.x, pose.y, pose.theta) == (1.5, 2.0, 0.25)
    assert {type(pose.x), type(pose.y), type(pose.theta)} == {float}
    assert type(WheelSpeeds(np.int32(3), 1).right) is float
    with pytest.raises(ValueError, match=r"^Pose\.x must be a number in m, got True$"):
        Pose(True, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"^WheelSpeeds\.left must be a number in rad/s, got np\.False_$"):
        WheelSpeeds(1.0, np.bool_(False))
    with pytest.raises(ValueError, match=r"^Pose\.y is too large: an integer of 400 digits \(in m\)$"):
        Pose(0.0, int("9" * 400), 0.0)


def test_a_sensor_whose_x_is_a_bool_is_refused_naming_the_field() -> None:
    class Boolean(KinematicRobot):
        def read_pose(self) -> SimpleNamespace:  # type: ignore[override]
            return SimpleNamespace(x=True, y=0.0, theta=0.0)

    robot = Boolean()
    with pytest.raises(SensorReadingError, match=r"Pose\.x must be a number in m, got True"):
        run_experiment("open-loop", robot, robot, robot=RobotSetup(clock=robot))
    assert robot.stops == 1


@pytest.mark.parametrize(
    ("seed", "words"),
    [
        (-1, r"must be in \[0, 9223372036854775807\], got -1"),
        (2**63, r"must be in \[0, 9223372036854775807\], got 9223372036854775808"),
        (1.0, "must be a whole number, got 1.0"),
        (math.inf, "must be a whole number, got inf"),
        (True, "must be a whole number, got True"),
        (int("4" * 400), r"must be in \[0, 9223372036854775807\], got an integer of 400 digits"),
    ],
)
def test_a_header_seed_is_a_whole_number_in_the_seed_range(seed: object, words: str) -> None:
    robot = KinematicRobot()
    header = run_experiment("open-loop", robot, robot, robot=RobotSetup(clock=robot)).header
    with pytest.raises(ValueError, match=rf"^RunHeader\.seed {words}$"):
        dataclasses.replace(header, seed=seed)
