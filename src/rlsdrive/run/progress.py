"""What a run keeps as it goes: its current kinematic parameters, and its record with its listeners."""

from __future__ import annotations

from dataclasses import dataclass

from rlsdrive.datatypes import KinematicParams
from rlsdrive.ports import Estimator
from rlsdrive.run.record import RunHeader, RunListener, RunRecord, SegmentRecord, WaypointRecord

__all__ = ["CurrentParams", "Recorder"]


@dataclass(slots=True)
class CurrentParams:
    """The run's current kinematic parameters, as the filters' odometry reads them.

    Those the segment being driven was planned with (the navigator's guard
    keeps them plausible), else the estimator's, else the initial ones.
    """

    initial: KinematicParams
    estimator: Estimator | None = None
    planned: KinematicParams | None = None

    def estimate(self) -> KinematicParams:
        """Return the estimator's parameters, or the initial ones when the method does not adapt."""
        return self.estimator.params if self.estimator is not None else self.initial

    def params(self) -> KinematicParams:
        return self.planned if self.planned is not None else self.estimate()


class Recorder:
    """Collects the record and tells the listeners (the journal, a live view) as it goes."""

    def __init__(self, header: RunHeader, listeners: list[RunListener]) -> None:
        self.header = header
        self.waypoints: list[WaypointRecord] = []
        self.segments: list[SegmentRecord] = []
        self._listeners = listeners
        for listener in listeners:
            listener.header(header)

    def waypoint(self, waypoint: WaypointRecord) -> None:
        self.waypoints.append(waypoint)
        for listener in self._listeners:
            listener.waypoint(waypoint)

    def segment(self, segment: SegmentRecord) -> None:
        self.segments.append(segment)
        for listener in self._listeners:
            listener.segment(segment)

    def close(self, end: str) -> RunRecord:
        for listener in self._listeners:
            listener.close(end)
        return RunRecord(self.header, tuple(self.waypoints), tuple(self.segments), end)
