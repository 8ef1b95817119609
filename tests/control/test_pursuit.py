"""Regulated pure pursuit, against Nav2's formulas worked by hand and on a perfect unicycle."""

from __future__ import annotations

import itertools
import math

import pytest

from rlsdrive.control.pursuit import PursuitSettings, RegulatedPurePursuit
from rlsdrive.datatypes import BodyVelocity, Point, Pose
from rlsdrive.kinematics import integrate_pose
from rlsdrive.paths import EIGHT_CENTRE, WaypointPath, figure_eight_path, thesis_path
from rlsdrive.settings.declare import from_dict, to_dict


def _line(y: float = 0.0, length: float = 10.0) -> WaypointPath:
    return WaypointPath("line", (Point(0.0, y), Point(length, y)), 0.0)


def test_the_curvature_is_twice_the_carrots_offset_over_its_distance_squared() -> None:
    """Robot at the origin heading along x, path y = 0.3: the carrot is where the circle of radius L
    meets the line, (sqrt(L^2 - 0.09), 0.3) in the robot's frame, so kappa = 2 * 0.3 / L^2 (P.1)."""
    tracker = RegulatedPurePursuit(_line(0.3), PursuitSettings(use_regulated_linear_velocity_scaling=False))
    command = tracker.command(Pose(0.0, 0.0, 0.0), 0.05)
    assert command is not None
    assert command.linear == 0.5
    assert command.angular == pytest.approx(0.5 * 2.0 * 0.3 / 0.6**2, rel=1e-12)
    carrot = tracker.lookahead  # what Nav2 publishes as lookahead_point
    assert carrot is not None and not tracker.rotating
    assert (carrot.x, carrot.y) == pytest.approx((math.sqrt(0.6**2 - 0.3**2), 0.3), abs=1e-12)


def test_curvature_regulation_slows_on_tight_turns_to_its_floor() -> None:
    """kappa = 2 y / L^2: y = 0.3 gives R = 0.6 m < 0.9 m, v = 0.5 * 0.6 / 0.9 (P.2); y = 0.42 (the
    carrot still within 45 deg of the heading) asks less than the floor of 0.25 m/s, and gets the floor."""
    tracker = RegulatedPurePursuit(_line(0.3))
    command = tracker.command(Pose(0.0, 0.0, 0.0), 0.05)
    assert command is not None and command.linear == pytest.approx(0.5 * 0.6 / 0.9, rel=1e-12)
    tracker = RegulatedPurePursuit(_line(0.42))  # R = 0.36 / 0.84 = 0.429 m: 0.238 m/s wanted
    command = tracker.command(Pose(0.0, 0.0, 0.0), 0.05)
    assert command is not None and command.linear == 0.25


def test_the_approach_slows_down_in_proportion_to_what_is_left() -> None:
    """0.3 m before the end of a straight: v = 0.5 * 0.3 / 0.6 (P.3); 1 cm before: the 0.05 m/s floor."""
    tracker = RegulatedPurePursuit(_line(0.0, 2.0))
    assert tracker.command(Pose(1.0, 0.0, 0.0), 0.05) == BodyVelocity(0.5, 0.0)  # 1 m left: full speed
    command = tracker.command(Pose(1.7, 0.0, 0.0), 0.05)
    assert command is not None and command.linear == pytest.approx(0.25, rel=1e-9)
    assert command.angular == pytest.approx(0.0, abs=1e-12)
    command = tracker.command(Pose(1.96, 0.0, 0.0), 0.05)
    assert command is not None and command.linear == 0.05
    assert tracker.command(Pose(1.99, 0.0, 0.0), 0.05) is None  # within the goal tolerance: done
    assert tracker.finished


def test_a_carrot_behind_makes_it_turn_on_the_spot_within_the_acceleration_limit() -> None:
    tracker = RegulatedPurePursuit(_line())
    rates = []
    pose = Pose(0.0, 0.0, math.pi)  # facing away from the path
    for _ in range(100):
        command = tracker.command(pose, 0.05)
        assert command is not None
        if not tracker.rotating:
            break
        assert command.linear == 0.0
        rates.append(command.angular)
        pose = integrate_pose(pose, command, 0.05)
    steps = [b - a for a, b in zip([0.0, *rates], rates, strict=False)]
    assert max(abs(s) for s in steps) <= 3.2 * 0.05 + 1e-12  # max_angular_accel
    assert max(abs(r) for r in rates) == pytest.approx(1.8)  # rotate_to_heading_angular_vel
    assert abs(math.remainder(pose.theta, 2 * math.pi)) <= 0.785  # the carrot now within the threshold


