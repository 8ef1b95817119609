"""Continuous tracking: the runner's control loop, its records, its estimation while moving, its stops."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from rlsdrive import run_experiment
from rlsdrive.analysis.metrics import evaluate
from rlsdrive.datatypes import DriveCommand, KinematicParams, Point, WheelSpeeds
from rlsdrive.localization import EkfSettings
from rlsdrive.paths import SegmentKind, WaypointPath, figure_eight_path, reference_poses, thesis_path
from rlsdrive.ports import HaltedError
from rlsdrive.run.options import Parts, RobotSetup
from rlsdrive.run.record import RecordFormatError, RunRecord
from rlsdrive.run.simulate import simulate
from rlsdrive.run.tracking import PROGRESS_TIME, TrackingTimeoutError
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import SimulatedRobot
from tests.kinematic_robot import FrozenEstimator, KinematicRobot

TRUTH = KinematicParams(1.05, 0.97, 0.92, 0.95)
NO_LAG = ExperimentConfig.of(
    ekf=EkfSettings(position_latency=0.0)
)  # the kinematic robot's readings are fresh


def _cross_track_numpy(path_xy: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance from each point to a polyline, vectorised: an oracle written apart from `WaypointPath`."""
    a, b = path_xy[:-1], path_xy[1:]
    ab = b - a
    t = np.einsum("pk,sk->ps", points, ab) - np.einsum("sk,sk->s", a, ab)
    t = np.clip(t / np.einsum("sk,sk->s", ab, ab), 0.0, 1.0)
    nearest = a[None, :, :] + t[:, :, None] * ab[None, :, :]
    return np.linalg.norm(points[:, None, :] - nearest, axis=2).min(axis=1)


@pytest.mark.parametrize("method", ["pursuit-rls", "pursuit-rls-robust"])
def test_estimation_while_moving_finds_a_kinematic_robots_parameters(method: str) -> None:
    """A robot that is the four-parameter model, readings exact (the loop's algebra, not the method:
    this robot is the estimator's model): both estimators end at its parameters. The figure eight
    turns both ways, exciting both pairs."""
    start = figure_eight_path()
    robot = KinematicRobot(TRUTH, pose=reference_poses(start)[0])
    record = run_experiment(
        method, robot, robot, start, config=NO_LAG, robot=RobotSetup(clock=robot, truth=robot)
    )
    assert record.end == "completed"
    final = record.estimates[-1][1]
    # The windows are not exact arcs (the speeds change within them): alpha - beta, which only the
    # wheels' small difference on the move excites, absorbs that; the rest is found to 0.2 %.
    assert final.alpha + final.beta == pytest.approx(TRUTH.alpha + TRUTH.beta, abs=4e-3)
    assert (final.gamma, final.psi) == pytest.approx((TRUTH.gamma, TRUTH.psi), abs=2e-3)
    assert final.alpha - final.beta == pytest.approx(TRUTH.alpha - TRUTH.beta, abs=0.03)
    nominal = KinematicParams.nominal()
    assert abs(nominal.gamma - TRUTH.gamma) > 10 * 2e-3  # the estimate moved: it did not start there


def test_the_record_holds_every_tick_and_waypoint_and_reads_back(tmp_path: Path) -> None:
    record, robot = simulate("pursuit", "cement", 0)
    path = thesis_path()
    assert record.end == "completed"
    assert [w.index for w in record.waypoints] == list(range(len(path.waypoints)))
    assert all(s.kind is SegmentKind.TRACKING for s in record.segments)
    ticks = [t for s in record.segments for t in s.track]
    gaps = np.diff([t.time for t in ticks])
    assert np.allclose(gaps, 0.05, atol=1e-9)  # 20 Hz of simulated time
    # The cross-track metric against the oracle, from the ticks' true poses.
    true_xy = np.array([[t.true.x, t.true.y] for t in ticks if t.true is not None])
    oracle = _cross_track_numpy(np.array([[p.x, p.y] for p in path.waypoints]), true_xy)
    metrics = evaluate(record).true
    assert metrics is not None
    assert metrics.cross_track_max_m == pytest.approx(oracle.max(), rel=1e-12)
    assert metrics.cross_track_rms_m == pytest.approx(math.sqrt(np.mean(oracle**2)), rel=1e-12)
    # ... and the ticks' true poses are the plant's own at those times.
    for t in ticks[::50]:
        assert (
            t.true == robot.plant.pose_at(t.time)
            or t.true.point.distance_to(robot.plant.pose_at(t.time).point) < 1e-9
        )
    file = tmp_path / "record.jsonl"
    record.save(file)
    assert RunRecord.load(file) == record


