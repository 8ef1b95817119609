import math
import threading
from types import SimpleNamespace

import pytest

from rlsdrive import KinematicParams, Method, evaluate, run_experiment, thesis_path
from rlsdrive.datatypes import DriveCommand, Pose
from rlsdrive.ports import APPLIED, OutcomeKind
from rlsdrive.run.options import Parts, RobotSetup, RunLog
from rlsdrive.settings import ExperimentConfig
from tests.kinematic_robot import FrozenEstimator, KinematicRobot
from tests.waiting import PATIENCE


def test_a_perfect_robot_follows_the_path_exactly() -> None:
    robot = KinematicRobot()
    record = run_experiment("open-loop", robot, robot, robot=RobotSetup(truth=robot, clock=robot))
    metrics = evaluate(record).measured
    assert metrics.mean_position_error_m == pytest.approx(0.0, abs=1e-12)
    assert metrics.mean_orientation_error_deg == pytest.approx(0.0, abs=1e-9)
    assert len(record.waypoints) == 15
    assert len(record.segments) == 16
    assert robot.time == pytest.approx(14 * 1.0 + 2 * 0.5)


def test_rls_learns_a_wrong_model_and_beats_open_loop() -> None:
    true = KinematicParams(1.06, 0.96, 0.9, 0.95)
    errors = {}
    for method in (Method.OPEN_LOOP, Method.FEEDBACK, Method.RLS):
        robot = KinematicRobot(params=true)
        config = ExperimentConfig.of(min_update_duration=0.0)
        record = run_experiment(method, robot, robot, config=config, robot=RobotSetup(clock=robot))
        errors[method] = evaluate(record).measured
    assert errors[Method.RLS].final_position_error_m < 0.1 * errors[Method.OPEN_LOOP].final_position_error_m
    assert errors[Method.FEEDBACK].final_position_error_m < errors[Method.OPEN_LOOP].final_position_error_m
    # What adaptation adds over feedback: the learnt model cuts the mean errors several times.
    assert errors[Method.RLS].mean_position_error_m < 0.2 * errors[Method.FEEDBACK].mean_position_error_m
    assert (
        errors[Method.RLS].mean_orientation_error_deg
        < 0.5 * errors[Method.FEEDBACK].mean_orientation_error_deg
    )
    # Negative control: the same method with an estimator that never learns fails the same claims.
    robot = KinematicRobot(params=true)
    config = ExperimentConfig.of(min_update_duration=0.0)
    record = run_experiment(
        Method.RLS,
        robot,
        robot,
        config=config,
        robot=RobotSetup(clock=robot),
        parts=Parts(estimator=FrozenEstimator()),
    )
    frozen = evaluate(record).measured
    assert not frozen.mean_position_error_m < 0.2 * errors[Method.FEEDBACK].mean_position_error_m
    assert not frozen.mean_orientation_error_deg < 0.5 * errors[Method.FEEDBACK].mean_orientation_error_deg


def test_every_segment_is_recorded_with_its_estimate() -> None:
    robot = KinematicRobot(params=KinematicParams(1.05, 0.97, 0.93, 0.98))
    record = run_experiment("rls", robot, robot, robot=RobotSetup(clock=robot))
    assert [s.command for s in record.segments] == robot.commands
    applied = [s for s in record.segments if s.update == APPLIED]
    assert len(applied) == len(record.estimates) > 0
    assert all(s.t_end > s.t_start for s in record.segments)
    assert record.header.method == Method.RLS
    assert record.header.config == ExperimentConfig()


def test_short_segments_do_not_update_the_estimator() -> None:
    robot = KinematicRobot(heading_noise=math.radians(1), seed=3)
    record = run_experiment("rls", robot, robot, config=ExperimentConfig.of(min_update_duration=0.3))
    for segment in record.segments:
        if segment.command.duration < 0.3:
            assert segment.update.kind is OutcomeKind.SKIPPED and segment.estimate is None
        else:
            assert segment.update == APPLIED


class _Failing(KinematicRobot):
    def drive(self, command: DriveCommand) -> None:
        if len(self.commands) == 3:
            raise RuntimeError("link lost")
        super().drive(command)


def test_the_drive_is_stopped_when_a_run_fails() -> None:
    robot = _Failing()
    with pytest.raises(RuntimeError, match="link lost"):
        run_experiment("feedback", robot, robot, thesis_path())
    assert robot.stops == 1


def test_a_diverged_estimate_stops_the_run_instead_of_driving_for_ever() -> None:
    from rlsdrive.run.runner import SegmentTooLongError

    robot = KinematicRobot()
    bad = KinematicParams(0.01, 0.01, 1.0, 1.0)  # believes the wheels barely move the robot
    with pytest.raises(SegmentTooLongError, match=r"refusing to drive a [0-9.]+ s translation .* waypoint 1"):
        run_experiment(
            "feedback", robot, robot, params=bad, config=ExperimentConfig.of(guard_kinematics=False)
        )
    assert robot.stops == 1
    assert robot.commands == []


def test_the_guard_plans_with_the_last_good_parameters_and_flags_it() -> None:
    robot = KinematicRobot()
    bad = KinematicParams(0.01, 0.01, 1.0, 1.0)
    record = run_experiment("feedback", robot, robot, params=bad)
    assert all(s.fallback for s in record.segments)
    assert evaluate(record).measured.final_position_error_m < 1e-9  # nominal is this robot's truth


