"""`RunRecord`: a whole run (header, waypoints, segments, how it ended), saved and loaded through the
codec."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from rlsdrive import checks
from rlsdrive.datatypes import KinematicParams
from rlsdrive.run.record.codec import parse_lines, record_lines
from rlsdrive.run.record.types import RecordFormatError, RunHeader, SegmentRecord, WaypointRecord
from rlsdrive.values import Frozen

__all__ = ["RunRecord"]


@dataclass(frozen=True, slots=True)
class RunRecord(Frozen):
    """A whole run: header, waypoint poses (0 = start) and driven segments.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from rlsdrive import RunRecord, run_experiment
    >>> from rlsdrive.run.options import RobotSetup
    >>> from rlsdrive.sim import SimulatedRobot
    >>> robot = SimulatedRobot("cement", seed=0, plant="reference")
    >>> record = run_experiment("feedback", robot, robot, robot=RobotSetup.simulated(robot))
    >>> file = pathlib.Path(tempfile.mkdtemp()) / "run.jsonl"
    >>> record.save(file)
    >>> RunRecord.load(file) == record
    True
    """

    header: RunHeader
    waypoints: tuple[WaypointRecord, ...]
    segments: tuple[SegmentRecord, ...]
    end: str | None = None

    @property
    def has_truth(self) -> bool:
        """Whether true poses were recorded (simulation)."""
        return all(w.true is not None for w in self.waypoints)

    @property
    def estimates(self) -> tuple[tuple[float, KinematicParams], ...]:
        """(time, estimate) after every applied update."""
        return tuple((s.t_end, s.estimate) for s in self.segments if s.estimate is not None)

    @property
    def true_params_along(self) -> tuple[tuple[float, KinematicParams], ...]:
        """(time, the robot's true parameters) after every segment, where a truth source gave them."""
        return tuple((s.t_end, s.true_params) for s in self.segments if s.true_params is not None)

    def save(self, file: str | Path) -> None:
        """Write the record as JSON Lines."""
        with Path(file).open("w", encoding="utf-8") as stream:
            for line in self.to_lines():
                stream.write(line + "\n")

    def to_lines(self) -> Iterator[str]:
        """Return the record's JSON Lines, header first."""
        return record_lines(self.header, self.waypoints, self.segments, self.end)

    @classmethod
    def load(cls, file: str | Path) -> RunRecord:
        """Read a record written by `save` (or a journal); anything else raises `RecordFormatError`."""
        path = Path(file)
        problem = checks.file_problem(path)
        if problem:
            raise RecordFormatError(f"{file}: {problem}")
        try:
            with path.open(encoding="utf-8") as stream:
                return cls.from_lines(stream, source=str(file))
        except UnicodeDecodeError as error:
            raise RecordFormatError(f"{file}: not UTF-8 text (byte {error.start})") from error

    @classmethod
    def from_lines(cls, lines: Iterator[str] | list[str], source: str = "<record>") -> RunRecord:
        """Parse JSON Lines into a record."""
        return cls(*parse_lines(lines, source))
