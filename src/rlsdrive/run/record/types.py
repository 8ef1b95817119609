"""The run record's value types: the header, waypoint, segment and track lines, the floor's rolling
resistance, the listener told of them as a run goes, and the error a bad file raises.

They check themselves on construction; `rlsdrive.run.record.codec` turns them into the file's lines
and back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

from rlsdrive import checks
from rlsdrive.datatypes import (
    BodyVelocity,
    DriveCommand,
    KinematicParams,
    Point,
    Pose,
    RobotGeometry,
)
from rlsdrive.paths import SegmentKind, WaypointPath
from rlsdrive.ports import UpdateOutcome
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.values import Frozen

__all__ = [
    "FloorResistance",
    "RecordFormatError",
    "RunHeader",
    "RunListener",
    "SegmentRecord",
    "TrackSample",
    "WaypointRecord",
]


class RecordFormatError(ValueError):
    """A run-record file that cannot be read; the message names the line."""


@dataclass(frozen=True, slots=True)
class FloorResistance(Frozen):
    """The rolling-resistance coefficient c_rr (force / normal load) of the floor a run drove on.

    One value (``band`` None), or bands of width ``band`` m across x: band k,
    band * k <= x < band * (k + 1), has ``values[k mod len(values)]``.
    """

    values: tuple[float, ...]
    band: float | None = None

    def __post_init__(self) -> None:
        if not self.values:
            raise ValueError("FloorResistance.values needs at least one value")
        for value in self.values:
            checks.non_negative("FloorResistance", "values", value)
        if self.band is not None:
            checks.positive("FloorResistance", "band", self.band, "m")

    def at(self, x: float, y: float) -> float:
        """c_rr under the point (x, y), in m."""
        if self.band is None:
            return self.values[0]
        return self.values[math.floor(x / self.band) % len(self.values)]

    def to_dict(self) -> dict[str, Any]:
        """``{"values": [...], "band_m": b or None}``."""
        return {"values": list(self.values), "band_m": self.band}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> FloorResistance:
        """Inverse of `to_dict`."""
        band = data["band_m"]
        values = tuple(checks.real("FloorResistance", "values", v) for v in data["values"])
        return cls(values, None if band is None else checks.real("FloorResistance", "band", band, "m"))


@dataclass(frozen=True, slots=True)
class RunHeader(Frozen):
    """What was run, on what, with which settings."""

    method: Method
    path: WaypointPath
    geometry: RobotGeometry
    config: ExperimentConfig
    initial_params: KinematicParams
    started_at: str
    surface: str | None = None
    seed: int | None = None
    floor_resistance: FloorResistance | None = None
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.started_at, str):
            raise ValueError(
                f"RunHeader.started_at must be text (ISO 8601), got {checks.shown(self.started_at)}"
            )
        if self.surface is not None and not isinstance(self.surface, str):
            raise ValueError(
                f"RunHeader.surface must be a floor's name or null, got {checks.shown(self.surface)}"
            )
        if self.seed is not None:
            checks.whole("RunHeader", "seed", self.seed, 0, checks.MAX_SEED)
        _finite_json("RunHeader.metadata", self.metadata)


def _finite_json(where: str, value: Any) -> None:
    """Refuse a non-finite float, or an integer the writer cannot carry (past 64 bits), anywhere in
    `value` (JSON data: dicts, lists, scalars)."""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{where} must hold finite numbers, got {value!r}")
    elif isinstance(value, checks.LongInteger) or (isinstance(value, int) and not -(2**63) <= value < 2**64):
        raise ValueError(f"{where} must hold numbers of at most 64 bits, got {checks.shown(value)}")
    elif isinstance(value, dict):
        for key, item in value.items():
            _finite_json(f"{where}.{key}", item)
    elif isinstance(value, list | tuple):
        for item in value:
            _finite_json(where, item)


@dataclass(frozen=True, slots=True)
class WaypointRecord(Frozen):
    """The pose measured (and, in simulation, true) on reaching a waypoint."""

    index: int
    time: float
    measured: Pose
    true: Pose | None

    def __post_init__(self) -> None:
        checks.whole("WaypointRecord", "index", self.index, 0, checks.MAX_SEED)
        checks.reals(self, "WaypointRecord", ("time", "s"))


@dataclass(frozen=True, slots=True)
class TrackSample(Frozen):
    """One control tick of a continuous run: when, the localizer's pose, (simulation) the true one, and
    the tracker's state after its command: the point it steered towards (`PathTracker.lookahead`:
    pursuit's carrot, None for a tracker without one) and whether it turned on the spot."""

    time: float
    measured: Pose
    true: Pose | None
    lookahead: Point | None = None
    rotating: bool = False

    def __post_init__(self) -> None:
        checks.reals(self, "TrackSample", ("time", "s"))
        if not isinstance(self.rotating, bool):
            raise TypeError(f"TrackSample.rotating must be true or false, got {checks.shown(self.rotating)}")


@dataclass(frozen=True, slots=True)
class SegmentRecord(Frozen):
    """One driven segment with its measurements and the estimate after it.

    A continuous run (path tracking) records its estimation windows as
    segments of kind ``tracking``, each with the control ticks it holds
    (`track`); a turn-and-go segment has none.
    """

    index: int
    kind: SegmentKind
    target: int
    wanted: BodyVelocity
    wanted_duration: float
    command: DriveCommand
    t_start: float
    t_end: float
    before: Pose
    after: Pose
    true_before: Pose | None
    true_after: Pose | None
    measured_velocity: BodyVelocity
    update: UpdateOutcome
    estimate: KinematicParams | None
    fallback: bool = False
    true_params: KinematicParams | None = None
    track: tuple[TrackSample, ...] = ()

    def __post_init__(self) -> None:
        checks.whole("SegmentRecord", "index", self.index, 0, checks.MAX_SEED)
        checks.whole("SegmentRecord", "target", self.target, 0, checks.MAX_SEED)
        checks.reals(self, "SegmentRecord", ("wanted_duration", "s"), ("t_start", "s"), ("t_end", "s"))
        if not isinstance(self.update, UpdateOutcome):
            raise ValueError(
                f"SegmentRecord.update must be an UpdateOutcome, got {checks.shown(self.update)}"
            )
        for name in ("estimate", "true_params"):
            _checked_params(self, name)


def _checked_params(segment: SegmentRecord, name: str) -> None:
    """Return the segment's `name` (the estimator's or the truth's alpha..psi) as `KinematicParams` whose
    values check themselves: an estimator that returns NaN, or something else, is refused here, where
    it arises, with the field's name (the run then ends with this error, its journal readable)."""
    given = getattr(segment, name)
    if given is None:
        return
    try:
        values = (given.alpha, given.beta, given.gamma, given.psi)
        params = KinematicParams(*values)
    except AttributeError:
        raise ValueError(
            f"SegmentRecord.{name} must be kinematic parameters (alpha..psi), got {checks.shown(given)}"
        ) from None
    except ValueError as error:
        raise ValueError(f"SegmentRecord.{name}: {error}") from None
    if type(given) is not KinematicParams or params != given:
        object.__setattr__(segment, name, params)


class RunListener(Protocol):
    """Told of a run as it goes: its header, each waypoint and segment as recorded, how it ended."""

    def header(self, header: RunHeader) -> None: ...

    def waypoint(self, waypoint: WaypointRecord) -> None: ...

    def segment(self, segment: SegmentRecord) -> None: ...

    def close(self, reason: str) -> None: ...
