import math
import threading

import numpy as np
import pytest

from rlsdrive.datatypes import DriveCommand, Pose, WheelSpeeds
from rlsdrive.ports import DriveBase, HaltedError, PoseSensor, TruthSource, VelocityDrive
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.sim import SimulatedRobot, surface_names
from rlsdrive.sim.sensor_models import SENSORS
from rlsdrive.sim.surface_presets import get_surface
from tests.waiting import PATIENCE, wait_for


def test_simulated_robot_implements_the_ports() -> None:
    robot = SimulatedRobot("carpet", 0)
    assert isinstance(robot, DriveBase)
    assert isinstance(robot, PoseSensor)
    assert isinstance(robot, TruthSource)


def test_presets_exist() -> None:
    assert {"carpet", "cement", "plywood", "ice", "gravel", "sand"} <= set(surface_names())
    with pytest.raises(ValueError, match="unknown surface 'lava'"):
        SimulatedRobot("lava", 0)


def test_same_seed_same_run_bit_for_bit() -> None:
    a, _ = simulate("rls", get_surface("plywood"), 11)
    b, _ = simulate("rls", get_surface("plywood"), 11)
    assert list(a.to_lines())[1:] == list(b.to_lines())[1:]  # all but the wall-clock start time


def test_different_seeds_differ() -> None:
    a, _ = simulate("open-loop", get_surface("plywood"), 1)
    b, _ = simulate("open-loop", get_surface("plywood"), 2)
    assert a.waypoints[-1].true != b.waypoints[-1].true


def test_drive_blocks_until_the_robot_is_at_rest() -> None:
    robot = SimulatedRobot("cement", 0)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 1.0))
    assert robot.plant.at_rest
    assert robot.now() > 1.0
    assert robot.true_pose().x == pytest.approx(0.5, rel=0.1)


def test_position_and_heading_noise_have_the_configured_spread() -> None:
    xs, headings = [], []
    for seed in range(300):
        robot = SimulatedRobot("carpet", seed, start=Pose(0.0, 0.0, 0.0))
        robot.plant.wait(1.0)
        pose = robot.read_pose()
        xs.append(pose.x)
        headings.append(pose.theta)
    sd_position = math.hypot(SENSORS.position_noise, SENSORS.position_bias)
    assert np.std(xs) == pytest.approx(sd_position, rel=0.2)
    sd_heading = math.sqrt(
        SENSORS.heading_noise**2 + SENSORS.heading_bias**2 + SENSORS.heading_deviation**2 / 2
    )
    assert np.std(headings) == pytest.approx(sd_heading, rel=0.2)


def test_repeated_reads_of_one_sample_agree() -> None:
    robot = SimulatedRobot("carpet", 5)
    robot.plant.wait(1.0)
    assert robot.read_pose() == robot.read_pose()


def test_positioning_latency_reports_where_the_robot_was() -> None:
    robot = SimulatedRobot("cement", 0, ideal=False)
    robot.plant.hold(WheelSpeeds(6.0, 6.0), 2.0)  # still moving at ~0.5 m/s
    measured = robot.read_pose().x
    assert measured < robot.true_pose().x - 0.5 * SENSORS.position_latency * 0.5


def test_ideal_sensors_read_the_truth() -> None:
    robot = SimulatedRobot("plywood", 3, ideal=True)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 5.0), 1.0))
    robot.plant.wait(1.0)
    measured, true = robot.read_pose(), robot.true_pose()
    assert (measured.x, measured.y, measured.theta) == pytest.approx((true.x, true.y, true.theta), abs=1e-12)


def test_dithering_keeps_the_mean_wheel_speed_between_counts() -> None:
    # 0.2 m/s is 291.7 counts/s: the driver alternates 291 and 292.
    from rlsdrive.datatypes import X80PRO

    robot = SimulatedRobot("cement", 0, ideal=True, slip=False)
    speed = 0.2 / X80PRO.wheel_radius
    robot.drive(DriveCommand(WheelSpeeds(speed, speed), 10.0))
    rho = sum(robot.plant.loaded_radii) / 2
    assert robot.true_pose().x == pytest.approx(speed * rho * 10.0, rel=2e-4)
    one_count = 2 * math.pi / 756 / speed
    assert one_count > 3e-3  # a whole count would be 0.34 %, far more than the tolerance


