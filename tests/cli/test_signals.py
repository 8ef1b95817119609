"""Kills and signals: a run's record survives them, a comparison's workers die with it."""

from __future__ import annotations

import ctypes
import os
import random
import signal
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from rlsdrive.run.record import RunRecord
from tests.processes import alive, children
from tests.waiting import PATIENCE, wait_for


def _long_path(folder: Path, waypoints: int = 2000) -> Path:
    file = folder / "long.csv"
    file.write_text("".join(f"{k * 0.5},{(k % 2) * 0.5}\n" for k in range(waypoints)))
    return file


def _start(*args: str) -> subprocess.Popen[str]:
    """The command, on the Python plant: runs slow enough to be caught in the middle (compiled, a
    2000-waypoint run drives in about a second and the kill lands on the figures)."""
    return subprocess.Popen(
        [sys.executable, "-m", "rlsdrive.cli", *args, "--plant", "reference"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def _segments_so_far(record: Path) -> int:
    return record.read_text().count('"type":"segment"') if record.exists() else 0


def test_sigterm_ends_a_run_with_its_record_closed_and_status_143(tmp_path: Path) -> None:
    record = tmp_path / "out" / "record.jsonl"
    process = _start(
        "run", "--method", "rls", "--path", str(_long_path(tmp_path)), "--out", str(tmp_path / "out")
    )
    wait_for(lambda: _segments_so_far(record) >= 20, "20 segments in the record")
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=30)
    assert process.returncode == 143
    assert err.strip().splitlines()[-1] == "rlsdrive: terminated (SIGTERM)"
    loaded = RunRecord.load(record)
    assert loaded.end == "Terminated: SIGTERM"
    assert len(loaded.segments) >= 20 and [s.index for s in loaded.segments] == list(
        range(len(loaded.segments))
    )


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_killed_run_leaves_a_record_that_loads(tmp_path: Path, seed: int) -> None:
    record = tmp_path / "out" / "record.jsonl"
    process = _start(
        "run", "--method", "rls", "--path", str(_long_path(tmp_path)), "--out", str(tmp_path / "out")
    )
    # A random moment of the run: after a random number of its segments.
    written = random.Random(seed).randrange(5, 60)
    wait_for(lambda: _segments_so_far(record) >= written, f"{written} segments in the record")
    process.kill()
    process.communicate(timeout=30)
    loaded = RunRecord.load(record)
    assert loaded.end is None  # killed: no end line, but every whole line is there
    assert len(loaded.segments) >= written - 1  # the last one counted may have been cut
    assert [s.index for s in loaded.segments] == list(range(len(loaded.segments)))
    assert all(w.index <= loaded.segments[-1].target for w in loaded.waypoints)


_PR_SET_CHILD_SUBREAPER = 36  # linux/prctl.h


@contextmanager
def _adopting_orphans() -> Iterator[None]:
    """In the block this process adopts its descendants' orphans (a subreaper): a killed parent's
    workers become its children, whose end it can wait for and read."""
    prctl = ctypes.CDLL(None, use_errno=True).prctl
    assert prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    try:
        yield
    finally:
        prctl(_PR_SET_CHILD_SUBREAPER, 0, 0, 0, 0)


def _cpu_ticks(pid: int) -> int:
    """User and system CPU time of `pid` so far, in clock ticks (0 once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0
    return int(fields[11]) + int(fields[12])


def _end_of(pid: int) -> int | None:
    """The wait status of `pid` once it ended, if it is this process's child (adopted); None if it
    is not: its parent reaped it, so it ended before the parent did."""
    status: int | None = None

    def ended() -> bool:
        nonlocal status
        try:
            done, status = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:
            return True
        return done == pid

    wait_for(ended, f"worker {pid} to end")
    return status


@pytest.mark.parametrize("how", [signal.SIGTERM, signal.SIGKILL])
def test_a_comparison_s_workers_die_with_it(tmp_path: Path, how: signal.Signals) -> None:
    with _adopting_orphans():
        process = _start(
            "compare", "--methods", "rls", "--surfaces", "carpet", "--runs", "2000", "--jobs", "2",
            "--no-records", "--out", str(tmp_path / "out"),
        )  # fmt: skip
        wait_for(lambda: len([c for c in children(process.pid) if alive(c)]) >= 2, "two workers")
        workers = [c for c in children(process.pid) if alive(c)]
        # At work (set up, their first runs under way): a tenth of a second of CPU each.
        wait_for(lambda: all(_cpu_ticks(w) >= 10 for w in workers), "the workers at work")
        os.kill(process.pid, how)
        process.communicate(timeout=PATIENCE)
        assert process.returncode == (143 if how is signal.SIGTERM else -signal.SIGKILL)
        # Each worker holds a chunk of runs: an orphan would finish it and exit; these were killed,
        # by the parent before it ended (SIGTERM: it reaped them) or by the kernel as it died.
        ends = [_end_of(w) for w in workers]
    if how is signal.SIGKILL:
        assert all(end is not None and os.WIFSIGNALED(end) for end in ends), ends
    else:
        assert all(end is None or os.WIFSIGNALED(end) for end in ends), ends
