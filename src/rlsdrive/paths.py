"""Waypoint paths, reference poses S_pos and the rotate-then-translate series C_vit.

Hypothesis 2 of the seed (SPEC §4): the robot moves along straight lines and
turns in place at the waypoints. The reference pose at waypoint i is the
waypoint with the heading of the segment that arrives there; the start heading
is given.

Path files
----------
CSV: one waypoint per line, ``x,y`` in metres; an optional header line
``x,y``; blank lines and lines starting with ``#`` are ignored. A line
``# start_heading_deg = <value>`` sets the start heading, which otherwise is the
bearing of the first segment.

TOML::

    name = "square"            # optional, default: the file's stem
    start_heading_deg = 0.0    # optional, default: bearing of the first segment
    waypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]   # metres

Anything else is a `PathFileError` naming the file and the line: a name (the
file's, or ``name``) that is not printable text (a newline, a NUL), a number
beyond a float (an integer of 400 digits, or of 5000, past what Python
reads), TOML nested deeper than its reader's recursion, a CSV field past the
csv module's 131,072 characters. The dashboard's upload reads the same way.
"""

from __future__ import annotations

import csv
import itertools
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from functools import lru_cache
from pathlib import Path as FilePath

from rlsdrive import checks
from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import BodyVelocity, Point, Pose
from rlsdrive.values import Frozen

__all__ = [
    "MAX_COORDINATE",
    "MAX_PATH_FILE_BYTES",
    "MAX_WAYPOINTS",
    "Path",
    "PathFileError",
    "SegmentKind",
    "SpeedCommand",
    "builtin_paths",
    "closest_on_segment",
    "command_series",
    "get_path",
    "load_path",
    "parse_path",
    "plan_leg",
    "reference_poses",
    "thesis_path",
    "warehouse_path",
]

# The seed's experimental speeds (table 4.1).
THESIS_LINEAR_SPEED = 0.5  # m/s
THESIS_ANGULAR_SPEED = math.pi  # rad/s

_MIN_SEGMENT = 1e-6  # m: consecutive waypoints closer than this count as repeated


class PathFileError(ValueError):
    """A path file that cannot be read; the message names the file and the line."""


@dataclass(frozen=True, slots=True)
class Path(Frozen):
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
        checks.finite("Path", "start_heading", self.start_heading, "rad")

    @property
    def length(self) -> float:
        """Total length of the polyline, in m."""
        return sum(a.distance_to(b) for a, b in zip(self.waypoints, self.waypoints[1:], strict=False))

    def distance_to(self, point: Point) -> float:
        """The cross-track error of `point`: its distance to the polyline's nearest piece, in m."""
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


class SegmentKind(StrEnum):
    """The two motions of the turn-and-go scheme, and a window of continuous tracking."""

    ROTATION = "rotation"
    TRANSLATION = "translation"
    TRACKING = "tracking"


@dataclass(frozen=True, slots=True)
class SpeedCommand(Frozen):
    """One element (V_i, thetadot_i, dt_i) of the command series C_vit (eq. 3.10).

    Attributes
    ----------
    kind : SegmentKind
        Rotation in place or straight translation.
    velocity : BodyVelocity
        Wanted V (m/s) and thetadot (rad/s).
    duration : float
        dt_i in s (>= 0; 0 for a rotation by a zero angle).
    target : int
        Index of the waypoint this leg heads to.
    """

    kind: SegmentKind
    velocity: BodyVelocity
    duration: float
    target: int

    def __post_init__(self) -> None:
        checks.non_negative("SpeedCommand", "duration", self.duration, "s")