def test_placing_the_robot_refreshes_the_sensors() -> None:
    robot = SimulatedRobot("cement", 1)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 2.0))
    robot.place(Pose(0.0, 0.0, 0.0))
    assert robot.read_pose().x == pytest.approx(0.0, abs=0.05)


def test_rigid_tyres_do_not_slip() -> None:
    robot = SimulatedRobot("plywood", 0, ideal=True, slip=False)
    robot.drive(DriveCommand(WheelSpeeds(5.0, -5.0), 0.5))
    rho_r, rho_l = robot.plant.loaded_radii
    expected = (rho_r + rho_l) / 2 * 5.0 * 2 / robot.plant.effective_wheel_separation * 0.5
    assert robot.true_pose().theta == pytest.approx(expected, rel=5e-3)


def test_encoders_count_wheel_rotation_whatever_the_floor_does() -> None:
    from rlsdrive.datatypes import DriveCommand, WheelSpeeds
    from rlsdrive.ports import WheelOdometry

    turned, travelled = {}, {}
    for floor in ("carpet", "ice"):
        robot = SimulatedRobot(floor, 0, ideal=True)
        assert isinstance(robot, WheelOdometry)
        start = robot.read_encoders()
        robot.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 2.0))
        end = robot.read_encoders()
        quantum = 2 * math.pi / robot.physics.encoder_counts
        counts = (end.right - start.right) / quantum
        assert counts == pytest.approx(round(counts), abs=1e-9)  # whole counts
        assert end.time > start.time
        turned[floor] = (end.right - start.right, end.left - start.left)
        travelled[floor] = robot.true_pose().x
    # Ten radians commanded (5 rad/s for 2 s; the motor's lag loses at the start what it gives at the stop).
    assert turned["carpet"][0] == pytest.approx(10.0, abs=0.1)
    # The encoders see the same on both floors (slip is invisible to them), the ground does not.
    assert turned["ice"] == pytest.approx(turned["carpet"], abs=2 * quantum)
    seen = max(abs(a - b) for a, b in zip(turned["ice"], turned["carpet"], strict=True)) * 0.0855
    assert abs(travelled["ice"] - travelled["carpet"]) > 0.005 > 3 * seen


def test_white_sensors_read_independent_errors_of_2_cm_and_2_deg() -> None:
    from rlsdrive.sim.sensor_models import SENSOR_MODELS

    robot = SimulatedRobot("cement", 4, sensors=SENSOR_MODELS["white"])
    truth = robot.true_pose()
    readings = []
    for _ in range(400):
        robot.plant.wait(0.25)  # several position periods apart: independent samples
        readings.append(robot.read_pose())
    xs = np.array([r.x - truth.x for r in readings])
    headings = np.array([r.theta - truth.theta for r in readings])
    assert np.std(xs) == pytest.approx(0.02, rel=0.15)
    assert abs(np.mean(xs)) < 0.004  # no bias: the mean of 400 is within 2 of its standard errors
    assert np.degrees(np.std(headings)) == pytest.approx(2.0, rel=0.15)
    assert abs(np.corrcoef(xs[:-1], xs[1:])[0, 1]) < 0.15  # white
    # The thesis model, by contrast, is mostly a smooth bias: the same spot reads nearly the same.
    thesis = SimulatedRobot("cement", 4)
    again = []
    for _ in range(100):
        thesis.plant.wait(0.25)
        again.append(thesis.read_pose().x)
    assert np.std(again) < 0.006


