"""A run record as an MCAP file that Foxglove opens (docs/dashboard.md, "MCAP").

Written with Foxglove's own SDK (`foxglove-sdk`): it carries the well-known
schemas (``foxglove.PoseInFrame``, ``foxglove.SceneUpdate``, ``foxglove.Log``)
as typed Python messages and encodes them as Foxglove expects, so no schema is
written here by hand; the numbers without a well-known schema (wheel
commands, estimates, errors) go on JSON channels with their JSON Schema. The
`mcap` library reads the files back in the tests.

Frames are REP 105's, as in the rosbag2 export (`rlsdrive.frames`, docs/ros2-export.md): the poses
and the scene are in ``map``; ``/tf`` carries ``map -> odom``, ``odom -> base_link`` (the commands
integrated with the nominal model, `rlsdrive.report.timeline`: the record keeps no encoder reading)
and, in simulation, ``map -> truth``. Log times = the record's start time + run time.

========================  =======================  ==============================================
topic                     schema                   one message
========================  =======================  ==============================================
``/pose/measured``        foxglove.PoseInFrame     every waypoint and segment end (measured)
``/pose/true``            foxglove.PoseInFrame     the same, true (simulation)
``/scene``                foxglove.SceneUpdate     the path at the start; the trajectories so far
                                                   (``trajectory/measured``, ``trajectory/true``)
                                                   at every segment end
``/wheels/command``       JSON                     every segment's start: right, left (rad/s), s
``/estimate``             JSON                     every applied update: alpha..psi
``/params/true``          JSON                     every segment end (simulation)
``/errors``               JSON                     every waypoint 1..l: position (m), heading (deg)
``/log``                  foxglove.Log             every segment (kind, target, update) and the end
``/tf``                   foxglove.FrameTransforms every pose of the record (waypoints, segment
                                                   starts and ends, tracking ticks)
``/track/measured``       foxglove.PoseInFrame     every tracking tick (20 Hz): the localizer's pose
``/track/true``           foxglove.PoseInFrame     the same, true (simulation)
``/lookahead_point``      foxglove.Point3InFrame   every tracking tick with one: the tracker's
                                                   lookahead point (pursuit's carrot; Nav2's
                                                   topic name)
``/rotating``             JSON                     every tracking tick: whether the tracker
                                                   turned on the spot
========================  =======================  ==============================================

A record whose times fall outside what MCAP holds (ns since 1970, a stamp's
seconds in 32 bits: up to 2106-02-07) is refused before anything is written
(`McapRangeError`, naming the field): a ``started_at`` in year 1 or 9999, a
time of 1e300 s.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

import foxglove
from foxglove.channels import (
    FrameTransformsChannel,
    LogChannel,
    Point3InFrameChannel,
    PoseInFrameChannel,
    SceneUpdateChannel,
)
from foxglove.messages import (
    Color,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    Log,
    LogLevel,
    Point3,
    Point3InFrame,
    PoseInFrame,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    Timestamp,
    Vector3,
)
from foxglove.messages import Pose as FoxglovePose

from rlsdrive import checks, frames
from rlsdrive.analysis.metrics import pose_error
from rlsdrive.datatypes import Pose
from rlsdrive.paths import reference_poses
from rlsdrive.report.timeline import Planar, commanded_twists, open_loop_odometry, poses_in_time
from rlsdrive.run.record import RunRecord

__all__ = ["FRAME", "JSON_SCHEMAS", "TOPICS", "TRACK_TOPICS", "McapRangeError", "write_mcap"]

FRAME = frames.MAP
"""The frame every pose and scene entity is in: REP 105's ``map``, the path's (x, y) plane, z up."""

_NUMBER = {"type": "number"}
JSON_SCHEMAS: dict[str, dict[str, Any]] = {
    "/wheels/command": {
        "title": "rlsdrive.WheelCommand",
        "type": "object",
        "properties": {
            "segment": {"type": "integer"},
            "right": _NUMBER,
            "left": _NUMBER,
            "duration": _NUMBER,
        },
    },
    "/estimate": {
        "title": "rlsdrive.Estimate",
        "type": "object",
        "properties": {"alpha": _NUMBER, "beta": _NUMBER, "gamma": _NUMBER, "psi": _NUMBER},
    },
    "/params/true": {
        "title": "rlsdrive.TrueParams",
        "type": "object",
        "properties": {"alpha": _NUMBER, "beta": _NUMBER, "gamma": _NUMBER, "psi": _NUMBER},
    },
    frames.Topic.ROTATING.value: {
        "title": "rlsdrive.Rotating",
        "type": "object",
        "properties": {"rotating": {"type": "boolean"}},
    },
    "/errors": {
        "title": "rlsdrive.WaypointErrors",
        "type": "object",
        "properties": {
            "waypoint": {"type": "integer"},
            "position_m": _NUMBER,
            "heading_deg": _NUMBER,
            "true_position_m": _NUMBER,
            "true_heading_deg": _NUMBER,
        },
    },
}
"""The JSON channels' schemas (units: rad/s, s, m, deg; the parameters have none)."""

