"""Kills and signals: a run's record survives them, a comparison's workers die with it."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path as FilePath

import pytest

from rlsdrive.run.record import RunRecord


def _long_path(folder: FilePath, waypoints: int = 2000) -> FilePath:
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


def _wait_for(condition, timeout: float = 30.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def _segments_so_far(record: FilePath) -> int:
    return record.read_text().count('"type":"segment"') if record.exists() else 0


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = FilePath(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _alive(pid: int) -> bool:
    try:
        state = FilePath(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_sigterm_ends_a_run_with_its_record_closed_and_status_143(tmp_path: FilePath) -> None:
    record = tmp_path / "out" / "record.jsonl"
    process = _start(
        "run", "--method", "rls", "--path", str(_long_path(tmp_path)), "--out", str(tmp_path / "out")
    )
    _wait_for(lambda: _segments_so_far(record) >= 20)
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
def test_a_killed_run_leaves_a_record_that_loads(tmp_path: FilePath, seed: int) -> None:
    record = tmp_path / "out" / "record.jsonl"
    process = _start(
        "run", "--method", "rls", "--path", str(_long_path(tmp_path)), "--out", str(tmp_path / "out")
    )
    _wait_for(lambda: _segments_so_far(record) >= 5)
    time.sleep(random.Random(seed).uniform(0.0, 1.5))  # a random moment of the run
    process.kill()
    process.communicate(timeout=30)
    loaded = RunRecord.load(record)
    assert loaded.end is None  # killed: no end line, but every whole line is there
    assert len(loaded.segments) >= 5
    assert [s.index for s in loaded.segments] == list(range(len(loaded.segments)))
    assert all(w.index <= loaded.segments[-1].target for w in loaded.waypoints)


@pytest.mark.parametrize("how", [signal.SIGTERM, signal.SIGKILL])
def test_a_comparison_s_workers_die_with_it(tmp_path: FilePath, how: signal.Signals) -> None:
    process = _start(
        "compare", "--methods", "rls", "--surfaces", "carpet", "--runs", "2000", "--jobs", "2",
        "--no-records", "--out", str(tmp_path / "out"),
    )  # fmt: skip
    _wait_for(lambda: len([c for c in _children(process.pid) if _alive(c)]) >= 2)
    workers = [c for c in _children(process.pid) if _alive(c)]
    time.sleep(0.5)
    os.kill(process.pid, how)
    process.communicate(timeout=30)
    # Each worker holds a chunk of 125 runs (several seconds): an orphan would finish it first.
    _wait_for(lambda: not any(_alive(w) for w in workers), timeout=3.0)
    assert process.returncode == (143 if how is signal.SIGTERM else -signal.SIGKILL)
