"""The model-predictive tracker, on a robot integrated here (not through the tracker's own prediction)."""

from __future__ import annotations

import math

import pytest

from rlsdrive.control.mpc import ModelPredictiveTracker
from rlsdrive.control.pursuit import RegulatedPurePursuit
from rlsdrive.datatypes import BodyVelocity, Point, Pose
from rlsdrive.kinematics import integrate_pose
from rlsdrive.paths import WaypointPath, figure_eight_path, reference_poses, thesis_path
from rlsdrive.run.methods import Method, tracking_reference
from rlsdrive.settings import MpcSettings

PERIOD = 0.05


def _drive(
    tracker: ModelPredictiveTracker | RegulatedPurePursuit,
    path: WaypointPath,
    speed_gain: float = 1.0,
    yaw_gain: float = 1.0,
    tau: float = 0.05,
) -> tuple[list[float], list[tuple[BodyVelocity, bool, Pose]], Pose, float]:
    """Run the tracker on a unicycle whose wheel loop lags by tau and which realises `speed_gain` and
    `yaw_gain` of what it is asked (a model that far off); 1 ms Euler sub-steps of the exact arc.
    Return the distances from the path, the commands (with the rotating flag and the pose), the end pose
    and the time."""
    pose, v, w, t = reference_poses(path)[0], 0.0, 0.0, 0.0
    errors, commands = [], []
    decay = 1.0 - math.exp(-0.001 / tau)
    while (command := tracker.command(pose, PERIOD)) is not None:
        commands.append((command, tracker.rotating, pose))
        for _ in range(50):
            v += decay * (speed_gain * command.linear - v)
            w += decay * (yaw_gain * command.angular - w)
            pose = integrate_pose(pose, BodyVelocity(v, w), 0.001)
        t += PERIOD
        errors.append(path.distance_to(pose.point))
        assert t < 60.0, "the tracker did not reach the goal"
    return errors, commands, pose, t


def _rms(errors: list[float]) -> float:
    return math.sqrt(sum(e * e for e in errors) / len(errors))


def test_on_an_exact_model_it_follows_the_figure_eight_within_millimetres_where_pursuit_cuts() -> None:
    """Pure pursuit's lookahead cuts every lobe (its floor, 0.047 m: docs/control.md); the MPC, whose
    prediction is this robot, stays within millimetres, stops at the goal and finishes sooner."""
    path = figure_eight_path()
    mpc, commands, end, t_mpc = _drive(ModelPredictiveTracker(path), path)
    pursuit, _, _, t_pursuit = _drive(RegulatedPurePursuit(path), path)
    assert _rms(mpc) < 0.005 and max(mpc) < 0.01
    assert _rms(pursuit) > 0.04  # the oracle's side: pursuit's own geometry
    assert end.point.distance_to(path.waypoints[-1]) <= MpcSettings().goal_tolerance + 0.005
    assert t_mpc < t_pursuit
    s = MpcSettings()
    assert all(0.0 <= c.linear <= s.vx_max and abs(c.angular) <= s.wz_max + 1e-12 for c, _, _ in commands)


def test_a_model_ten_percent_off_tracks_worse() -> None:
    """The negative control of docs/control.md: a robot that drives 10 % faster and turns 10 % less than
    the model says (the tracker's commands pass through a wrong model) leaves a larger error."""
    path = figure_eight_path()
    exact, _, _, _ = _drive(ModelPredictiveTracker(path), path)
    wrong, _, _, _ = _drive(ModelPredictiveTracker(path), path, speed_gain=1.1, yaw_gain=0.9)
    assert _rms(wrong) > 1.3 * _rms(exact)


def test_corners_are_turned_on_the_spot_with_nav2s_rotate_to_heading_limit() -> None:
    """The thesis path's right angles: the robot comes to each corner, turns there (speed zero), its
    yaw rate within sqrt(2 az_max |dtheta|) of the heading left plus a tick's acceleration, and ends at
    the goal; between the corners it stays within a centimetre of the path."""
    path = thesis_path()
    s = MpcSettings()
    errors, commands, end, _ = _drive(ModelPredictiveTracker(path), path)
    turning = [(c, p) for c, rotating, p in commands if rotating]
    assert turning and all(c.linear == 0.0 for c, _ in turning)
    corners = [p for p in path.waypoints[1:-1] if any(c.point.distance_to(p) < 0.02 for _, c in turning)]
    assert corners == [Point(2.0, 0.0), Point(2.0, 3.0)]  # (0,0) -> (2,0) -> (2,3) -> (0,3)
    after = {Point(2.0, 0.0): math.pi / 2, Point(2.0, 3.0): math.pi}  # the next piece's heading
    for c, pose in turning:
        corner = min(after, key=pose.point.distance_to)
        left = abs(math.remainder(after[corner] - pose.theta, 2 * math.pi))
        assert abs(c.angular) <= math.sqrt(2.0 * s.az_max * left) + s.az_max * PERIOD + 1e-9
    assert max(errors) < 0.015
    assert end.point.distance_to(path.waypoints[-1]) <= s.goal_tolerance + 0.005


def test_a_robot_carried_past_the_end_turns_back_and_creeps_to_it() -> None:
    """8 cm past the end of a 1 m line and 2 cm beside it, facing on (where a model far off left seed 130
    of the figure eight's 10 %-off runs, stalled: the speed bound V >= 0 kept it there): it turns on the
    spot towards the end, creeps back at 0.05 m/s and stops within the goal tolerance."""
    path = WaypointPath("line", (Point(0.0, 0.0), Point(1.0, 0.0)), 0.0)
    tracker, s = ModelPredictiveTracker(path), MpcSettings()
    pose, t, commands = Pose(1.08, 0.02, 0.0), 0.0, []
    while (command := tracker.command(pose, PERIOD)) is not None:
        commands.append((command, tracker.rotating))
        pose = integrate_pose(pose, command, PERIOD)
        t += PERIOD
        assert t < 15.0, "it did not come back to the end"
    assert pose.point.distance_to(path.waypoints[-1]) <= s.goal_tolerance
    assert commands[0][1] and all(c.linear == 0.0 for c, rotating in commands if rotating)
    assert any(not rotating for _, rotating in commands)
    assert all(0.0 <= c.linear <= 0.05 for c, _ in commands)


def test_its_settings_check_themselves() -> None:
    with pytest.raises(ValueError, match=r"MpcSettings.time_steps \(31\) must be a multiple of control_"):
        MpcSettings(time_steps=31)
    with pytest.raises(ValueError, match=r"MpcSettings.model_dt must be > 0"):
        MpcSettings(model_dt=0.0)


@pytest.mark.parametrize(
    ("name", "reference"),
    [("mpc-rls-robust", "mpc"), ("mpc+rls+umbmark-scaled", "mpc"), ("pursuit-ekf-joint", "pursuit")],
)
def test_an_adapted_tracker_is_measured_against_its_own_controller(name: str, reference: str) -> None:
    method = Method.parse(name)
    assert method.tracks and tracking_reference(method) == Method.parse(reference)
