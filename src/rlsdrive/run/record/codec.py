"""The record's file format, JSON Lines (described in `rlsdrive.run.record`): each line type to and
from its JSON object, a whole record's lines, and their parsing; the values are `types`'."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from typing import Any

from rlsdrive import checks
from rlsdrive.datatypes import (
    BodyVelocity,
    DriveCommand,
    KinematicParams,
    Point,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.paths import SegmentKind, WaypointPath
from rlsdrive.ports import OutcomeKind, UpdateOutcome
from rlsdrive.run.methods import Method
from rlsdrive.run.record.types import (
    FloorResistance,
    RecordFormatError,
    RunHeader,
    SegmentRecord,
    TrackSample,
    WaypointRecord,
)
from rlsdrive.settings import ExperimentConfig

__all__ = ["SCHEMA", "as_line", "dumps", "end_line", "parse_lines", "pose_line", "record_lines"]

SCHEMA = 1


def record_lines(
    header: RunHeader,
    waypoints: tuple[WaypointRecord, ...],
    segments: tuple[SegmentRecord, ...],
    end: str | None,
) -> Iterator[str]:
    """Return a record's JSON Lines, header first."""
    yield dumps(_header_to_dict(header))
    events: list[tuple[float, int, dict[str, Any]]] = []
    for w in waypoints:
        events.append((w.time, 0, _waypoint_to_dict(w)))
    for s in segments:
        events.append((s.t_end, 1, _segment_to_dict(s)))
    # Stable order: by time, a waypoint after the segment that reached it.
    for _, _, event in sorted(events, key=lambda e: (e[0], -e[1])):
        yield dumps(event)
    if end is not None:
        yield dumps(end_line(end))


def parse_lines(
    lines: Iterator[str] | list[str], source: str = "<record>"
) -> tuple[RunHeader, tuple[WaypointRecord, ...], tuple[SegmentRecord, ...], str | None]:
    """Parse JSON Lines into a record's header, waypoints (by index), segments (by index) and end."""
    header: RunHeader | None = None
    waypoints: list[WaypointRecord] = []
    segments: list[SegmentRecord] = []
    end: str | None = None
    seen: dict[int, int] = {}  # waypoint index: the line that recorded it
    lines = list(lines)
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if number == len(lines) and not line.endswith("\n") and number > 1:
            try:
                _json(line)
            except ValueError:
                # A journal cut mid-line (the process was killed): keep what was whole.
                break
        try:
            data = _json(line)
            kind = data["type"]
            if number == 1:
                if kind != "header":
                    raise RecordFormatError(f"{source}:1: first line must be the header")
                header = _header_from_dict(data)
            elif kind == "waypoint":
                waypoint = _waypoint_from_dict(data)
                _on_path(header, "waypoint", waypoint.index)
                first = seen.get(waypoint.index)
                if first is not None:
                    raise ValueError(f"waypoint {waypoint.index} is recorded twice (first on line {first})")
                seen[waypoint.index] = number
                waypoints.append(waypoint)
            elif kind == "segment":
                segment = _segment_from_dict(data)
                _on_path(header, "segment's target", segment.target)
                segments.append(segment)
            elif kind == "end":
                end = _text(data, "reason")
            else:
                raise RecordFormatError(f"{source}:{number}: unknown line type {checks.shown(kind)}")
        except RecordFormatError:
            raise
        except (KeyError, TypeError, ValueError, ArithmeticError) as error:
            raise RecordFormatError(f"{source}:{number}: invalid record line: {error}") from error
        except RecursionError:
            raise RecordFormatError(f"{source}:{number}: nested too deeply to be a record line") from None
    if header is None:
        raise RecordFormatError(f"{source}: empty record")
    return (
        header,
        tuple(sorted(waypoints, key=lambda w: w.index)),
        tuple(sorted(segments, key=lambda s: s.index)),
        end,
    )


def end_line(reason: str) -> dict[str, Any]:
    """Return the last line: how the run ended."""
    return {"type": "end", "reason": reason}


def as_line(item: RunHeader | WaypointRecord | SegmentRecord) -> dict[str, Any]:
    """Return a header, waypoint or segment as its line of the record file (a JSON object)."""
    return _LINES[type(item)](item)


def _json(line: str) -> Any:
    """One line's JSON; an integer too long for Python to read stays a `checks.LongInteger` for its
    field's check to name."""
    return json.loads(line, parse_int=checks.json_integer)


def _text(data: dict[str, Any], key: str) -> str:
    value = data[key]
    if not isinstance(value, str):
        raise ValueError(f"{key} must be text, got {checks.shown(value)}")
    return value


def _on_path(header: RunHeader | None, what: str, index: int) -> None:
    """Refuse a waypoint index that is not one of the header's path."""
    count = 0 if header is None else len(header.path.waypoints)
    if index >= count:
        raise ValueError(f"the {what} {index} is past the path's last waypoint ({count - 1})")


