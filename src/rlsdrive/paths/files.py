"""Path files: a built-in name or a CSV or TOML file read into a `WaypointPath`, every fault named.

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
import math
import re
from collections.abc import Sequence
from pathlib import Path

from rlsdrive import checks
from rlsdrive.datatypes import Point
from rlsdrive.paths.builtin import builtin_paths
from rlsdrive.paths.waypoints import _MIN_SEGMENT, WaypointPath, _name_problem

__all__ = [
    "MAX_COORDINATE",
    "MAX_PATH_FILE_BYTES",
    "MAX_WAYPOINTS",
    "PathFileError",
    "get_path",
    "load_path",
    "parse_path",
]


class PathFileError(ValueError):
    """A path file that cannot be read; the message names the file and the line."""


def get_path(spec: str) -> WaypointPath:
    """Return a built-in path by name, or a path file (``.csv`` or ``.toml``).

    Raises
    ------
    PathFileError
        If `spec` is neither a built-in name nor a readable, valid path file.
    """
    builtin = builtin_paths()
    if spec in builtin:
        return builtin[spec]
    file = Path(spec)
    if file.suffix.lower() not in (".csv", ".toml"):
        raise PathFileError(
            f"unknown path {spec!r}: built-in paths are {', '.join(sorted(builtin))}, "
            "or give a .csv or .toml file"
        )
    return load_path(file)


def load_path(file: str | Path) -> WaypointPath:
    r"""Read a path file (CSV or TOML, see the module docstring).

    Raises
    ------
    PathFileError
        Naming the file and line: unreadable file, syntax error, fewer than two
        waypoints, repeated consecutive waypoints, non-finite coordinates.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from rlsdrive import load_path
    >>> file = pathlib.Path(tempfile.mkdtemp()) / "leg.csv"
    >>> _ = file.write_text("x,y\n0,0\n2,0\n")
    >>> load_path(file).length
    2.0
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


def parse_path(data: bytes, file: str | Path) -> WaypointPath:
    """Return a path from the bytes of a path file named `file` (its suffix says CSV or TOML): an upload, say.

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


def _named(file: str | Path) -> Path:
    """`file`, refused if its name is no printable text: it names the path and every message."""
    file = Path(file)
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


def _parse_csv(file: Path, text: str) -> WaypointPath:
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


def _parse_toml(file: Path, text: str) -> WaypointPath:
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


def _number(file: Path, line_number: int, cell: str, name: str) -> float:
    if len(cell) > 40:
        raise PathFileError(f"{file}:{line_number}: {name} is not a number of metres: {cell[:20]!r}...")
    try:
        value = float(cell)
    except ValueError:
        raise PathFileError(f"{file}:{line_number}: {name} is not a number: {cell!r}") from None
    if not math.isfinite(value):
        raise PathFileError(f"{file}:{line_number}: {name} is not finite ({cell!r})")
    return value if name == "heading" else _coordinate(file, line_number, value, name)


def _coordinate(file: Path, line_number: int, value: float, name: str) -> float:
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
    file: Path,
    name: object,
    rows: Sequence[tuple[int, float, float]],
    start_heading: float | None,
) -> WaypointPath:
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
    return WaypointPath(name, tuple(points), heading)
