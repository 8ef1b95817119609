"""Each update's outcome is a typed value (kind and reason) that the record file keeps in its words."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import pytest

from rlsdrive import KinematicParams, run_experiment
from rlsdrive.datatypes import X80PRO, BodyVelocity, EncoderReading, MotionSample, Pose, WheelSpeeds
from rlsdrive.estimation.increments import IncrementRLS
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustRLS, RobustSettings
from rlsdrive.localization import JointEKF
from rlsdrive.ports import APPLIED, NO_UPDATE, OutcomeKind, UpdateOutcome
from rlsdrive.run.options import RobotSetup
from rlsdrive.run.record import RecordFormatError, RunRecord, as_line
from rlsdrive.settings import ExperimentConfig
from rlsdrive.studies.scenarios import scenario_samples
from tests.kinematic_robot import KinematicRobot

STRAIGHT = MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(0.3, 0.0), Pose(0, 0, 0), Pose(0.3, 0, 0))


class _Still:
    """A clock and wheel encoders that never move (the joint filter's outcome needs no motion)."""

    def now(self) -> float:
        return 0.0

    def sleep(self, duration: float) -> None:
        pass

    def read_encoders(self) -> EncoderReading:
        return EncoderReading(0.0, 0.0, 0.0)


def _produced() -> dict[str, UpdateOutcome]:
    """Every outcome the estimators give, by the record's words for it."""
    found: dict[str, UpdateOutcome] = {}

    def keep(outcome: UpdateOutcome) -> None:
        found[str(outcome)] = outcome

    plain = KinematicRLS(X80PRO)
    keep(plain.last_outcome)
    plain.update(STRAIGHT)
    keep(plain.last_outcome)
    increments = IncrementRLS(X80PRO)
    increments.update(STRAIGHT)
    keep(increments.last_outcome)
    robust = RobustKinematicRLS(X80PRO, RobustSettings())
    keep(robust.last_outcome)
    for sample in scenario_samples("random", 50):
        robust.update(sample)
        keep(robust.last_outcome)
    robust.update(MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(9.0, 9.0)))  # both outliers
    keep(robust.last_outcome)
    robust.update(MotionSample(WheelSpeeds(0.0, 0.0), 1.0, BodyVelocity(0.0, 0.0)))  # wheels at rest
    keep(robust.last_outcome)
    # One channel alone: a floor that changes under it (y from 1 to 1.3), then a NaN regressor.
    channel = RobustRLS([1.0, 1.0], RobustSettings(), None)
    for k in range(300):
        outcome = channel.update([1.0, 0.5 if k % 2 else -0.5], 1.0 if k < 100 else 1.3, 0.01)
        keep(UpdateOutcome.of_channels((("linear", outcome), ("angular", APPLIED))))
    keep(UpdateOutcome.of_channels((("linear", channel.update([math.nan, 1.0], 1.0, 0.01)),)))
    still = _Still()
    joint = JointEKF(lambda: Pose(0, 0, 0), still, still, X80PRO, KinematicParams.nominal())
    keep(joint.last_outcome)
    return found


def test_every_outcome_an_estimator_gives_round_trips_through_the_record() -> None:
    produced = _produced()
    assert set(produced) == {
        "none",
        "applied",
        "joint",
        "linear applied; angular applied",
        "linear rejected: outlier; angular rejected: outlier",
        "linear rejected: no excitation; angular rejected: no excitation",
        "linear applied: change detected; angular applied",
        "linear rejected: outlier; angular applied",
        "linear rejected: not finite",
    }
    robot = KinematicRobot(params=KinematicParams(1.05, 0.97, 0.93, 0.98))
    record = run_experiment(
        "rls",
        robot,
        robot,
        config=ExperimentConfig.of(min_update_duration=0.3),
        robot=RobotSetup(clock=robot),
    )
    segment = record.segments[0]
    for words, outcome in produced.items():
        written = RunRecord(record.header, (), (dataclasses.replace(segment, update=outcome),))
        lines = list(written.to_lines())
        assert json.loads(lines[1])["update"] == words  # the file keeps the words
        again = RunRecord.from_lines(lines).segments[0].update
        assert again == outcome and again.kind is outcome.kind


def test_a_rejected_robust_update_is_recognised_by_its_kind() -> None:
    robust = RobustKinematicRLS(X80PRO, RobustSettings())
    robust.update(MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(0.3, 0.0)))
    assert robust.last_outcome.kind is OutcomeKind.APPLIED
    robust.update(MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(9.0, 9.0)))
    outcome = robust.last_outcome
    assert outcome.kind is OutcomeKind.REJECTED
    assert [(name, c.kind, c.reason) for name, c in outcome.channels] == [
        ("linear", OutcomeKind.REJECTED, "outlier"),
        ("angular", OutcomeKind.REJECTED, "outlier"),
    ]
    assert robust.rejections == {"linear: outlier": 1, "angular: outlier": 1}
    # One channel refused, the other applied: the update as a whole applied.
    robust.update(MotionSample(WheelSpeeds(6.0, 6.0), 1.0, BodyVelocity(9.0, 0.0)))
    assert robust.last_outcome.kind is OutcomeKind.APPLIED
    assert [c.kind for _, c in robust.last_outcome.channels] == [OutcomeKind.REJECTED, OutcomeKind.APPLIED]


def test_the_runner_records_typed_skips_and_an_old_record_reads_typed() -> None:
    robot = KinematicRobot(params=KinematicParams(1.05, 0.97, 0.93, 0.98))
    record = run_experiment(
        "rls",
        robot,
        robot,
        config=ExperimentConfig.of(min_update_duration=0.3),
        robot=RobotSetup(clock=robot),
    )
    kinds = {s.update.kind for s in record.segments}
    assert kinds == {OutcomeKind.APPLIED, OutcomeKind.SKIPPED}
    skips = {s.update for s in record.segments if s.update.kind is OutcomeKind.SKIPPED}
    assert skips == {UpdateOutcome(OutcomeKind.SKIPPED, "shorter than 0.3 s")}
    lines = list(record.to_lines())
    assert any('"update":"skipped: shorter than 0.3 s"' in line for line in lines)
    feedback = run_experiment("feedback", robot, robot, robot=RobotSetup(clock=robot))
    assert {s.update for s in feedback.segments} == {NO_UPDATE}


@pytest.mark.parametrize(
    ("words", "message"),
    [
        (
            "aplied",
            "update 'aplied' is no outcome ('' is not <kind>[: <reason>], a kind one of "
            "none, skipped, applied, rejected, joint)",
        ),
        ("applied: ", "update 'applied: ' is no outcome ('applied: ' is not <kind>["),
        ("linear applied;angular applied", "update 'linear applied;angular applied' is no outcome"),
        ("linear applied; ", "update 'linear applied; ' is no outcome ('' is not"),
        (
            "skipped: a; b",
            "update 'skipped: a; b' is no outcome (UpdateOutcome.reason must be text without ';'",
        ),
        (3, "update must be text, got 3"),
    ],
)
def test_an_update_that_is_no_outcome_is_refused_by_name(words: object, message: str) -> None:
    robot = KinematicRobot(params=KinematicParams(1.05, 0.97, 0.93, 0.98))
    record = run_experiment("rls", robot, robot, robot=RobotSetup(clock=robot))
    header, segment = next(iter(record.to_lines())), as_line(record.segments[0])
    segment["update"] = words
    with pytest.raises(
        RecordFormatError, match=r"bad\.jsonl:2: invalid record line: .*" + re.escape(message)
    ):
        RunRecord.from_lines([header, json.dumps(segment)], source="bad.jsonl")
