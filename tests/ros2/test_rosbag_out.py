"""A run record written as a rosbag2, read back with rosbags' AnyReader: every message against the record."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from rlsdrive import frames
from rlsdrive.report.timeline import poses_in_time
from rlsdrive.ros2.rosbag_out import PARAMS_LABEL, RosbagRangeError, write_rosbag
from rlsdrive.run.record import RunRecord
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.sim.surface_presets import get_surface
from tests.ros2.rosbag_reading import planar_pose, planar_transform, read_bag, same, stamp_ns

STORAGES = [("sqlite3", ".db3"), ("mcap", ".mcap")]


@pytest.fixture(scope="module")
def tracked() -> RunRecord:
    return simulate("pursuit-rls", get_surface("cement"), 1, robot_options=RobotOptions(plant="reference"))[0]


@pytest.fixture(scope="module")
def turn_and_go() -> RunRecord:
    return simulate("rls", get_surface("carpet"), 4, robot_options=RobotOptions(plant="reference"))[0]


def _start_ns(record: RunRecord) -> int:
    return round(frames.epoch_seconds(record.header.started_at) * 1e6) * 1000


@pytest.mark.parametrize(("storage", "suffix"), STORAGES)
def test_every_pose_reads_back_in_its_frame_at_its_time(
    tracked: RunRecord, tmp_path: Path, storage: str, suffix: str
) -> None:
    counts = write_rosbag(tracked, tmp_path / "bag", storage)
    topics, types, found = read_bag(tmp_path / "bag")
    assert found == suffix
    assert {t: len(m) for t, m in topics.items()} == counts
    assert types["/localizer/pose"] == "geometry_msgs/msg/PoseWithCovarianceStamped"
    assert types["/imu"] == "sensor_msgs/msg/Imu" and types["/odom"] == "nav_msgs/msg/Odometry"
    moments = poses_in_time(tracked)
    start = _start_ns(tracked)
    assert len(moments) > sum(len(s.track) for s in tracked.segments) > 100
    for topic in ("/localizer/pose", "/beacons/pose", "/imu", "/tf", "/odom", "/truth/pose"):
        assert len(topics[topic]) == len(moments), topic
    for (log_time, pose), moment in zip(topics["/localizer/pose"], moments, strict=True):
        assert log_time == stamp_ns(pose.header) == start + round(moment.time * 1e9)
        assert pose.header.frame_id == frames.MAP
        assert same(planar_pose(pose.pose.pose), moment.measured)
        assert pose.pose.covariance[0] == -1.0  # unknown
    for (_, truth), moment in zip(topics["/truth/pose"], moments, strict=True):
        assert truth.header.frame_id == frames.MAP and same(planar_pose(truth.pose), moment.true)
    for (_, imu), moment in zip(topics["/imu"], moments, strict=True):
        q = imu.orientation
        assert (
            abs(
                math.remainder(
                    frames.yaw_from_quaternion(q.x, q.y, q.z, q.w) - moment.measured.theta, math.tau
                )
            )
            < 1e-9
        )
        assert imu.orientation_covariance[8] == pytest.approx(
            tracked.header.config.localizer.ekf.heading_sigma**2
        )
        assert imu.angular_velocity_covariance[0] == -1.0 and imu.linear_acceleration_covariance[0] == -1.0
    for (_, beacon), moment in zip(topics["/beacons/pose"], moments, strict=True):
        assert (
            beacon.pose.pose.position.x == moment.measured.x
            and beacon.pose.pose.position.y == moment.measured.y
        )


@pytest.mark.parametrize(("storage", "suffix"), STORAGES)
def test_the_trackers_lookahead_point_and_rotating_flag_come_at_every_tick(
    tracked: RunRecord, tmp_path: Path, storage: str, suffix: str
) -> None:
    write_rosbag(tracked, tmp_path / "bag", storage)
    topics, types, _ = read_bag(tmp_path / "bag")
    assert types["/lookahead_point"] == "geometry_msgs/msg/PointStamped"
    assert types["/rotating"] == "std_msgs/msg/Bool"
    ticks = [t for s in tracked.segments for t in s.track]
    start = _start_ns(tracked)
    assert len(topics["/lookahead_point"]) == len(topics["/rotating"]) == len(ticks) > 100
    for (log_time, point), (_, flag), tick in zip(
        topics["/lookahead_point"], topics["/rotating"], ticks, strict=True
    ):
        assert tick.lookahead is not None
        assert log_time == stamp_ns(point.header) == start + round(tick.time * 1e9)
        assert point.header.frame_id == frames.MAP
        assert (point.point.x, point.point.y, point.point.z) == (tick.lookahead.x, tick.lookahead.y, 0.0)
        assert flag.data is tick.rotating


@pytest.mark.parametrize(("storage", "suffix"), STORAGES)
def test_the_tf_chain_composes_to_the_measured_pose(
    tracked: RunRecord, tmp_path: Path, storage: str, suffix: str
) -> None:
    write_rosbag(tracked, tmp_path / "bag", storage)
    topics, _, _ = read_bag(tmp_path / "bag")
    ((_, static),) = topics["/tf_static"]
    assert [(t.header.frame_id, t.child_frame_id) for t in static.transforms] == [
        (frames.BASE_LINK, frames.IMU_LINK)
    ]
    for (_, tf), (_, odom), moment in zip(
        topics["/tf"], topics["/odom"], poses_in_time(tracked), strict=True
    ):
        by_child = {t.child_frame_id: t for t in tf.transforms}
        assert by_child[frames.ODOM].header.frame_id == frames.MAP
        assert by_child[frames.BASE_LINK].header.frame_id == frames.ODOM
        assert by_child[frames.TRUTH].header.frame_id == frames.MAP
        chain = frames.compose(
            planar_transform(by_child[frames.ODOM]), planar_transform(by_child[frames.BASE_LINK])
        )
        assert same(chain, moment.measured)
        assert same(planar_transform(by_child[frames.TRUTH]), moment.true)
        assert odom.header.frame_id == frames.ODOM and odom.child_frame_id == frames.BASE_LINK
        assert planar_pose(odom.pose.pose) == pytest.approx(planar_transform(by_child[frames.BASE_LINK]))
        assert odom.pose.covariance[0] == -1.0 and odom.twist.covariance[0] == -1.0


def test_the_open_loop_odometry_is_the_commands_integrated(turn_and_go: RunRecord, tmp_path: Path) -> None:
    """A turn-and-go run: each segment's command, integrated with the nominal model, moves odom by the
    segment's nominal arc (V d, thetadot d), whatever the robot really did."""
    write_rosbag(turn_and_go, tmp_path / "bag")
    topics, _, _ = read_bag(tmp_path / "bag")
    start = _start_ns(turn_and_go)
    odom = {log_time: planar_pose(message.pose.pose) for log_time, message in topics["/odom"]}
    geometry = turn_and_go.header.geometry
    r, b = geometry.wheel_radius_right, geometry.wheel_separation
    for s in turn_and_go.segments:
        before, after = odom[start + round(s.t_start * 1e9)], odom[start + round(s.t_end * 1e9)]
        wheels, d = s.command.wheels, s.command.duration
        turned = r * (wheels.right - wheels.left) / b * d
        assert math.remainder(after[2] - before[2] - turned, math.tau) == pytest.approx(0.0, abs=1e-9)
        if abs(turned) < 1e-9:
            assert math.dist(after[:2], before[:2]) == pytest.approx(r * (wheels.right + wheels.left) / 2 * d)
    twists = [(t, m.twist.linear.x, m.twist.angular.z) for t, m in topics["/cmd_vel"]]
    assert twists[-1][1:] == (0.0, 0.0)  # stopped at the end
    assert all(m.header.frame_id == frames.BASE_LINK for _, m in topics["/cmd_vel"])


