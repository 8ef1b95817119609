"""The operator's console behind the page: one run at a time, Stop, re-arm, and the dead-man heartbeat.

Framework-free (the web layer, `rlsdrive.dashboard.app`, only carries
messages): everything the page can do is a method here, and everything it
is shown is an event dict handed to `publish` (docs/dashboard.md lists them).
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rlsdrive.analysis.metrics import evaluate, pose_error
from rlsdrive.dashboard.deadman import DeadMan
from rlsdrive.dashboard.settings import RefusedError, Uploads, run_request
from rlsdrive.dashboard.targets import RunRequest, Sample, Target
from rlsdrive.datatypes import Pose
from rlsdrive.hw.watchdog import LINK_TIMEOUT
from rlsdrive.paths import reference_poses
from rlsdrive.report.export import write_run_files
from rlsdrive.run.record import RunHeader, RunRecord, SegmentRecord, WaypointRecord, as_line, pose_line

__all__ = ["HEARTBEAT_TIMEOUT", "STOP_REASON", "Operator", "RunFiles"]

_LOG = logging.getLogger(__name__)

HEARTBEAT_TIMEOUT = LINK_TIMEOUT
"""s: the page that started a run must be heard from this often, or the robot is halted (the
watchdog's window for a lost robot link)."""

STOP_REASON = "operator stop"

Event = dict[str, Any]


@dataclass(frozen=True, slots=True)
class RunFiles:
    """A finished run's folder and the files in it the page may download."""

    folder: Path
    names: tuple[str, ...]


class _Live:
    """The run's `RunListener`: each record line as an event, with the waypoint's errors."""

    def __init__(self, publish: Callable[[Event], None]) -> None:
        self._publish = publish
        self._references: tuple[Pose, ...] = ()

    def header(self, header: RunHeader) -> None:
        self._references = reference_poses(header.path)
        references = [pose_line(p) for p in self._references]
        self._publish({"type": "header", "line": as_line(header), "references": references})

    def waypoint(self, waypoint: WaypointRecord) -> None:
        errors: dict[str, float] = {}
        for kind, pose in (("measured", waypoint.measured), ("true", waypoint.true)):
            if pose is not None and waypoint.index >= 1:
                errors[f"{kind}_position_m"], errors[f"{kind}_heading_rad"] = pose_error(
                    pose, self._references[waypoint.index]
                )
        self._publish({"type": "waypoint", "line": as_line(waypoint), "errors": errors})

    def segment(self, segment: SegmentRecord) -> None:
        self._publish({"type": "segment", "line": as_line(segment)})

    def close(self, reason: str) -> None:
        """Publish the end with the metrics and files, once they are written."""


class Operator:
    """Drives `target` for the page.

    Parameters
    ----------
    target : Target
        The simulator or a bench.
    out : Path
        Where each run's folder (``run-<n>``) is written.
    publish : callable
        Takes every event for the pages (from any thread).
    heartbeat_timeout : float
        The dead-man window, in s (`HEARTBEAT_TIMEOUT`).
    clock : callable
        Wall time for the heartbeat, in s.
    """

    def __init__(
        self,
        target: Target,
        out: Path,
        publish: Callable[[Event], None],
        heartbeat_timeout: float = HEARTBEAT_TIMEOUT,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.target = target
        self.out = out
        self.uploads = Uploads()
        self.runs: dict[int, RunFiles] = {}
        self._publish = publish
        self.deadman = DeadMan(heartbeat_timeout, self.stop, clock)
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._owner: str | None = None
        self._active = False
        self._count = 0

    # -- what the page sees ------------------------------------------------------------------

    def state(self) -> Event:
        """Whether a run goes, whether the robot is halted, and what can be chosen."""
        return {
            "type": "state",
            "target": self.target.description,
            "running": self.running,
            "run": self._count if self.running else None,
            "halted": self.target.halted,
            "methods": [str(m) for m in self.target.methods],
            "floors": list(self.target.floors),
        }

    @property
    def running(self) -> bool:
        """Whether a run is going (until its files are written and its end published)."""
        return self._active

    # -- what the page does ------------------------------------------------------------------

    def start(self, data: dict[str, Any], page: str) -> int:
        """Start the run `data` asks for, owned by `page`; its number. `RefusedError` if a run goes, the
        robot is halted, or a setting is not one this target offers."""
        with self._lock:
            if self.running:
                raise RefusedError(f"run {self._count} is going: wait for its end, or Stop it")
            if self.target.halted is not None:
                raise RefusedError(f"the robot is halted ({self.target.halted}): re-arm it first")
            request = run_request(data, self.target.methods, self.target.floors, self.uploads)
            number, folder = self._new_folder(self._count + 1)
            self._count = number
            self._owner = page
            self._active = True
            self.deadman.arm()
            self._thread = threading.Thread(
                target=self._run, args=(number, request, folder), name=f"dashboard-run-{number}", daemon=True
            )
            self._thread.start()
        _LOG.info("dashboard: run %d started by page %s, into %s", number, page, folder)
        self._publish(self.state())
        return number

    def stop(self, reason: str = STOP_REASON) -> None:
        """Halt the drive base (latched) now (whether or not a run goes); the dead-man has done its part."""
        self.target.halt(reason)
        _LOG.warning("dashboard: the robot halted: %s", reason)
        self.deadman.disarm()
        self._publish(self.state())

    def rearm(self) -> None:
        """Clear the latch; refused while a run goes (it is ending)."""
        if self.running:
            raise RefusedError("the stopped run is still ending: re-arm once it has")
        self.target.rearm()
        _LOG.info("dashboard: the robot re-armed")
        self._publish(self.state())

    def heartbeat(self, page: str) -> None:
        """`page` is alive: if it owns the running run, its dead-man deadline moves on."""
        if self._owner == page:
            self.deadman.beat()

    def disconnected(self, page: str) -> None:
        """Handle a page that went away: if it started the running run, halt the robot now."""
        if self.running and self._owner == page:
            self.stop("the operator's page closed")

    def wait(self, timeout: float | None = None) -> None:
        """Block until the running run (if any) has ended and its files are written."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)

    # -- the run -------------------------------------------------------------------------------

    def _new_folder(self, number: int) -> tuple[int, Path]:
        """Make the first free ``run-<n>`` from `number` on, ours alone (the number and the
        folder): a folder of that name left by another dashboard, or an earlier one, with the same
        ``--out`` is never written into."""
        self.out.mkdir(parents=True, exist_ok=True)
        while True:
            folder = self.out / f"run-{number}"
            try:
                folder.mkdir()
            except FileExistsError:
                number += 1
            else:
                return number, folder

    def _sample(self, sample: Sample) -> None:
        self._publish(
            {
                "type": "pose",
                "t": sample.time,
                "measured": pose_line(sample.measured),
                "true": pose_line(sample.true),
            }
        )

    def _run(self, number: int, request: RunRequest, folder: Path) -> None:
        journal = folder / "record.jsonl"
        end: Event = {"type": "end", "run": number, "metrics": None, "files": [], "reason": "completed"}
        try:
            record, trajectory = self.target.run(request, journal, _Live(self._publish), self._sample)
            end |= self._finish(number, record, trajectory, folder)
        except Exception as error:  # the run's end is the page's to show, whatever it was
            end["reason"] = f"{type(error).__name__}: {error}"
            if journal.exists():
                try:
                    end |= self._finish(number, RunRecord.load(journal), None, folder)
                except Exception:
                    traceback.print_exc()
        finally:
            self.deadman.disarm()
            self._owner = None
            self._active = False
        self._publish(end)
        self._publish(self.state())

    def _finish(
        self,
        number: int,
        record: RunRecord,
        trajectory: tuple[Sequence[float], Sequence[float]] | None,
        folder: Path,
    ) -> Event:
        names = ("record.jsonl", *write_run_files(record, folder, trajectory))
        self.runs[number] = RunFiles(folder, names)
        metrics = None
        if record.end == "completed":
            evaluated = evaluate(record)
            metrics = {
                kind: m.scalars()
                for kind, m in (("measured", evaluated.measured), ("true", evaluated.true))
                if m is not None
            }
        return {"metrics": metrics, "files": [f"/runs/{number}/{name}" for name in names]}
