"""The navigator's leg settings: minimum move duration, arrival correction, heading hold."""

from __future__ import annotations

import math

import pytest

from rlsdrive import run_experiment
from rlsdrive.control.heading_hold import MAX_CORRECTION, HeadingHold
from rlsdrive.control.turn_and_go import stretched
from rlsdrive.datatypes import X80PRO, BodyVelocity, DriveCommand, KinematicParams, Point, Pose
from rlsdrive.kinematics import body_velocity, wheel_speeds
from rlsdrive.paths import SegmentKind, SpeedCommand, WaypointPath, thesis_path
from rlsdrive.ports import NO_UPDATE
from rlsdrive.run.options import RobotSetup
from rlsdrive.settings import ExperimentConfig
from tests.kinematic_robot import KinematicRobot

SHORT = 0.01  # m: the arrival tolerance of these tests


def _misses(record: object) -> list[float]:
    path = thesis_path()
    return [
        w.measured.point.distance_to(path.waypoints[w.index])  # type: ignore[attr-defined]
        for w in record.waypoints[1:]  # type: ignore[attr-defined]
    ]


def test_a_short_move_is_slowed_down_to_last_the_minimum_but_keeps_its_angle() -> None:
    turn = SpeedCommand(SegmentKind.ROTATION, BodyVelocity(0.0, 0.6), 0.02, 3)
    slow = stretched(turn, 0.5)
    assert slow.duration == 0.5
    assert slow.velocity.angular * slow.duration == pytest.approx(0.6 * 0.02)
    assert stretched(turn, 0.0) is turn and stretched(turn, 0.01) is turn  # off, or long enough already


@pytest.mark.parametrize("scale", [0.9, 1.1])  # the robot under- or over-shoots every translation by 10 %
def test_arrival_correction_brings_every_waypoint_within_the_tolerance(scale: float) -> None:
    truth = KinematicParams(scale, scale, 1.0, 1.0)
    config = ExperimentConfig.of(arrival_tolerance=SHORT, max_corrections=4)
    robot = KinematicRobot(params=truth)
    record = run_experiment("feedback", robot, robot, config=config, robot=RobotSetup(clock=robot))
    assert max(_misses(record)) <= SHORT
    corrective = [s for s in record.segments if s.update == NO_UPDATE and s.kind is SegmentKind.TRANSLATION]
    assert corrective  # moves were added ...
    # ... backwards after an overshoot, forwards after an undershoot
    reversing = [s for s in record.segments if s.kind is SegmentKind.TRANSLATION and s.wanted.linear < 0]
    assert bool(reversing) == (scale > 1.0)
    # One waypoint record per waypoint, in order, as without correction.
    assert [w.index for w in record.waypoints] == list(range(len(thesis_path().waypoints)))
    # Negative control: without the correction, the same robot misses by far more than the tolerance.
    plain = KinematicRobot(params=truth)
    assert max(_misses(run_experiment("feedback", plain, plain, robot=RobotSetup(clock=plain)))) > 5 * SHORT


def test_arrival_correction_stops_after_its_budget_and_turns_back_to_the_arrival_heading() -> None:
    # A robot that only covers half of every translation: one correction is not enough.
    truth = KinematicParams(0.5, 0.5, 1.0, 1.0)
    robot = KinematicRobot(params=truth)
    config = ExperimentConfig.of(arrival_tolerance=SHORT, max_corrections=1, guard_kinematics=False)
    record = run_experiment("feedback", robot, robot, config=config, robot=RobotSetup(clock=robot))
    by_target: dict[int, int] = {}
    for segment in record.segments:
        if segment.kind is SegmentKind.TRANSLATION and segment.wanted.linear != 0:
            by_target[segment.target] = by_target.get(segment.target, 0) + 1
    assert max(by_target.values()) == 2  # the leg and one corrective move, no more
    # Each waypoint is left with the heading its leg was driven with (the corrective leg turned back).
    for waypoint in record.waypoints[1:]:
        leg = next(
            s for s in record.segments if s.target == waypoint.index and s.kind is SegmentKind.TRANSLATION
        )
        assert abs(math.remainder(waypoint.measured.theta - leg.before.theta, 2 * math.pi)) < 1e-6


def test_heading_hold_steers_back_to_the_aimed_heading_through_the_parameters() -> None:
    params = KinematicParams(1.02, 0.98, 1.05, 0.95)
    straight = wheel_speeds(BodyVelocity(0.2, 0.0), X80PRO, params)
    # Turned 0.1 rad left of the aim: the correction turns right, k e + k^2/4 e dt (H1).
    hold = HeadingHold(straight, 0.0, params, X80PRO, gain=2.0)
    velocity = body_velocity(hold.steer(Pose(0.0, 0.0, 0.1), 0.05), X80PRO, params)
    assert velocity.angular == pytest.approx(-0.2 - 0.1 * 0.05) and velocity.linear == pytest.approx(0.2)
    # The same error again: the integral has grown.
    velocity = body_velocity(hold.steer(Pose(0.0, 0.0, 0.1), 0.05), X80PRO, params)
    assert velocity.angular == pytest.approx(-0.2 - 0.1 * 0.1)
    # Far off: the correction is bounded.
    far = HeadingHold(straight, 0.0, params, X80PRO, gain=2.0)
    assert body_velocity(far.steer(Pose(0.0, 0.0, -1.0), 0.05), X80PRO, params).angular == pytest.approx(
        MAX_CORRECTION
    )


def test_heading_hold_cancels_a_drift_the_model_does_not_know() -> None:
    # The robot turns while translating (gamma != psi) but the navigator believes the nominal model.
    truth = KinematicParams(1.0, 1.0, 1.03, 0.97)
    path = WaypointPath("line", (Point(0.0, 0.0), Point(3.0, 0.0)), 0.0)
    held = KinematicRobot(params=truth)
    config = ExperimentConfig.of(heading_hold=True)
    record = run_experiment("feedback", held, held, path, config=config, robot=RobotSetup(clock=held))
    held_off = abs(record.waypoints[-1].measured.y)
    assert abs(record.waypoints[-1].measured.theta) < 0.005  # the integral term cancels the drift
    # Negative control: without the hold the same robot arcs off the line, far more.
    free = KinematicRobot(params=truth)
    record = run_experiment("feedback", free, free, path, robot=RobotSetup(clock=free))
    assert abs(record.waypoints[-1].measured.y) > 10 * held_off


def test_heading_hold_needs_a_drive_base_that_steers() -> None:
    class Plain:
        def drive(self, command: DriveCommand) -> None: ...
        def stop(self) -> None: ...
        def read_pose(self) -> Pose:
            return Pose(0.0, 0.0, 0.0)

    base = Plain()
    with pytest.raises(ValueError, match="heading hold needs a drive base that changes speeds on the move"):
        run_experiment("feedback", base, base, config=ExperimentConfig.of(heading_hold=True))
