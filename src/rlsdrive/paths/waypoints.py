"""The planned path: waypoints p_0..p_n, the start heading, and the distance to its pieces."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from rlsdrive import checks
from rlsdrive.datatypes import Point
from rlsdrive.values import Frozen

__all__ = ["WaypointPath", "closest_on_segment"]

_MIN_SEGMENT = 1e-6  # m: consecutive waypoints closer than this count as repeated


@dataclass(frozen=True, slots=True)
class WaypointPath(Frozen):
    """A planned path: waypoints p_0..p_n and the start heading theta_0.

    Attributes
    ----------
    name : str
        A short name, used in file names and reports: printable text (no
        newline, tab or other control character).
    waypoints : tuple of Point
        At least two; consecutive waypoints are distinct. Coordinates in m.
    start_heading : float
        theta_0, heading of the robot at p_0, in rad.

    Examples
    --------
    >>> from rlsdrive import Point, WaypointPath
    >>> WaypointPath("leg", (Point(0.0, 0.0), Point(1.5, 0.0)), 0.0).length
    1.5
    """

    name: str
    waypoints: tuple[Point, ...]
    start_heading: float

    def __post_init__(self) -> None:
        problem = _name_problem(self.name)
        if problem:
            raise ValueError(f"Path.name {problem}")
        if len(self.waypoints) < 2:
            raise ValueError(f"Path.waypoints needs at least 2 points, got {len(self.waypoints)}")
        for i in range(1, len(self.waypoints)):
            if self.waypoints[i - 1].distance_to(self.waypoints[i]) < _MIN_SEGMENT:
                raise ValueError(f"Path.waypoints: waypoint {i} repeats waypoint {i - 1}")
        checks.finite("WaypointPath", "start_heading", self.start_heading, "rad")

    @property
    def length(self) -> float:
        """Total length of the polyline, in m."""
        return sum(a.distance_to(b) for a, b in zip(self.waypoints, self.waypoints[1:], strict=False))

    def distance_to(self, point: Point) -> float:
        """Return the cross-track error of `point`: its distance to the polyline's nearest piece, in m."""
        return min(closest_on_segment(point, a, b)[0] for a, b in itertools.pairwise(self.waypoints))


def _name_problem(name: object) -> str | None:
    """Why `name` cannot name a path (it goes into file names, reports and one-line messages), or None."""
    if not isinstance(name, str) or not name:
        return f"must be a non-empty string, got {checks.shown(name)}"
    if not name.isprintable():
        return f"must be printable text (no newline or other control character), got {checks.shown(name)}"
    return None


def closest_on_segment(point: Point, a: Point, b: Point) -> tuple[float, float]:
    """Distance from `point` to the segment a-b (m), and where along it (0 at a, 1 at b) the closest
    point lies."""
    ex, ey = b.x - a.x, b.y - a.y
    length_sq = ex * ex + ey * ey
    share = 0.0
    if length_sq > 0.0:
        share = max(0.0, min(1.0, ((point.x - a.x) * ex + (point.y - a.y) * ey) / length_sq))
    return math.hypot(point.x - (a.x + share * ex), point.y - (a.y + share * ey)), share