def plan_leg(
    pose: Pose,
    target: Point,
    target_index: int,
    linear_speed: float = THESIS_LINEAR_SPEED,
    angular_speed: float = THESIS_ANGULAR_SPEED,
    reversible: bool = False,
) -> tuple[SpeedCommand, SpeedCommand]:
    """Rotate in place towards `target`, then translate to it.

    Parameters
    ----------
    pose : Pose
        Where the robot is (or is believed to be).
    target : Point
        The next waypoint, in m.
    target_index : int
        Its index in the path.
    linear_speed : float
        V_ref, in m/s (> 0).
    angular_speed : float
        |thetadot_ref|, in rad/s (> 0).
    reversible : bool
        Drive backwards, rotating by less than a quarter turn, when the
        target is behind the robot (a corrective move a few cm long).

    Returns
    -------
    (SpeedCommand, SpeedCommand)
        The rotation (duration |angle| / thetadot_ref) and the translation
        (duration distance / V_ref).
    """
    if not (linear_speed > 0.0 and math.isfinite(linear_speed)):
        raise ValueError(f"linear_speed must be > 0, got {linear_speed!r} m/s")
    if not (angular_speed > 0.0 and math.isfinite(angular_speed)):
        raise ValueError(f"angular_speed must be > 0, got {angular_speed!r} rad/s")
    here = pose.point
    angle = angle_diff(here.bearing_to(target), pose.theta)
    direction = 1.0
    if reversible and abs(angle) > 0.5 * math.pi:
        angle, direction = angle_diff(here.bearing_to(target) + math.pi, pose.theta), -1.0
    distance = here.distance_to(target)
    rotation = SpeedCommand(
        SegmentKind.ROTATION,
        BodyVelocity(0.0, math.copysign(angular_speed, angle) if angle != 0.0 else 0.0),
        abs(angle) / angular_speed,
        target_index,
    )
    translation = SpeedCommand(
        SegmentKind.TRANSLATION,
        BodyVelocity(direction * linear_speed, 0.0),
        distance / linear_speed,
        target_index,
    )
    return rotation, translation


@lru_cache(maxsize=64)
def reference_poses(path: Path) -> tuple[Pose, ...]:
    """The reference pose series S_pos (eq. 3.9).

    Pose 0 is (p_0, theta_0); pose i >= 1 is p_i with the heading of the
    segment p_{i-1} -> p_i. (Remembered per path: every run's metrics and rows read it.)
    """
    first = path.waypoints[0]
    poses = [Pose(first.x, first.y, path.start_heading)]
    for previous, current in zip(path.waypoints, path.waypoints[1:], strict=False):
        poses.append(Pose(current.x, current.y, previous.bearing_to(current)))
    return tuple(poses)


def command_series(
    path: Path,
    linear_speed: float = THESIS_LINEAR_SPEED,
    angular_speed: float = THESIS_ANGULAR_SPEED,
) -> tuple[SpeedCommand, ...]:
    """The command series C_vit (eq. 3.10): a rotation and a translation per leg.

    Zero-angle rotations are kept (with duration 0) so the series always has
    two entries per leg, as in the seed.
    """
    poses = reference_poses(path)
    series: list[SpeedCommand] = []
    for index in range(1, len(poses)):
        series.extend(plan_leg(poses[index - 1], path.waypoints[index], index, linear_speed, angular_speed))
    return tuple(series)


def thesis_path() -> Path:
    """The seed's reference path (4.1.6): 15 waypoints 0.5 m apart, 7 m long.

    From pose ((0, 0), 0) to pose ((0, 3), 180 deg).
    """
    coordinates = (
        [(0.5 * i, 0.0) for i in range(5)]
        + [(2.0, 0.5 * i) for i in range(1, 7)]
        + [(2.0 - 0.5 * i, 3.0) for i in range(1, 5)]
    )
    return Path("thesis", tuple(Point(x, y) for x, y in coordinates), 0.0)


def warehouse_path(loops: int = 2, aisle: float = 30.0, spacing: float = 5.0, station: float = 5.0) -> Path:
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
    return Path("warehouse", tuple(points), 0.0)


EIGHT_CENTRE = (0.5, 1.5)
"""m: where the built-in figure eight is centred: its right lobe's tip (x = 2 m) then runs through the
blind strip of the ``dropouts`` sensors (x 1.7 to 2.3 m), a curve followed on odometry alone."""


