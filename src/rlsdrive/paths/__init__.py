"""Waypoint paths, reference poses S_pos and the rotate-then-translate series C_vit.

`waypoints`: the `WaypointPath` type and the distance to its pieces; `series`: the
reference poses and the command series of the turn-and-go scheme; `builtin`:
the built-in paths; `files`: reading CSV and TOML path files (their format is
`rlsdrive.paths.files`'s docstring).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.paths.builtin import EIGHT_CENTRE as EIGHT_CENTRE
    from rlsdrive.paths.builtin import builtin_paths as builtin_paths
    from rlsdrive.paths.builtin import figure_eight_path as figure_eight_path
    from rlsdrive.paths.builtin import thesis_path as thesis_path
    from rlsdrive.paths.builtin import warehouse_path as warehouse_path
    from rlsdrive.paths.files import MAX_COORDINATE as MAX_COORDINATE
    from rlsdrive.paths.files import MAX_PATH_FILE_BYTES as MAX_PATH_FILE_BYTES
    from rlsdrive.paths.files import MAX_WAYPOINTS as MAX_WAYPOINTS
    from rlsdrive.paths.files import PathFileError as PathFileError
    from rlsdrive.paths.files import get_path as get_path
    from rlsdrive.paths.files import load_path as load_path
    from rlsdrive.paths.files import parse_path as parse_path
    from rlsdrive.paths.series import THESIS_ANGULAR_SPEED as THESIS_ANGULAR_SPEED
    from rlsdrive.paths.series import THESIS_LINEAR_SPEED as THESIS_LINEAR_SPEED
    from rlsdrive.paths.series import SegmentKind as SegmentKind
    from rlsdrive.paths.series import SpeedCommand as SpeedCommand
    from rlsdrive.paths.series import command_series as command_series
    from rlsdrive.paths.series import plan_leg as plan_leg
    from rlsdrive.paths.series import reference_poses as reference_poses
    from rlsdrive.paths.waypoints import WaypointPath as WaypointPath
    from rlsdrive.paths.waypoints import closest_on_segment as closest_on_segment

__all__, __getattr__, __dir__ = exports(__name__, __file__)