def _encoder() -> Callable[[dict[str, Any]], str]:
    """Return orjson's encoder where the ``fast`` extra is installed, else the standard library's.

    A campaign writes thousands of records, and the standard library's encoder takes 0.8 ms a
    record where orjson takes 0.05 ms. Both write the same values (floats in their shortest
    round-trip form; ``1e-05`` is orjson's ``1e-5``). Every float a record holds is checked finite
    where it is made (orjson would write a NaN as null, the standard library refuses it).
    """
    try:
        import orjson
    except ImportError:
        return lambda data: json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return lambda data: orjson.dumps(data).decode()


_ENCODE = _encoder()


def dumps(data: dict[str, Any]) -> str:
    """One line's JSON object as its text (no newline)."""
    return _ENCODE(data)


def pose_line(p: Pose | None) -> dict[str, float] | None:
    """Return a pose as the record's lines hold it: ``{"x", "y", "theta"}`` in m and rad, or None."""
    return None if p is None else {"x": p.x, "y": p.y, "theta": p.theta}


def _load_pose(d: dict[str, float] | None) -> Pose | None:
    return None if d is None else Pose(d["x"], d["y"], d["theta"])


def _need_pose(d: dict[str, float]) -> Pose:
    pose = _load_pose(d)
    if pose is None:
        raise ValueError("missing pose")
    return pose


def _params(p: KinematicParams | None) -> dict[str, float] | None:
    return None if p is None else p.to_dict()


def _geometry(d: dict[str, Any]) -> RobotGeometry:  # "wheelbase" in records before issue 27
    return RobotGeometry(**{"wheel_separation" if k == "wheelbase" else k: v for k, v in d.items()})


def _load_params(d: object) -> KinematicParams | None:
    return None if d is None else KinematicParams.from_dict(d)


def _header_to_dict(h: RunHeader) -> dict[str, Any]:
    g = h.geometry
    return {
        "type": "header",
        "schema": SCHEMA,
        "method": str(h.method),
        "composition": h.method.composition,
        "surface": h.surface,
        "seed": h.seed,
        "started_at": h.started_at,
        "path": {
            "name": h.path.name,
            "start_heading": h.path.start_heading,
            "waypoints": [[p.x, p.y] for p in h.path.waypoints],
        },
        "geometry": {
            "wheel_radius_right": g.wheel_radius_right,
            "wheel_radius_left": g.wheel_radius_left,
            "wheel_separation": g.wheel_separation,
            "max_wheel_speed": g.max_wheel_speed,
            "mass": g.mass,
        },
        "config": h.config.to_dict(),
        "initial_params": _params(h.initial_params),
        "floor_resistance": None if h.floor_resistance is None else h.floor_resistance.to_dict(),
        "metadata": h.metadata,
    }


def _header_from_dict(d: dict[str, Any]) -> RunHeader:
    if d.get("schema") != SCHEMA:
        raise RecordFormatError(f"unsupported record schema {d.get('schema')!r} (expected {SCHEMA})")
    p = d["path"]
    path = WaypointPath(
        p["name"],
        tuple(Point(x, y) for x, y in p["waypoints"]),
        checks.real("WaypointPath", "start_heading", p["start_heading"], "rad"),
    )
    initial = _load_params(d["initial_params"])
    if initial is None:
        raise ValueError("missing initial_params")
    resistance = d.get("floor_resistance")
    return RunHeader(
        method=Method(**d["composition"]) if "composition" in d else Method.parse(d["method"]),
        path=path,
        geometry=_geometry(d["geometry"]),
        config=ExperimentConfig.from_dict(d["config"]),
        initial_params=initial,
        started_at=d["started_at"],
        surface=d.get("surface"),
        seed=d.get("seed"),
        floor_resistance=None if resistance is None else FloorResistance.from_dict(resistance),
        metadata=dict(d.get("metadata", {})),
    )


def _waypoint_to_dict(w: WaypointRecord) -> dict[str, Any]:
    return {
        "type": "waypoint",
        "index": w.index,
        "time": w.time,
        "measured": pose_line(w.measured),
        "true": pose_line(w.true),
    }


def _waypoint_from_dict(d: dict[str, Any]) -> WaypointRecord:
    return WaypointRecord(d["index"], d["time"], _need_pose(d["measured"]), _load_pose(d["true"]))


def _segment_to_dict(s: SegmentRecord) -> dict[str, Any]:
    return {
        "type": "segment",
        "index": s.index,
        "kind": str(s.kind),
        "target": s.target,
        "wanted": {
            "linear": s.wanted.linear,
            "angular": s.wanted.angular,
            "duration": s.wanted_duration,
        },
        "command": {
            "right": s.command.wheels.right,
            "left": s.command.wheels.left,
            "duration": s.command.duration,
        },
        "t_start": s.t_start,
        "t_end": s.t_end,
        "before": pose_line(s.before),
        "after": pose_line(s.after),
        "true_before": pose_line(s.true_before),
        "true_after": pose_line(s.true_after),
        "measured_velocity": {
            "linear": s.measured_velocity.linear,
            "angular": s.measured_velocity.angular,
        },
        "update": str(s.update),
        "estimate": _params(s.estimate),
        "fallback": s.fallback,
        "true_params": _params(s.true_params),
        **(_track_fields(s.track) if s.track else {}),
    }