def figure_eight_path(
    size: float = 1.5, points: int = 48, centre: tuple[float, float] = EIGHT_CENTRE
) -> Path:
    """A figure eight for continuous tracking: arcs turning both ways, crossing at the start.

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
    return Path("figure-eight", tuple(Point(x, y) for x, y in coordinates), math.atan2(1.0, 1.0))


def builtin_paths() -> dict[str, Path]:
    """The built-in paths, by name."""
    return {"thesis": thesis_path(), "warehouse": warehouse_path(), "figure-eight": figure_eight_path()}


def get_path(spec: str) -> Path:
    """A built-in path by name, or a path file (``.csv`` or ``.toml``).

    Raises
    ------
    PathFileError
        If `spec` is neither a built-in name nor a readable, valid path file.
    """
    builtin = builtin_paths()
    if spec in builtin:
        return builtin[spec]
    file = FilePath(spec)
    if file.suffix.lower() not in (".csv", ".toml"):
        raise PathFileError(
            f"unknown path {spec!r}: built-in paths are {', '.join(sorted(builtin))}, "
            "or give a .csv or .toml file"
        )
    return load_path(file)


def load_path(file: str | FilePath) -> Path:
    """Read a path file (CSV or TOML, see the module docstring).

    Raises
    ------
    PathFileError
        Naming the file and line: unreadable file, syntax error, fewer than two
        waypoints, repeated consecutive waypoints, non-finite coordinates.
    """
    file = _named(file)
    try:
        problem = checks.file_problem(file, MAX_PATH_FILE_BYTES)
        if problem:
            raise PathFileError(f"{file}: {problem}")
        data = file.read_bytes()
    except OSError as error:
        raise PathFileError(f"{file}: cannot read path file: {error.strerror or error}") from error
    return parse_path(data, file)


def parse_path(data: bytes, file: str | FilePath) -> Path:
    """A path from the bytes of a path file named `file` (its suffix says CSV or TOML): an upload, say.

    Raises
    ------
    PathFileError
        As `load_path`, with the same words, naming `file`.
    """
    file = _named(file)
    if len(data) > MAX_PATH_FILE_BYTES:
        raise PathFileError(f"{file}: larger than {MAX_PATH_FILE_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise PathFileError(f"{file}: not UTF-8 text (byte {error.start})") from error
    parsers = {".csv": _parse_csv, ".toml": _parse_toml}
    suffix = file.suffix.lower()
    if suffix not in parsers:
        raise PathFileError(f"{file}: unknown path file type {suffix!r} (use .csv or .toml)")
    return parsers[suffix](file, text)


def _named(file: str | FilePath) -> FilePath:
    """`file`, refused if its name is no printable text: it names the path and every message."""
    file = FilePath(file)
    if not str(file).isprintable():
        raise PathFileError(f"{str(file)!r}: a path file's name must be printable text")
    return file


MAX_PATH_FILE_BYTES = 1 << 20
"""Path files larger than this (1 MiB) are refused before they are read."""

MAX_COORDINATE = 10_000.0
"""Waypoint coordinates must be within +/- this many metres of the origin."""

MAX_WAYPOINTS = 5_000
"""A path file may hold at most this many waypoints (about 6 hours of turn-and-go)."""

_HEADING_LINE = re.compile(r"#\s*start_heading_deg\s*=\s*(\S+)\s*$")


def _parse_csv(file: FilePath, text: str) -> Path:
    rows: list[tuple[int, float, float]] = []
    start_heading: float | None = None
    for line_number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _HEADING_LINE.match(stripped)
            if match:
                start_heading = math.radians(_number(file, line_number, match.group(1), "heading"))
            continue
        try:
            fields = next(csv.reader([stripped]))
        except csv.Error as error:  # a field over the module's limit (131,072 characters), a NUL
            raise PathFileError(f"{file}:{line_number}: not a CSV line: {error}") from None
        cells = [cell.strip() for cell in fields]
        if not rows and [c.lower() for c in cells] == ["x", "y"]:
            continue
        if len(cells) != 2:
            raise PathFileError(
                f"{file}:{line_number}: expected 2 values 'x,y' (m), "
                f"got {len(cells)}: {checks.shown(stripped)}"
            )
        rows.append(
            (
                line_number,
                _number(file, line_number, cells[0], "x"),
                _number(file, line_number, cells[1], "y"),
            )
        )
    return _build(file, file.stem, rows, start_heading)


def _parse_toml(file: FilePath, text: str) -> Path:
    try:
        data = checks.toml_document(text)
    except ValueError as error:
        raise PathFileError(f"{file}: {error}") from None
    raw = data.get("waypoints")
    if not isinstance(raw, list):
        raise PathFileError(f"{file}: missing 'waypoints = [[x, y], ...]' (metres)")
    lines = _toml_element_lines(text, len(raw))
    rows: list[tuple[int, float, float]] = []
    for index, item in enumerate(raw):
        line_number = lines[index]
        if (
            not isinstance(item, list)
            or len(item) != 2
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in item)
        ):
            raise PathFileError(
                f"{file}:{line_number}: waypoint {index} must be [x, y] in metres, got {checks.shown(item)}"
            )
        x, y = (_coordinate(file, line_number, value, name) for value, name in zip(item, "xy", strict=True))
        rows.append((line_number, x, y))
    heading = data.get("start_heading_deg")
    start_heading: float | None = None
    if heading is not None:
        if not isinstance(heading, int | float) or isinstance(heading, bool):
            raise PathFileError(f"{file}: start_heading_deg must be a number, got {checks.shown(heading)}")
        try:
            start_heading = math.radians(checks.real("path", "start_heading_deg", heading, "deg"))
        except ValueError:  # NaN, an infinity, an int beyond the floats
            raise PathFileError(
                f"{file}: start_heading_deg is not finite ({checks.shown(heading)})"
            ) from None
    return _build(file, data.get("name", file.stem), rows, start_heading)


def _toml_element_lines(text: str, count: int) -> list[int]:
    """Line numbers where each [x, y] of the 'waypoints' array starts (best effort)."""
    match = re.search(r"^\s*waypoints\s*=", text, flags=re.MULTILINE)
    lines: list[int] = []
    if match:
        depth = 0
        line = text.count("\n", 0, match.end()) + 1
        in_comment = False
        for char in text[match.end() :]:
            if char == "\n":
                line += 1
                in_comment = False
            elif in_comment:
                continue
            elif char == "#":
                in_comment = True
            elif char == "[":
                depth += 1
                if depth == 2:
                    lines.append(line)
            elif char == "]":
                depth -= 1
                if depth == 0:
                    break
    fallback = lines[-1] if lines else 1
    return (lines + [fallback] * count)[:count]


def _number(file: FilePath, line_number: int, cell: str, name: str) -> float:
    if len(cell) > 40:
        raise PathFileError(f"{file}:{line_number}: {name} is not a number of metres: {cell[:20]!r}...")
    try:
        value = float(cell)
    except ValueError:
        raise PathFileError(f"{file}:{line_number}: {name} is not a number: {cell!r}") from None
    if not math.isfinite(value):
        raise PathFileError(f"{file}:{line_number}: {name} is not finite ({cell!r})")
    return value if name == "heading" else _coordinate(file, line_number, value, name)


def _coordinate(file: FilePath, line_number: int, value: float, name: str) -> float:
    try:
        metres = float(value)
    except OverflowError:
        metres = math.inf
    if math.isnan(metres) or (math.isinf(metres) and not isinstance(value, int)):
        raise PathFileError(f"{file}:{line_number}: {name} is not finite ({value!r})")
    if not abs(metres) <= MAX_COORDINATE:
        raise PathFileError(
            f"{file}:{line_number}: {name} must be within +/-{MAX_COORDINATE:g} m, got {str(value)[:20]}"
        )
    return metres


def _build(
    file: FilePath,
    name: object,
    rows: Sequence[tuple[int, float, float]],
    start_heading: float | None,
) -> Path:
    problem = _name_problem(name)
    if problem:  # a TOML file's name, or a file's stem
        raise PathFileError(f"{file}: name {problem}")
    assert isinstance(name, str)
    last_line = rows[-1][0] if rows else 0
    if len(rows) > MAX_WAYPOINTS:
        raise PathFileError(f"{file}:{rows[MAX_WAYPOINTS][0]}: more than {MAX_WAYPOINTS} waypoints")
    if len(rows) < 2:
        raise PathFileError(f"{file}:{last_line}: a path needs at least 2 waypoints, found {len(rows)}")
    points = [Point(x, y) for _, x, y in rows]
    for i in range(1, len(points)):
        if points[i - 1].distance_to(points[i]) < _MIN_SEGMENT:
            raise PathFileError(
                f"{file}:{rows[i][0]}: waypoint ({rows[i][1]}, {rows[i][2]}) repeats the "
                f"previous one (line {rows[i - 1][0]})"
            )
    heading = points[0].bearing_to(points[1]) if start_heading is None else start_heading
    return Path(name, tuple(points), heading)