def test_estimates_and_true_parameters_carry_a_labelled_layout(
    turn_and_go: RunRecord, tmp_path: Path
) -> None:
    write_rosbag(turn_and_go, tmp_path / "bag", "mcap")
    topics, types, _ = read_bag(tmp_path / "bag")
    assert types["/estimate"] == "std_msgs/msg/Float64MultiArray"
    estimates = [s.estimate for s in turn_and_go.segments if s.estimate is not None]
    assert len(topics["/estimate"]) == len(estimates) > 0
    for (_, message), estimate in zip(topics["/estimate"], estimates, strict=True):
        assert [d.label for d in message.layout.dim] == [PARAMS_LABEL]
        assert list(message.data) == [estimate.alpha, estimate.beta, estimate.gamma, estimate.psi]
    assert len(topics["/truth/params"]) == len(turn_and_go.segments)


def test_a_localizer_that_filters_gives_no_sensor_topics(turn_and_go: RunRecord, tmp_path: Path) -> None:
    config = turn_and_go.header.config.updated(localization="ekf")
    record = RunRecord(
        replace(turn_and_go.header, config=config), turn_and_go.waypoints, turn_and_go.segments
    )
    write_rosbag(record, tmp_path / "bag")
    topics, _, _ = read_bag(tmp_path / "bag")
    assert "/beacons/pose" not in topics and "/imu" not in topics and topics["/localizer/pose"]


def test_a_time_no_stamp_holds_is_refused_before_anything_is_written(
    turn_and_go: RunRecord, tmp_path: Path
) -> None:
    record = RunRecord(
        replace(turn_and_go.header, started_at="2106-02-08T00:00:00+00:00"), turn_and_go.waypoints, ()
    )
    with pytest.raises(RosbagRangeError, match="started_at"):
        write_rosbag(record, tmp_path / "bag")
    assert not (tmp_path / "bag").exists() and list(tmp_path.iterdir()) == []


def test_a_folder_in_the_way_is_refused_and_an_empty_one_taken(
    turn_and_go: RunRecord, tmp_path: Path
) -> None:
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    with pytest.raises(ValueError, match="not empty"):
        write_rosbag(turn_and_go, tmp_path / "full")
    (tmp_path / "empty").mkdir()
    write_rosbag(turn_and_go, tmp_path / "empty")
    assert (tmp_path / "empty" / "metadata.yaml").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "full"]  # no scratch folder left
