"""The run record: everything one navigation run commanded and measured, and its file.

`types` holds the values (header, waypoint, segment, track, floor resistance), `codec` the JSON Lines
format (described there), `run_record` the whole record that is saved and loaded, `journal` the
record written as a run goes.
"""

from rlsdrive.run.record.codec import SCHEMA, as_line, pose_line
from rlsdrive.run.record.journal import RecordJournal, ending
from rlsdrive.run.record.run_record import RunRecord
from rlsdrive.run.record.types import (
    FloorResistance,
    RecordFormatError,
    RunHeader,
    RunListener,
    SegmentRecord,
    TrackSample,
    WaypointRecord,
)

__all__ = [
    "SCHEMA",
    "FloorResistance",
    "RecordFormatError",
    "RecordJournal",
    "RunHeader",
    "RunListener",
    "RunRecord",
    "SegmentRecord",
    "TrackSample",
    "WaypointRecord",
    "as_line",
    "ending",
    "pose_line",
]