def _on_polyline(path: WaypointPath, points: list[Point]) -> np.ndarray:
    return _cross_track_numpy(
        np.array([[p.x, p.y] for p in path.waypoints]), np.array([[p.x, p.y] for p in points])
    )


def test_the_record_holds_the_trackers_lookahead_point_and_rotating_flag(tmp_path: Path) -> None:
    """Pursuit starting a quarter turn off its path (heading along x, the path up y then along x): it
    turns on the spot first, and only then (the plant's true pose: the heading turns, the robot stays);
    every tick's carrot is on the path, `lookahead_dist` from the localizer's pose or the path's end."""
    path = WaypointPath("hook", (Point(0.0, 0.0), Point(0.0, 2.0), Point(2.0, 2.0)), 0.0)
    record, _ = simulate("pursuit", "cement", 0, path)
    assert record.end == "completed"
    ticks = [t for s in record.segments for t in s.track]
    flags = [t.rotating for t in ticks]
    turning = flags.index(False)
    assert turning > 5 and not any(flags[turning:])  # one turn on the spot, at the start
    first, last = ticks[0].true, ticks[turning - 1].true
    assert first is not None and last is not None
    assert first.point.distance_to(last.point) < 0.01
    # The turn ends once the carrot is within rotate_to_heading_min_angle (0.785 rad) of the heading.
    assert abs(math.remainder(last.theta - first.theta, math.tau)) > math.pi / 2 - 0.785 - 0.1
    carrots = [t.lookahead for t in ticks if t.lookahead is not None]
    assert len(carrots) == len(ticks)
    assert _on_polyline(path, carrots).max() < 1e-9
    reach = [
        t.measured.point.distance_to(c)
        for t, c in zip(ticks, carrots, strict=True)
        if c != path.waypoints[-1]
    ]
    assert len(reach) > len(ticks) / 2 and np.allclose(reach, 0.6, atol=1e-9)
    file = tmp_path / "record.jsonl"
    record.save(file)
    assert RunRecord.load(file) == record


def test_the_mpc_records_its_turns_at_the_corners_and_no_lookahead_point() -> None:
    record, _ = simulate("mpc", "cement", 0)
    ticks = [t for s in record.segments for t in s.track]
    assert all(t.lookahead is None for t in ticks)
    turns = [t.measured.point for t in ticks if t.rotating]
    corners = {min(thesis_path().waypoints[1:-1], key=p.distance_to) for p in turns}
    assert corners == {Point(2.0, 0.0), Point(2.0, 3.0)}  # (0,0) -> (2,0) -> (2,3) -> (0,3)