TRACK_TOPICS = (
    "/track/measured",
    "/track/true",
    frames.Topic.LOOKAHEAD_POINT.value,
    frames.Topic.ROTATING.value,
)
"""The topics of the tracking ticks: none in a turn-and-go run's file (no ``/lookahead_point`` in an
MPC's: it has no carrot)."""

TOPICS = tuple(
    dict.fromkeys(("/pose/measured", "/pose/true", "/scene", "/log", "/tf", *TRACK_TOPICS, *JSON_SCHEMAS))
)

_PATH_COLOR = Color(r=0.5, g=0.5, b=0.5, a=1.0)
_TRAJECTORY_COLORS = {
    "measured": Color(r=0.12, g=0.47, b=0.71, a=1.0),
    "true": Color(r=0.84, g=0.15, b=0.16, a=1.0),
}


_END_NS = 2**32 * 1_000_000_000
"""The first log time past what a file holds: a stamp's seconds are 32 bits (2106-02-07)."""


class McapRangeError(ValueError):
    """A record whose times MCAP cannot hold; the message names the field."""


def _stamp(ns: int) -> Timestamp:
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


def _pose(pose: Pose) -> FoxglovePose:
    # A yaw theta about z as a unit quaternion: (0, 0, sin(theta / 2), cos(theta / 2)).
    return FoxglovePose(
        position=Vector3(x=pose.x, y=pose.y, z=0.0),
        orientation=Quaternion(x=0.0, y=0.0, z=math.sin(pose.theta / 2.0), w=math.cos(pose.theta / 2.0)),
    )


def _point(pose: Pose) -> Point3:
    return Point3(x=pose.x, y=pose.y, z=0.0)


def _line(entity: str, ns: int, points: list[Point3], color: Color) -> SceneEntity:
    return SceneEntity(
        timestamp=_stamp(ns),
        frame_id=FRAME,
        id=entity,
        lines=[LinePrimitive(thickness=0.02, points=points, color=color)],
    )


@dataclass(frozen=True, slots=True)
class _Message:
    topic: str
    log_time: int
    message: Any


def _log_time(message: _Message) -> int:
    return message.log_time


def _start_ns(record: RunRecord) -> int:
    """Return the record's start as ns since the epoch (its header's ``started_at``; 0 if no ISO 8601 time).

    Raises
    ------
    McapRangeError
        A time before 1970 or past 2106 (year 1, year 9999).
    """
    started_at = record.header.started_at
    try:
        moment = datetime.fromisoformat(started_at)
    except ValueError:
        return 0
    try:
        start = int(moment.timestamp()) * 1_000_000_000
    except (ValueError, OverflowError, OSError):  # beyond the platform's time (year 1, naive)
        start = -1
    if not 0 <= start < _END_NS:
        raise McapRangeError(
            f"started_at {checks.shown(started_at)} is outside the times MCAP holds (1970 to 2106)"
        )
    return start


