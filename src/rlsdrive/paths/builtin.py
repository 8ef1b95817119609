"""The built-in paths: the thesis's, a warehouse's long loops, a figure eight."""

from __future__ import annotations

import itertools
import math

from rlsdrive.datatypes import Point
from rlsdrive.paths.waypoints import WaypointPath

__all__ = ["EIGHT_CENTRE", "builtin_paths", "figure_eight_path", "thesis_path", "warehouse_path"]


def thesis_path() -> WaypointPath:
    """Return the thesis's reference path (4.1.6): 15 waypoints 0.5 m apart, 7 m long.

    From pose ((0, 0), 0) to pose ((0, 3), 180 deg).

    Examples
    --------
    >>> from rlsdrive import thesis_path
    >>> path = thesis_path()
    >>> len(path.waypoints), path.length
    (15, 7.0)
    """
    coordinates = (
        [(0.5 * i, 0.0) for i in range(5)]
        + [(2.0, 0.5 * i) for i in range(1, 7)]
        + [(2.0 - 0.5 * i, 3.0) for i in range(1, 5)]
    )
    return WaypointPath("thesis", tuple(Point(x, y) for x, y in coordinates), 0.0)


def warehouse_path(
    loops: int = 2, aisle: float = 30.0, spacing: float = 5.0, station: float = 5.0
) -> WaypointPath:
    """Loops of long aisles with a stop at every station, for long missions.

    Each loop runs down and up four parallel aisles `aisle` m long and
    `spacing` m apart, serpentine, then back along the side to the start:
    4 aisle + 3 spacing + 3 spacing (return) metres. With the defaults a loop
    is 150 m and the path 300 m, with a waypoint (a stop) every `station` m.
    """
    if loops < 1:
        raise ValueError(f"loops must be >= 1, got {loops!r}")
    corners = [(0.0, 0.0)]
    for k in range(4):
        y = k * spacing
        ends = [(aisle, y), (0.0, y)] if k % 2 == 0 else [(0.0, y), (aisle, y)]
        corners += [ends[0]] if k == 0 else [(corners[-1][0], y), ends[0]]
    corners.append((0.0, 3 * spacing))
    corners.append((0.0, 0.0))
    points: list[Point] = [Point(0.0, 0.0)]
    for _ in range(loops):
        for (x0, y0), (x1, y1) in itertools.pairwise(corners):
            length = math.hypot(x1 - x0, y1 - y0)
            if length == 0.0:
                continue
            pieces = max(1, round(length / station))
            points += [
                Point(x0 + (x1 - x0) * i / pieces, y0 + (y1 - y0) * i / pieces) for i in range(1, pieces + 1)
            ]
    return WaypointPath("warehouse", tuple(points), 0.0)


EIGHT_CENTRE = (0.5, 1.5)
"""m: where the built-in figure eight is centred: its right lobe's tip (x = 2 m) then runs through the
blind strip of the ``dropouts`` sensors (x 1.7 to 2.3 m), a curve followed on odometry alone."""


def figure_eight_path(
    size: float = 1.5, points: int = 48, centre: tuple[float, float] = EIGHT_CENTRE
) -> WaypointPath:
    """Return a figure eight for continuous tracking: arcs turning both ways, crossing at the start.

    The lemniscate of Gerono x = c_x + a sin t, y = c_y + a sin t cos t
    (a = `size`, in m), t from 0 to 2 pi, sampled at `points` + 1 evenly
    spaced t: 2a wide, a tall, about 6.1 a long (9.1 m); its turning radius
    falls to 0.21 a (0.31 m) at the lobes' tips. It starts at the crossing heading 45 degrees,
    runs the right lobe counter-clockwise and the left one clockwise, and
    ends where it began.
    """
    if not size > 0.0:
        raise ValueError(f"size must be > 0 m, got {size!r}")
    if points < 8:
        raise ValueError(f"points must be >= 8, got {points!r}")
    cx, cy = centre
    coordinates = [
        (cx + size * math.sin(t), cy + size * math.sin(t) * math.cos(t))
        for t in (2.0 * math.pi * k / points for k in range(points + 1))
    ]
    return WaypointPath("figure-eight", tuple(Point(x, y) for x, y in coordinates), math.atan2(1.0, 1.0))


def builtin_paths() -> dict[str, WaypointPath]:
    """Return the built-in paths, by name."""
    return {"thesis": thesis_path(), "warehouse": warehouse_path(), "figure-eight": figure_eight_path()}