def test_a_record_from_before_the_trackers_state_loads_and_a_broken_one_is_refused_by_name() -> None:
    record, _ = simulate("pursuit", "cement", 1)
    lines = [json.loads(line) for line in record.to_lines()]
    segment = next(k for k, line in enumerate(lines) if "track" in line)
    old = [dict(line) for line in lines]
    for line in old:
        line.pop("rotating", None)
        line.pop("lookahead", None)
    loaded = RunRecord.from_lines([json.dumps(line) for line in old])
    ticks = [t for s in loaded.segments for t in s.track]
    assert ticks and all(t.lookahead is None and not t.rotating for t in ticks)
    assert [t.measured for t in ticks] == [t.measured for s in record.segments for t in s.track]
    for key, value, words in (
        ("rotating", lines[segment]["rotating"][1:], "rotating must be a list of one entry per track tick"),
        ("rotating", ["yes"] * len(lines[segment]["track"]), "rotating must be true or false"),
        ("lookahead", [[1.0]] * len(lines[segment]["track"]), r"a lookahead point is \[x, y\] or null"),
    ):
        broken = [dict(line) for line in lines]
        broken[segment][key] = value
        with pytest.raises(RecordFormatError, match=words):
            RunRecord.from_lines([json.dumps(line) for line in broken])


def test_a_turn_and_go_record_has_no_cross_track() -> None:
    record, _ = simulate("feedback", "cement", 0)
    metrics = evaluate(record).true
    assert metrics is not None and metrics.cross_track_rms_m is None and metrics.duration_s > 0.0


def test_the_adapted_tracker_follows_a_curved_path_closer_than_the_nominal_one() -> None:
    """On the figure eight on cement, pursuit-rls-robust's true cross-track RMS is below the nominal
    pursuit's on every seed. Negative control: the same run with an estimator frozen at wrong
    parameters (gamma, psi 12 % high) is worse than nominal."""
    path = figure_eight_path()
    wrong = KinematicParams(1.0, 1.0, 1.12, 1.12)
    for seed in range(3):
        rms = {}
        for name, estimator in (("nominal", None), ("adapted", None), ("frozen", FrozenEstimator(wrong))):
            method = "pursuit" if name == "nominal" else "pursuit-rls-robust"
            robot = SimulatedRobot("cement", seed, start=reference_poses(path)[0])
            record = run_experiment(
                method,
                robot,
                robot,
                path,
                robot=RobotSetup(clock=robot, truth=robot, sensor_timeout=None),
                parts=Parts(estimator=estimator),
            )
            metrics = evaluate(record).true
            assert metrics is not None and metrics.cross_track_rms_m is not None
            rms[name] = metrics.cross_track_rms_m
        assert rms["adapted"] < rms["nominal"] < rms["frozen"]


def test_a_drive_base_that_cannot_stream_is_refused_before_it_moves() -> None:
    class OnlyLegs:
        def drive(self, command: DriveCommand) -> None:
            raise AssertionError("must not move")

        def stop(self) -> None:
            pass

    robot = KinematicRobot()
    with pytest.raises(
        ValueError, match=r"pursuit tracks the path continuously.*VelocityDrive\); OnlyLegs has none"
    ):
        run_experiment("pursuit", OnlyLegs(), robot, robot=RobotSetup(clock=robot))  # type: ignore[arg-type]


def test_a_stuck_robot_is_abandoned_by_the_progress_check() -> None:
    class Stuck(KinematicRobot):
        def set_wheels(self, wheels: WheelSpeeds) -> None:  # its wheels spin in place: it goes nowhere
            self.streamed = None

    robot = Stuck()
    with pytest.raises(TrackingTimeoutError, match="stalled"):
        run_experiment("pursuit", robot, robot, robot=RobotSetup(clock=robot))
    assert robot.time == pytest.approx(PROGRESS_TIME, abs=0.2)
    assert robot.stops >= 1


def test_a_halt_ends_a_tracking_run_with_the_wheels_stopped() -> None:
    def halt_after(robot: SimulatedRobot) -> None:
        if robot.plant.time > 3.0:
            robot.halt("operator")

    robot = SimulatedRobot("cement", 0, on_slice=halt_after)
    with pytest.raises(HaltedError, match="operator"):
        run_experiment(
            "pursuit-rls-robust",
            robot,
            robot,
            robot=RobotSetup(clock=robot, truth=robot, sensor_timeout=None),
        )
    assert robot.plant.at_rest and robot.halted_at is not None and robot.halted_at < 3.1