def _check_times(record: RunRecord, start: int) -> None:
    """Refuse a record with a time (s after its start) that falls outside the times MCAP holds."""
    times = [(f"waypoint {w.index}'s time", w.time) for w in record.waypoints]
    for s in record.segments:
        times += [(f"segment {s.index}'s t_start", s.t_start), (f"segment {s.index}'s t_end", s.t_end)]
        times += [(f"a tracking tick of segment {s.index}", k.time) for k in s.track]
    for where, t in times:
        offset = t * 1e9
        if not (math.isfinite(offset) and 0 <= start + round(offset) < _END_NS):
            raise McapRangeError(
                f"{where}, {t!r} s after started_at {checks.shown(record.header.started_at)}, "
                "is outside the times MCAP holds (1970 to 2106)"
            )


def _messages(record: RunRecord, start: int) -> Iterator[_Message]:
    """Every message of the file, in time order within each topic (times from `start`, ns)."""

    def ns(t: float) -> int:
        return start + round(t * 1e9)

    references = reference_poses(record.header.path)
    path_points = [_point(p) for p in references]
    yield _Message(
        "/scene", ns(0.0), SceneUpdate(entities=[_line("path", ns(0.0), path_points, _PATH_COLOR)])
    )
    # The trajectories so far, each point made once: every /scene message holds them all, and making
    # its points afresh for each made a record of n segments take n^2 / 2 points (52 s for 4,480).
    measured: list[Point3] = []
    true: list[Point3] = []
    events = sorted(
        [(w.time, 0, i) for i, w in enumerate(record.waypoints)]
        + [(s.t_end, 1, i) for i, s in enumerate(record.segments)]
    )
    for t, kind, i in events:
        stamp = _stamp(ns(t))
        if kind == 0:
            w = record.waypoints[i]
            poses = [("measured", w.measured), ("true", w.true)]
            if w.index >= 1:
                position, heading = pose_error(w.measured, references[w.index])
                errors: dict[str, Any] = {
                    "waypoint": w.index,
                    "position_m": position,
                    "heading_deg": math.degrees(heading),
                }
                if w.true is not None:
                    true_position, true_heading = pose_error(w.true, references[w.index])
                    errors |= {
                        "true_position_m": true_position,
                        "true_heading_deg": math.degrees(true_heading),
                    }
                yield _Message("/errors", ns(t), errors)
        else:
            s = record.segments[i]
            yield _Message(
                "/wheels/command",
                ns(s.t_start),
                {
                    "segment": s.index,
                    "right": s.command.wheels.right,
                    "left": s.command.wheels.left,
                    "duration": s.command.duration,
                },
            )
            poses = [("measured", s.after), ("true", s.true_after)]
            if s.estimate is not None:
                yield _Message("/estimate", ns(t), s.estimate.to_dict())
            if s.true_params is not None:
                yield _Message("/params/true", ns(t), s.true_params.to_dict())
            text = f"segment {s.index}: {s.kind} towards waypoint {s.target}, update {s.update}"
            yield _Message(
                "/log", ns(t), Log(timestamp=stamp, level=LogLevel.Info, message=text, name="rlsdrive")
            )
        for which, pose in poses:
            if pose is not None:
                yield _Message(
                    f"/pose/{which}", ns(t), PoseInFrame(timestamp=stamp, frame_id=FRAME, pose=_pose(pose))
                )
                (measured if which == "measured" else true).append(_point(pose))
        if kind == 1:
            lines = [
                _line(f"trajectory/{which}", ns(t), trace, _TRAJECTORY_COLORS[which])
                for which, trace in (("measured", measured), ("true", true))
                if trace
            ]
            yield _Message("/scene", ns(t), SceneUpdate(entities=lines))
    end = ns(record.segments[-1].t_end if record.segments else 0.0)
    level = LogLevel.Info if record.end == "completed" else LogLevel.Error
    yield _Message(
        "/log",
        end,
        Log(timestamp=_stamp(end), level=level, message=f"run ended: {record.end}", name="rlsdrive"),
    )