def test_umbmark_navigation_needs_its_parameters() -> None:
    robot = KinematicRobot()
    with pytest.raises(ValueError, match="umbmark navigation needs the calibrated parameters"):
        run_experiment("umbmark", robot, robot)
    corrected = KinematicParams(1.01, 0.99, 0.97, 0.95)
    record = run_experiment("umbmark", robot, robot, params=corrected)
    assert record.header.initial_params == corrected


def test_the_journal_is_the_record_written_as_it_goes(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from rlsdrive.run.record import RunRecord

    robot = KinematicRobot(params=KinematicParams(1.02, 0.98, 0.97, 0.99))
    record = run_experiment(
        "rls", robot, robot, robot=RobotSetup(clock=robot), log=RunLog(journal=tmp_path / "j.jsonl")
    )
    assert record.end == "completed"
    assert RunRecord.load(tmp_path / "j.jsonl") == record


def test_a_failed_run_leaves_a_journal_that_says_why(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from rlsdrive.run.record import RunRecord

    robot = _Failing()
    with pytest.raises(RuntimeError, match="link lost"):
        run_experiment("feedback", robot, robot, log=RunLog(journal=tmp_path / "j.jsonl"))
    partial = RunRecord.load(tmp_path / "j.jsonl")
    assert partial.end == "RuntimeError: link lost"
    assert len(partial.segments) == 3


def test_a_journal_cut_mid_line_loads_what_was_whole(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from rlsdrive.run.record import RunRecord

    robot = KinematicRobot()
    run_experiment(
        "open-loop", robot, robot, robot=RobotSetup(clock=robot), log=RunLog(journal=tmp_path / "j.jsonl")
    )
    text = (tmp_path / "j.jsonl").read_text()
    cut = text[: text.rindex('{"type":"segment"') + 40]  # killed while writing a segment
    (tmp_path / "cut.jsonl").write_text(cut)
    partial = RunRecord.load(tmp_path / "cut.jsonl")
    assert partial.end is None and len(partial.segments) == 15


class _Blocking(KinematicRobot):
    """Its sensor does not answer its fourth reading (a hung serial port) until `answer` is set."""

    def __init__(self) -> None:
        super().__init__()
        self.reads = 0
        self.answer = threading.Event()
        self.answered = False  # a hung read came back

    def read_pose(self):  # type: ignore[no-untyped-def]
        self.reads += 1
        if self.reads == 4:
            self.answer.wait(PATIENCE)
            self.answered = True
        return super().read_pose()


def test_a_sensor_that_does_not_answer_stops_the_robot_and_ends_the_run() -> None:
    from rlsdrive.run.runner import SensorTimeoutError

    robot = _Blocking()
    try:
        with pytest.raises(SensorTimeoutError, match=r"pose sensor _Blocking did not answer within 0\.2 s"):
            run_experiment("feedback", robot, robot, robot=RobotSetup(clock=robot, sensor_timeout=0.2))
        # The run ended while the hung read had not come back: it did not wait for the sensor.
        assert robot.reads == 4 and not robot.answered
        assert robot.stops >= 1 and len(robot.commands) == robot.reads - 1  # nothing driven after the hang
    finally:
        robot.answer.set()


@pytest.mark.parametrize("reading", [None, "0,0,0", (0.0, 0.0, 0.0), Pose(0, 0, 0).point])
def test_a_reading_that_is_no_pose_is_named_as_such(reading: object) -> None:
    from rlsdrive.run.runner import SensorReadingError

    class Garbled(KinematicRobot):
        def read_pose(self):  # type: ignore[no-untyped-def]
            return reading

    robot = Garbled()
    with pytest.raises(
        SensorReadingError, match=r"pose sensor Garbled returned .* not a pose with finite x, y"
    ):
        run_experiment("open-loop", robot, robot, robot=RobotSetup(clock=robot))
    assert robot.stops == 1


def test_a_reading_with_nan_is_no_pose() -> None:
    from rlsdrive.run.runner import SensorReadingError

    class NotANumber(KinematicRobot):
        def read_pose(self):  # type: ignore[no-untyped-def]
            return SimpleNamespace(x=float("nan"), y=0.0, theta=0.0)

    robot = NotANumber()
    with pytest.raises(SensorReadingError, match=r"Pose\.x must be finite"):
        run_experiment("open-loop", robot, robot, robot=RobotSetup(clock=robot))


def test_a_pose_that_jumps_100_m_is_a_sensor_fault_not_kinematics() -> None:
    from rlsdrive.run.runner import SensorJumpError

    class Jumping(KinematicRobot):
        def read_pose(self) -> Pose:
            pose = super().read_pose()
            return Pose(pose.x + 100.0, pose.y, pose.theta) if len(self.commands) >= 4 else pose

    robot = Jumping()
    with pytest.raises(SensorJumpError, match=r"moved 100\.\d\d m during a .* a pose sensor fault"):
        run_experiment("rls", robot, robot, robot=RobotSetup(clock=robot))
    assert len(robot.commands) == 4 and robot.stops == 1
    # The same robot without the jump completes: the check does not fire on honest readings.
    honest = KinematicRobot(position_noise=0.02, heading_noise=0.03, seed=2)
    assert run_experiment("rls", honest, honest, robot=RobotSetup(clock=honest)).end == "completed"
