"""Waypoint paths, reference poses S_pos and the rotate-then-translate series C_vit.

`waypoints`: the `WaypointPath` type and the distance to its pieces; `series`: the
reference poses and the command series of the turn-and-go scheme; `builtin`:
the built-in paths; `files`: reading CSV and TOML path files (their format is
`rlsdrive.paths.files`'s docstring).
"""

from rlsdrive.paths.builtin import EIGHT_CENTRE, builtin_paths, figure_eight_path, thesis_path, warehouse_path
from rlsdrive.paths.files import (
    MAX_COORDINATE,
    MAX_PATH_FILE_BYTES,
    MAX_WAYPOINTS,
    PathFileError,
    get_path,
    load_path,
    parse_path,
)
from rlsdrive.paths.series import (
    THESIS_ANGULAR_SPEED,
    THESIS_LINEAR_SPEED,
    SegmentKind,
    SpeedCommand,
    command_series,
    plan_leg,
    reference_poses,
)
from rlsdrive.paths.waypoints import WaypointPath, closest_on_segment

__all__ = [
    "EIGHT_CENTRE",
    "MAX_COORDINATE",
    "MAX_PATH_FILE_BYTES",
    "MAX_WAYPOINTS",
    "THESIS_ANGULAR_SPEED",
    "THESIS_LINEAR_SPEED",
    "PathFileError",
    "SegmentKind",
    "SpeedCommand",
    "WaypointPath",
    "builtin_paths",
    "closest_on_segment",
    "command_series",
    "figure_eight_path",
    "get_path",
    "load_path",
    "parse_path",
    "plan_leg",
    "reference_poses",
    "thesis_path",
    "warehouse_path",
]