def _turn_errors(settings: PursuitSettings) -> list[float]:
    """Facing along x with the path going up y (a quarter turn to make): the carrot's bearing at every
    tick of the turn on the spot, a perfect unicycle turning."""
    path = WaypointPath("up", (Point(0.0, 0.0), Point(0.0, 5.0)), 0.0)
    tracker = RegulatedPurePursuit(path, settings)
    pose, bearings = Pose(0.0, 0.0, 0.0), []
    for _ in range(200):
        command = tracker.command(pose, 0.05)
        assert command is not None and tracker.lookahead is not None
        bearings.append(math.remainder(pose.point.bearing_to(tracker.lookahead) - pose.theta, math.tau))
        if not tracker.rotating:  # the turn is over: its last bearing is the one it ended on
            break
        pose = integrate_pose(pose, command, 0.05)
    return bearings


def test_rotate_to_heading_slows_down_so_as_not_to_pass_the_carrot(monkeypatch: pytest.MonkeyPatch) -> None:
    """Turning until nearly aligned (min angle 0.05 rad), the rate falls as sqrt(2 a |bearing|) (R.2):
    the carrot stays on the side it started on. The negative control: the step without (R.2), as
    pursuit had it, swings past the carrot (its bearing changes sign during the turn)."""
    settings = PursuitSettings(rotate_to_heading_min_angle=0.05)
    bearings = _turn_errors(settings)
    assert len(bearings) > 10 and all(b > 0.0 for b in bearings)

    def accelerating_only(
        previous: float, error: float, rate: float, accel: float, dt: float, direction: float
    ) -> float:
        step = accel * dt
        return max(previous - step, min(previous + step, math.copysign(rate, direction)))

    monkeypatch.setattr("rlsdrive.control.pursuit.rotate_rate", accelerating_only)
    assert any(b < 0.0 for b in _turn_errors(settings))


def _follow(
    path: WaypointPath, settings: PursuitSettings | None = None, flip: bool = False
) -> tuple[list[Pose], bool]:
    """A perfect unicycle driven by the tracker at 20 Hz; `flip` breaks it (turns the wrong way)."""
    tracker = RegulatedPurePursuit(path, settings)
    first = path.waypoints[0]
    pose = Pose(first.x, first.y, path.start_heading)
    poses = [pose]
    for _ in range(2000):
        command = tracker.command(pose, 0.05)
        if command is None:
            return poses, True
        if flip:
            command = BodyVelocity(command.linear, -command.angular)
        pose = integrate_pose(pose, command, 0.05)
        poses.append(pose)
    return poses, False


@pytest.mark.parametrize("path", [thesis_path(), figure_eight_path()], ids=lambda p: p.name)
def test_a_perfect_robot_follows_the_path_to_its_end(path: WaypointPath) -> None:
    """Cross-track error bounded by the lookahead's corner cutting (at most L (1 - cos 45 deg) on the
    thesis path's right angles), the goal reached within its tolerance. Negative control: the same
    tracker steering the wrong way never gets there."""
    poses, finished = _follow(path)
    assert finished
    worst = max(path.distance_to(p.point) for p in poses)
    assert worst < 0.6 * (1.0 - math.cos(math.pi / 4))
    assert poses[-1].point.distance_to(path.waypoints[-1]) <= 0.03
    poses, finished = _follow(path, flip=True)
    assert not finished or max(path.distance_to(p.point) for p in poses) > 0.5


def test_a_path_that_crosses_itself_is_followed_in_order() -> None:
    """The figure eight passes its crossing twice: both lobes are driven, the left one clockwise."""
    poses, finished = _follow(figure_eight_path())
    assert finished
    xs = [p.x - EIGHT_CENTRE[0] for p in poses]
    assert max(xs) > 1.4 and min(xs) < -1.4
    turned = sum(math.remainder(b.theta - a.theta, 2 * math.pi) for a, b in itertools.pairwise(poses))
    assert abs(turned) < 0.5  # one lobe each way: the turns cancel


def test_a_smaller_lookahead_cuts_corners_less() -> None:
    near = max(
        thesis_path().distance_to(p.point)
        for p in _follow(thesis_path(), PursuitSettings(lookahead_dist=0.3))[0]
    )
    far = max(thesis_path().distance_to(p.point) for p in _follow(thesis_path())[0])
    assert near < 0.6 * far


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("lookahead_dist", 0.0, "lookahead_dist"),
        ("desired_linear_vel", -0.5, "desired_linear_vel"),
        ("min_lookahead_dist", 2.0, "must not exceed max_lookahead_dist"),
        ("rotate_to_heading_min_angle", 4.0, r"must be in \(0, 3.14159\), got 4.0 rad"),
        ("goal_tolerance", math.nan, "goal_tolerance"),
    ],
)
def test_bad_settings_are_refused_by_name(field: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        PursuitSettings(**{field: value})  # type: ignore[arg-type]


def test_settings_round_trip() -> None:
    settings = PursuitSettings(lookahead_dist=0.4, use_velocity_scaled_lookahead_dist=True)
    assert from_dict(PursuitSettings, to_dict(settings)) == settings