def _track_fields(track: tuple[TrackSample, ...]) -> dict[str, Any]:
    """Return a segment's ticks: ``track``, ``rotating``, and ``lookahead`` for a tracker with one."""
    fields: dict[str, Any] = {"track": [_track_line(t) for t in track]}
    fields["rotating"] = [t.rotating for t in track]
    if any(t.lookahead is not None for t in track):
        fields["lookahead"] = [None if t.lookahead is None else [t.lookahead.x, t.lookahead.y] for t in track]
    return fields


def _track_line(t: TrackSample) -> list[float]:
    """Return a control tick as [t, x, y, theta, true x, true y, true theta] (the truth left out if none)."""
    line = [t.time, t.measured.x, t.measured.y, t.measured.theta]
    if t.true is not None:
        line += [t.true.x, t.true.y, t.true.theta]
    return line


def _load_track(d: dict[str, Any]) -> tuple[TrackSample, ...]:
    """Load a segment's ticks from its ``track``, ``rotating`` and ``lookahead`` (both later than
    ``track``: a record without them has no lookahead point and turns on the spot nowhere)."""
    lines = d.get("track", ())
    count = len(lines)
    rotating = d.get("rotating", [False] * count)
    lookahead = d.get("lookahead", [None] * count)
    for name, values in (("rotating", rotating), ("lookahead", lookahead)):
        if not isinstance(values, list) or len(values) != count:
            raise ValueError(f"{name} must be a list of one entry per track tick ({count})")
    return tuple(_load_tick(*entries) for entries in zip(lines, rotating, lookahead, strict=True))


def _load_tick(line: list[Any], rotating: object, lookahead: object) -> TrackSample:
    if len(line) not in (4, 7):
        raise ValueError(f"a track tick has 4 or 7 numbers, got {len(line)}")
    if not isinstance(rotating, bool):
        raise ValueError(f"rotating must be true or false, got {checks.shown(rotating)}")
    if lookahead is not None and not (isinstance(lookahead, list) and len(lookahead) == 2):
        raise ValueError(f"a lookahead point is [x, y] or null, got {checks.shown(lookahead)}")
    true = Pose(*line[4:7]) if len(line) == 7 else None
    point = None if lookahead is None else Point(*lookahead)
    return TrackSample(line[0], Pose(*line[1:4]), true, point, rotating)


_KINDS = tuple(kind.value for kind in OutcomeKind)


def _load_outcome(text: object) -> UpdateOutcome:
    """Load the typed outcome of an ``update`` field: ``applied``, ``skipped: <reason>``, ... or one
    outcome per channel, ``linear applied; angular rejected: outlier`` (`UpdateOutcome`'s wording)."""
    if not isinstance(text, str):
        raise ValueError(f"update must be text, got {checks.shown(text)}")
    try:
        if text.partition(":")[0].partition(" ")[0] in _KINDS:
            return _plain_outcome(text)
        parts = (part.partition(" ") for part in text.split("; "))
        return UpdateOutcome.of_channels(tuple((name, _plain_outcome(words)) for name, _, words in parts))
    except ValueError as error:
        raise ValueError(f"update {checks.shown(text)} is no outcome ({error})") from None


def _plain_outcome(text: str) -> UpdateOutcome:
    """``<kind>`` or ``<kind>: <reason>`` as its outcome."""
    kind, colon, reason = text.partition(": ")
    if kind not in _KINDS or (colon and not reason):
        raise ValueError(f"{checks.shown(text)} is not <kind>[: <reason>], a kind one of {', '.join(_KINDS)}")
    return UpdateOutcome(OutcomeKind(kind), reason)


def _segment_from_dict(d: dict[str, Any]) -> SegmentRecord:
    wanted, command, velocity = d["wanted"], d["command"], d["measured_velocity"]
    fallback = d.get("fallback", False)
    if not isinstance(fallback, bool):
        raise ValueError(f"fallback must be true or false, got {checks.shown(fallback)}")
    return SegmentRecord(
        index=d["index"],
        kind=SegmentKind(d["kind"]),
        target=d["target"],
        wanted=BodyVelocity(wanted["linear"], wanted["angular"]),
        wanted_duration=wanted["duration"],
        command=DriveCommand(WheelSpeeds(command["right"], command["left"]), command["duration"]),
        t_start=d["t_start"],
        t_end=d["t_end"],
        before=_need_pose(d["before"]),
        after=_need_pose(d["after"]),
        true_before=_load_pose(d["true_before"]),
        true_after=_load_pose(d["true_after"]),
        measured_velocity=BodyVelocity(velocity["linear"], velocity["angular"]),
        update=_load_outcome(d["update"]),
        estimate=_load_params(d["estimate"]),
        fallback=fallback,
        true_params=_load_params(d.get("true_params")),
        track=_load_track(d),
    )


_LINES: dict[type, Callable[[Any], dict[str, Any]]] = {
    RunHeader: _header_to_dict,
    WaypointRecord: _waypoint_to_dict,
    SegmentRecord: _segment_to_dict,
}
