import math

import pytest

from rlsdrive.datatypes import KinematicParams, Pose, RobotGeometry
from rlsdrive.run.pool import parallel_map
from rlsdrive.run.simulate import RobotOptions
from rlsdrive.sim import SimulatedRobot
from rlsdrive.studies.umbmark import UmbmarkSettings, drive_squares, simulate_umbmark, square_path
from tests.kinematic_robot import KinematicRobot

# UMBMARK.md's round trip: L = 4 m, nominal b = 0.34 m, D = 0.15 m, exact-arc motion.
GEOMETRY = RobotGeometry(0.075, 0.075, 0.34, 100.0, 10.0)
TABLE = [
    # true E_d, E_b, CW end, CCW end, estimated E_d, E_b
    (1.000, 1.010, (-0.122419, -0.128269), (-0.122419, +0.128269), 1.000000, 1.009838),
    (1.002, 1.000, (-0.181057, -0.198951), (+0.194345, -0.176865), 1.001996, 0.999472),
    (1.002, 1.010, (-0.293593, -0.337811), (+0.062942, -0.060080), 1.001896, 1.009262),
]


def _true_params(e_d: float, e_b: float) -> KinematicParams:
    right, left = 2 * e_d / (e_d + 1), 2 / (e_d + 1)  # D_R / D and D_L / D
    return KinematicParams(right, left, right / e_b, left / e_b)


@pytest.mark.parametrize(("e_d", "e_b", "cw", "ccw", "est_d", "est_b"), TABLE)
def test_round_trip_table_of_umbmark_notes(
    e_d: float, e_b: float, cw: tuple[float, float], ccw: tuple[float, float], est_d: float, est_b: float
) -> None:
    robot = KinematicRobot(params=_true_params(e_d, e_b), geometry=GEOMETRY)

    def reset(direction: str, index: int) -> None:
        robot.pose = Pose(0.0, 0.0, 0.0)

    record = drive_squares(robot, robot, reset, geometry=GEOMETRY, settings=UmbmarkSettings(runs=1))
    assert record.errors("cw")[0] == pytest.approx(cw, abs=1e-6)
    assert record.errors("ccw")[0] == pytest.approx(ccw, abs=1e-6)
    assert record.first_order.e_d == pytest.approx(est_d, abs=1e-6)
    assert record.first_order.e_b == pytest.approx(est_b, abs=1e-6)
    # Solved exactly, with the measured legs, the procedure gives the robot's own errors.
    assert record.result.e_d == pytest.approx(e_d, abs=1e-9)
    assert record.result.e_b == pytest.approx(e_b, abs=1e-9)
    assert record.result.leg_scale == pytest.approx(1.0, abs=1e-9)
    assert record.leg_length == pytest.approx(4.0, abs=1e-3)
    first = drive_squares(
        robot, robot, reset, geometry=GEOMETRY, settings=UmbmarkSettings(runs=1, correction="first-order")
    )
    assert first.result == first.first_order == record.first_order


def test_squares_turn_the_documented_way() -> None:
    cw, ccw = square_path("cw", 4.0), square_path("ccw", 4.0)
    assert [(p.x, p.y) for p in cw.waypoints] == [(0, 0), (4, 0), (4, -4), (0, -4), (0, 0)]
    assert [(p.x, p.y) for p in ccw.waypoints] == [(0, 0), (4, 0), (4, 4), (0, 4), (0, 0)]
    with pytest.raises(ValueError, match="direction"):
        square_path("up", 4.0)
    with pytest.raises(ValueError, match="runs"):
        UmbmarkSettings(runs=0)
    with pytest.raises(ValueError, match="correction must be one of exact, first-order"):
        UmbmarkSettings(correction="second-order")


def test_errors_are_taken_in_the_start_frame() -> None:
    # The same robot started at another pose gives the same errors.
    robot = KinematicRobot(params=_true_params(1.002, 1.01), geometry=GEOMETRY)
    start = Pose(3.0, -1.0, math.radians(30))

    def reset(direction: str, index: int) -> None:
        robot.pose = start

    record = drive_squares(robot, robot, reset, geometry=GEOMETRY, settings=UmbmarkSettings(runs=1))
    assert record.errors("cw")[0] == pytest.approx(TABLE[2][2], abs=1e-6)


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_without_slip_and_noise_umbmark_finds_the_plants_true_errors(surface: str) -> None:
    record = simulate_umbmark(surface, 0, robot_options=RobotOptions(ideal=True, slip=False))
    plant = SimulatedRobot(surface, 0).plant
    rho_right, rho_left = plant.loaded_radii
    nominal = plant.physics.geometry
    true_e_d = rho_right / rho_left
    scale = (rho_right + rho_left) / 2 / nominal.wheel_radius
    # Turning scales with (mean radius / wheel separation): E_b in UMBmark's sense.
    true_e_b = (plant.effective_wheel_separation / nominal.wheel_separation) / scale
    assert abs(record.result.e_d - true_e_d) <= 0.1 * abs(true_e_d - 1)
    assert abs(record.result.e_b - true_e_b) <= 0.1 * abs(true_e_b - 1)
    # The X80's wheels are larger than nominal; the measured legs tell by how much.
    assert record.result.leg_scale == pytest.approx(scale, abs=1e-3)


def _ratio(task: tuple[str, int]) -> float:
    surface, seed = task
    before = simulate_umbmark(surface, seed)
    after = simulate_umbmark(surface, seed, params=before.result.params)
    return before.result.e_max_syst / after.result.e_max_syst


def test_with_slip_and_noise_umbmark_shrinks_the_error_5x_on_every_floor() -> None:
    floors = ("carpet", "cement", "plywood")
    tasks = [(surface, seed) for surface in floors for seed in range(4)]
    ratios = parallel_map(_ratio, tasks)
    for i, surface in enumerate(floors):
        assert min(ratios[4 * i : 4 * i + 4]) >= 5.0, (surface, ratios[4 * i : 4 * i + 4])


def test_a_correction_with_the_wrong_sign_does_not_shrink_the_error() -> None:
    # Negative control for the 5x claim: the same procedure, its E_b applied the wrong way round.
    before = simulate_umbmark("cement", 0)
    p = before.result.params
    wrong = KinematicParams(p.alpha, p.beta, p.alpha * before.result.e_b, p.beta * before.result.e_b)
    after = simulate_umbmark("cement", 0, params=wrong)
    assert before.result.e_max_syst / after.result.e_max_syst < 5.0