def _transform(ns: int, parent: str, child: str, pose: Planar) -> FrameTransform:
    return FrameTransform(
        timestamp=_stamp(ns),
        parent_frame_id=parent,
        child_frame_id=child,
        translation=Vector3(x=pose[0], y=pose[1], z=0.0),
        rotation=Quaternion(**dict(zip("xyzw", frames.quaternion_from_yaw(pose[2]), strict=True))),
    )


def _frames(record: RunRecord, start: int) -> Iterator[_Message]:
    """Yield ``/tf`` at every pose of the record (REP 105's tree), and the tracking ticks' poses."""
    moments = poses_in_time(record)
    for moment, odom in zip(moments, open_loop_odometry(moments, commanded_twists(record)), strict=True):
        ns = start + round(moment.time * 1e9)
        measured = (moment.measured.x, moment.measured.y, moment.measured.theta)
        transforms = [
            _transform(ns, frames.MAP, frames.ODOM, frames.compose(measured, frames.inverse(odom))),
            _transform(ns, frames.ODOM, frames.BASE_LINK, odom),
        ]
        if moment.true is not None:
            true = moment.true
            transforms.append(_transform(ns, frames.MAP, frames.TRUTH, (true.x, true.y, true.theta)))
        yield _Message("/tf", ns, FrameTransforms(transforms=transforms))
    for s in record.segments:
        for tick in s.track:
            ns = start + round(tick.time * 1e9)
            for which, pose in (("measured", tick.measured), ("true", tick.true)):
                if pose is not None:
                    message = PoseInFrame(timestamp=_stamp(ns), frame_id=FRAME, pose=_pose(pose))
                    yield _Message(f"/track/{which}", ns, message)
            if tick.lookahead is not None:
                point = Point3(x=tick.lookahead.x, y=tick.lookahead.y, z=0.0)
                carrot = Point3InFrame(timestamp=_stamp(ns), frame_id=FRAME, point=point)
                yield _Message(frames.Topic.LOOKAHEAD_POINT, ns, carrot)
            yield _Message(frames.Topic.ROTATING, ns, {"rotating": tick.rotating})


def write_mcap(record: RunRecord, file: Path) -> None:
    """Write `record` to `file` as MCAP (the topics of this module's docstring), replacing it.

    Raises
    ------
    McapRangeError
        Before anything is written: a time of the record MCAP cannot hold.
    """
    start = _start_ns(record)
    _check_times(record, start)
    context = foxglove.Context()
    with foxglove.open_mcap(file, allow_overwrite=True, context=context):
        channels: dict[str, Any] = {
            "/pose/measured": PoseInFrameChannel("/pose/measured", context=context),
            "/pose/true": PoseInFrameChannel("/pose/true", context=context),
            "/scene": SceneUpdateChannel("/scene", context=context),
            "/log": LogChannel("/log", context=context),
            "/tf": FrameTransformsChannel("/tf", context=context),
            "/track/measured": PoseInFrameChannel("/track/measured", context=context),
            "/track/true": PoseInFrameChannel("/track/true", context=context),
            frames.Topic.LOOKAHEAD_POINT: Point3InFrameChannel(frames.Topic.LOOKAHEAD_POINT, context=context),
        }
        channels |= {
            topic: foxglove.Channel(topic, schema=schema, context=context)
            for topic, schema in JSON_SCHEMAS.items()
        }
        for message in heapq.merge(_messages(record, start), _frames(record, start), key=_log_time):
            channels[message.topic].log(message.message, log_time=message.log_time)