def test_in_a_dropout_zone_no_position_arrives_and_the_last_one_stays() -> None:
    from rlsdrive.sim.sensor_models import SENSOR_MODELS

    robot = SimulatedRobot("cement", 1, sensors=SENSOR_MODELS["dropouts"], ideal=False)
    robot.plant.wait(1.0)
    outside = robot.read_pose()
    robot.place(Pose(2.0, 1.5, 0.0))  # in the zone (x = 2 m, y from 0.4 to 2.6 m)
    assert (robot.read_pose().x, robot.read_pose().y) == (outside.x, outside.y)
    robot.plant.wait(2.0)
    assert (robot.read_pose().x, robot.read_pose().y) == (outside.x, outside.y)  # stale, not lost
    robot.place(Pose(2.0, 3.0, 0.0))  # out again: the beacons see it
    assert robot.read_pose().y == pytest.approx(3.0, abs=0.05)
    # Negative control: the same moves with the thesis sensors read where the robot is.
    seen = SimulatedRobot("cement", 1)
    seen.place(Pose(2.0, 1.5, 0.0))
    assert seen.read_pose().y == pytest.approx(1.5, abs=0.05)


def test_holding_in_slices_drives_the_same_as_one_command() -> None:
    # The count dither carries over between holds of the same speeds: 0.05 s slices are the driver's
    # own 20 Hz re-sends, so the trajectory is the one command's, bit for bit.
    command = DriveCommand(WheelSpeeds(5.37, 5.11), 2.0)
    whole, sliced = SimulatedRobot("cement", 4), SimulatedRobot("cement", 4)
    whole.drive(command)
    for _ in range(40):
        sliced.hold(DriveCommand(command.wheels, 0.05))
    assert not sliced.plant.at_rest  # still rolling between slices
    sliced.come_to_rest()
    assert sliced.true_pose() == whole.true_pose()
    assert sliced.read_encoders() == whole.read_encoders()


@pytest.mark.parametrize("plant", ["compiled", "reference"])
def test_a_watched_robot_drives_as_an_unwatched_one(plant: str) -> None:
    """Unwatched (no `on_slice`), a second of slices goes to the plant at once; watched, one slice a
    call, the hook between them: the same trajectory, bit for bit, on either plant (and the hook is
    called once a slice)."""
    calls: list[float] = []
    watched = SimulatedRobot("ice", 6, plant=plant, on_slice=lambda robot: calls.append(robot.now()))
    unwatched = SimulatedRobot("ice", 6, plant=plant)
    for robot in (watched, unwatched):
        robot.drive(DriveCommand(WheelSpeeds(7.3, 6.1), 2.47))
        robot.drive(DriveCommand(WheelSpeeds(-4.0, 4.2), 0.83))
    assert watched.plant.times == unwatched.plant.times
    assert (watched.plant.xs, watched.plant.thetas) == (unwatched.plant.xs, unwatched.plant.thetas)
    assert len(calls) >= (2.47 + 0.83) * 20  # a 20 Hz re-send each, and the stops' dwell


def _long_drive() -> DriveCommand:
    return DriveCommand(WheelSpeeds(6.0, 6.0), 5.0)


def test_a_halt_stops_the_wheels_within_one_slice_and_latches() -> None:
    """Halted at a known simulated time (from the slice hook, as a dashboard's Stop lands), the wheels
    are commanded to zero at the next slice, the robot comes to rest, and only `rearm` lets it drive."""
    asked: list[float] = []

    def stop_after_one_second(robot: SimulatedRobot) -> None:
        if robot.now() >= 1.0 and not asked:
            asked.append(robot.now())
            robot.halt("operator stop")

    robot = SimulatedRobot("cement", 3, on_slice=stop_after_one_second)
    with pytest.raises(HaltedError, match="operator stop"):
        robot.drive(_long_drive())
    assert robot.halted_at is not None
    assert 0.0 <= robot.halted_at - asked[0] <= 1.0 / 20.0 + 1e-9  # one re-send at 20 Hz
    robot.stop()  # the runner's `finally`
    assert robot.plant.at_rest
    x = robot.true_pose().x
    with pytest.raises(HaltedError):
        robot.drive(_long_drive())
    with pytest.raises(HaltedError):
        robot.sleep(1.0)
    assert robot.true_pose().x == x  # latched: nothing moved
    robot.rearm()
    robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 0.5))
    assert robot.true_pose().x > x + 0.1


