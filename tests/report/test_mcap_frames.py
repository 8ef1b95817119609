"""The MCAP export's REP 105 frames (/tf) and tracking ticks, read back with the mcap reader."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from rlsdrive import frames
from rlsdrive.report.mcap import write_mcap
from rlsdrive.run.record import RunRecord
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.sim.surface_presets import get_surface
from tests.report.test_mcap import _read


@pytest.fixture(scope="module")
def tracked() -> RunRecord:
    return simulate("pursuit-rls", get_surface("cement"), 2, robot_options=RobotOptions(plant="reference"))[0]


def _planar(transform: Any) -> tuple[float, float, float]:
    q = transform.rotation
    return (transform.translation.x, transform.translation.y, frames.yaw_from_quaternion(q.x, q.y, q.z, q.w))


def _same(a: tuple[float, float, float], b: Any) -> bool:
    return (
        abs(a[0] - b.x) < 1e-9
        and abs(a[1] - b.y) < 1e-9
        and abs(math.remainder(a[2] - b.theta, math.tau)) < 1e-9
    )


def test_the_tracking_ticks_are_exported_one_message_each(tracked: RunRecord, tmp_path: Path) -> None:
    file = tmp_path / "run.mcap"
    write_mcap(tracked, file)
    topics = _read(file)
    ticks = [k for s in tracked.segments for k in s.track]
    assert len(ticks) > 100  # 20 Hz along the whole path
    for topic, which in (("/track/measured", "measured"), ("/track/true", "true")):
        got = topics[topic]
        assert len(got) == len(ticks)
        for (_, schema, message), tick in zip(got, ticks, strict=True):
            assert schema == "foxglove.PoseInFrame" and message.frame_id == frames.MAP
            pose = message.pose
            planar = (
                pose.position.x,
                pose.position.y,
                2.0 * math.atan2(pose.orientation.z, pose.orientation.w),
            )
            assert _same(planar, getattr(tick, which))


def test_the_lookahead_point_and_rotating_flag_are_exported_at_every_tick(
    tracked: RunRecord, tmp_path: Path
) -> None:
    file = tmp_path / "run.mcap"
    write_mcap(tracked, file)
    topics = _read(file)
    ticks = [k for s in tracked.segments for k in s.track]
    start = topics["/scene"][0][0]
    assert len(topics["/lookahead_point"]) == len(topics["/rotating"]) == len(ticks) > 100
    for (log_time, schema, point), (_, _, flag), tick in zip(
        topics["/lookahead_point"], topics["/rotating"], ticks, strict=True
    ):
        assert tick.lookahead is not None and log_time == start + round(tick.time * 1e9)
        assert schema == "foxglove.Point3InFrame" and point.frame_id == frames.MAP
        assert (point.point.x, point.point.y) == (tick.lookahead.x, tick.lookahead.y)
        assert flag == {"rotating": tick.rotating}


def test_the_tf_chain_composes_to_the_measured_pose_and_holds_the_truth(
    tracked: RunRecord, tmp_path: Path
) -> None:
    file = tmp_path / "run.mcap"
    write_mcap(tracked, file)
    tf = _read(file)["/tf"]
    ticks = {k.time: k for s in tracked.segments for k in s.track}
    start = tf[0][0] - round(tracked.waypoints[0].time * 1e9)
    seen = 0
    for log_time, schema, message in tf:
        assert schema == "foxglove.FrameTransforms"
        by_child = {t.child_frame_id: t for t in message.transforms}
        assert by_child[frames.ODOM].parent_frame_id == frames.MAP
        assert by_child[frames.BASE_LINK].parent_frame_id == frames.ODOM
        assert by_child[frames.TRUTH].parent_frame_id == frames.MAP
        composed = frames.compose(_planar(by_child[frames.ODOM]), _planar(by_child[frames.BASE_LINK]))
        t = (log_time - start) / 1e9
        tick = ticks.get(min(ticks, key=lambda k: abs(k - t)))
        if tick is not None and abs(tick.time - t) < 1e-6:
            assert _same(composed, tick.measured)
            assert _same(_planar(by_child[frames.TRUTH]), tick.true)
            seen += 1
    assert seen == len(ticks)
    first = tf[0][2].transforms
    odom = next(t for t in first if t.child_frame_id == frames.BASE_LINK)
    assert _planar(odom) == (0.0, 0.0, 0.0)  # the odometry starts at odom's origin
