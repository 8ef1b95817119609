"""The journal: a run's record written line by line as the run goes, and `ending`, how every run ends."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from rlsdrive.run.record.codec import as_line, dumps, end_line
from rlsdrive.run.record.run_record import RunRecord
from rlsdrive.run.record.types import RunHeader, SegmentRecord, WaypointRecord

__all__ = ["RecordJournal", "ending"]


class RecordJournal:
    """A `RunListener` that writes the record line by line as the run goes, flushed: a killed run leaves
    it readable.

    The file is the record format (`rlsdrive.run.record.codec`); the last line, ``{"type": "end",
    "reason": ...}``, says how the run ended (``completed`` or the error). A
    file cut mid-line by a crash loads without its last, partial line.
    """

    def __init__(self, file: str | Path) -> None:
        # Held open for the run's length; `close` ends it.
        self._stream = Path(file).open("w", encoding="utf-8")  # noqa: SIM115

    def _write(self, data: dict[str, Any]) -> None:
        self._stream.write(dumps(data) + "\n")
        self._stream.flush()

    def header(self, header: RunHeader) -> None:
        """Write the header line."""
        self._write(as_line(header))

    def waypoint(self, waypoint: WaypointRecord) -> None:
        """Write a waypoint line."""
        self._write(as_line(waypoint))

    def segment(self, segment: SegmentRecord) -> None:
        """Write a segment line."""
        self._write(as_line(segment))

    def close(self, reason: str) -> None:
        """Write the end line and close the file."""
        self._write(end_line(reason))
        self._stream.close()


@contextmanager
def ending(close: Callable[[str], RunRecord], stop: Callable[[], None]) -> Iterator[list[RunRecord]]:
    """How every run ends, however it ends: the drive base stopped, then the record closed with
    ``completed`` or the error that ended it (re-raised). The closed record is appended to the list
    the block receives."""
    closed: list[RunRecord] = []
    end = "completed"
    try:
        yield closed
    except BaseException as error:
        end = f"{type(error).__name__}: {error}"
        raise
    finally:
        stop()
        closed.append(close(end))
