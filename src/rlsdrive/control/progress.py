"""Where a tracker is along its path: the progress point, searched forward, so a self-crossing path is
followed in order (regulated pure pursuit's step 1, shared by the model-predictive tracker)."""

from __future__ import annotations

import itertools
import math

from rlsdrive.datatypes import Point
from rlsdrive.paths import WaypointPath, closest_on_segment

__all__ = ["FollowsPath", "PathProgress"]


class PathProgress:
    """The path's polyline, its cumulative lengths and the progress point along it.

    Parameters
    ----------
    path : WaypointPath
        The path; its waypoints are the polyline's vertices.
    """

    def __init__(self, path: WaypointPath) -> None:
        self.points = path.waypoints
        along = [0.0]
        for a, b in itertools.pairwise(self.points):
            along.append(along[-1] + a.distance_to(b))
        self.along = tuple(along)
        """Path length from the start to each vertex, in m."""
        self.progress = 0.0
        """Path length to the progress point, in m."""

    @property
    def length(self) -> float:
        """The path's length, in m."""
        return self.along[-1]

    @property
    def remaining(self) -> float:
        """Path length from the progress point to the end, in m."""
        return self.along[-1] - self.progress

    def at_goal(self, point: Point, approach: float, tolerance: float) -> bool:
        """Whether `point` is within `tolerance` m of the path's end, the progress point on its last
        `approach` m (so that a path passing near its own end is not cut short)."""
        return self.remaining <= approach and point.distance_to(self.points[-1]) <= tolerance

    def advance(self, point: Point, search: float) -> None:
        """Move the progress point to the closest point within `search` m ahead along the path."""
        limit = self.progress + search
        best_distance, best_along = math.inf, self.progress
        points, along = self.points, self.along
        for i in range(len(points) - 1):
            start, stop = along[i], along[i + 1]
            if stop < self.progress:
                continue
            if start > limit:
                break
            a, b = points[i], points[i + 1]
            distance, share = closest_on_segment(point, a, b)
            here = max(start + share * (stop - start), self.progress)
            if here > limit:  # beyond the search window: the window's end is as far as it goes
                here = limit
                cut = (limit - start) / (stop - start)
                distance = point.distance_to(Point(a.x + cut * (b.x - a.x), a.y + cut * (b.y - a.y)))
            if distance < best_distance - 1e-12:
                best_distance, best_along = distance, here
        self.progress = best_along


class FollowsPath:
    """What a tracker tells the tracking loop of its progress, from its `PathProgress` (`_path`)."""

    _path: PathProgress

    @property
    def vertices(self) -> tuple[float, ...]:
        """Path length from the start to each waypoint, in m."""
        return self._path.along

    @property
    def progress(self) -> float:
        """Path length up to the closest point found so far, in m."""
        return self._path.progress

    @property
    def remaining(self) -> float:
        """Path length from the progress point to the end, in m."""
        return self._path.remaining