def test_a_halt_from_another_thread_stops_a_drive() -> None:
    robot = SimulatedRobot("carpet", 1)
    errors: list[BaseException] = []

    def drive() -> None:
        try:
            robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 1e4))  # hours of simulated time
        except HaltedError as error:
            errors.append(error)

    thread = threading.Thread(target=drive)
    thread.start()
    wait_for(lambda: robot.now() > 0.0, "the drive under way")
    robot.halt("from the web server")
    thread.join(PATIENCE)
    assert not thread.is_alive() and len(errors) == 1
    assert robot.halted_at is not None and robot.halted_at < 1e4


def test_reading_the_monitor_changes_no_run() -> None:
    """A display reads its own listener at every slice: the run is the same, bit for bit. Negative
    control: the same reads through the run's own sensor change the run."""
    plain = simulate("rls", get_surface("plywood"), 5)[0]
    seen: list[Pose] = []
    watched = simulate(
        "rls",
        get_surface("plywood"),
        5,
        robot_options=RobotOptions(on_slice=lambda r: seen.append(r.read_monitor())),
    )[0]
    assert list(watched.to_lines())[1:] == list(plain.to_lines())[1:]
    assert len(seen) > 100
    true_final = plain.waypoints[-1].true
    assert true_final is not None
    assert math.hypot(seen[-1].x - true_final.x, seen[-1].y - true_final.y) < 0.1  # a reading of the robot
    intrusive = simulate(
        "rls", get_surface("plywood"), 5, robot_options=RobotOptions(on_slice=lambda r: r.read_pose())
    )[0]
    assert list(intrusive.to_lines())[1:] != list(plain.to_lines())[1:]


def test_a_halt_while_standing_still_is_immediate() -> None:
    """No speed commanded (between moves): the halt's time is now, and the next move is refused
    before it starts. Negative control: a robot mid-hold (steered legs) is not already stopped."""
    robot = SimulatedRobot("cement", 2)
    robot.drive(DriveCommand(WheelSpeeds(6.0, 6.0), 0.5))
    robot.halt("operator stop")
    assert robot.halted_at == robot.now()
    x = robot.true_pose().x
    with pytest.raises(HaltedError):
        robot.hold(DriveCommand(WheelSpeeds(6.0, 6.0), 0.5))
    assert robot.true_pose().x == x
    moving = SimulatedRobot("cement", 2)
    moving.hold(DriveCommand(WheelSpeeds(6.0, 6.0), 0.5))  # returns with the wheels turning
    moving.halt("operator stop")
    assert moving.halted_at is None
    with pytest.raises(HaltedError):
        moving.hold(DriveCommand(WheelSpeeds(6.0, 6.0), 0.5))
    assert moving.halted_at == pytest.approx(0.5, abs=1e-9)  # zeroed where the hold had left it
    assert moving.plant.at_rest


def test_streamed_speeds_drive_the_plant_while_the_clock_sleeps_as_hold_does() -> None:
    """`set_wheels` then `sleep` is `hold` of the same speeds, bit for bit (the same dithered slices),
    tick after tick; after `stop` the clock's sleeps leave the robot standing."""
    streamed, held = SimulatedRobot("cement", 3), SimulatedRobot("cement", 3)
    assert isinstance(streamed, VelocityDrive)
    for right, left in ((5.0, 4.0), (5.0, 4.0), (3.3, 6.1)):
        streamed.set_wheels(WheelSpeeds(right, left))
        streamed.sleep(0.05)
        held.hold(DriveCommand(WheelSpeeds(right, left), 0.05))
    assert streamed.true_pose() == held.true_pose() and streamed.true_pose().x > 0.0
    streamed.stop()
    at_rest = streamed.true_pose()
    streamed.sleep(1.0)
    assert streamed.true_pose() == at_rest


def test_a_halt_stops_a_stream_and_latches() -> None:
    robot = SimulatedRobot("cement", 0)
    robot.set_wheels(WheelSpeeds(6.0, 6.0))
    robot.sleep(0.5)
    robot.halt("operator")
    with pytest.raises(HaltedError, match="operator"):
        robot.sleep(0.05)
    assert robot.plant.at_rest
    with pytest.raises(HaltedError):
        robot.set_wheels(WheelSpeeds(1.0, 1.0))
    robot.rearm()
    stopped = robot.true_pose()
    robot.sleep(0.5)  # the stream ended with the halt: re-arming does not restart it
    assert robot.true_pose() == stopped
