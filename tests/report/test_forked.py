"""The records writer that `compare` forks (`RecordsAlongside`) dies with its parent and keeps none
of its signal handlers: a real parent process, real signals, the real fork."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path as FilePath

_PARENT = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from rlsdrive.cli import Terminated, _terminate
    from rlsdrive.report import export

    def endless(outcomes, folder):  # a writer that would go on for ever
        for k in range(10**9):
            (folder / f"{k}.jsonl").write_text("{}\\n")
            time.sleep(0.02)

    signal = __import__("signal")
    signal.signal(signal.SIGTERM, _terminate)  # the command line's own handler
    export._write_outcomes = endless
    try:
        with export.RecordsAlongside(Path(sys.argv[1])) as writer:
            writer([])
            time.sleep(600)
    except Terminated:
        print("parent: terminated", file=sys.stderr)
        sys.exit(143)
    """
)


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


def _wait_for(condition, timeout: float = 30.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def _end(child: int) -> None:
    """A child this test left behind, should it fail, ended."""
    if _alive(child):
        os.kill(child, signal.SIGKILL)


def _writing(folder: FilePath) -> tuple[subprocess.Popen[str], int]:
    """The parent, and its records writer once that has written three files."""
    parent = subprocess.Popen([sys.executable, "-c", _PARENT, str(folder)], stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: folder.is_dir() and len(list(folder.iterdir())) >= 3)
    (child,) = _children(parent.pid)
    return parent, child


def test_the_records_writer_dies_with_its_killed_parent(tmp_path: FilePath) -> None:
    folder = tmp_path / "records"
    parent, child = _writing(folder)
    try:
        parent.kill()
        parent.communicate(timeout=30)
        _wait_for(lambda: not _alive(child))  # would go on writing for ever, an orphan
        written = len(list(folder.iterdir()))
        assert not _alive(child) and len(list(folder.iterdir())) == written
    finally:
        _end(child)


def test_the_records_writer_ends_quietly_when_its_parent_is_terminated(tmp_path: FilePath) -> None:
    parent, child = _writing(tmp_path / "records")
    try:
        parent.send_signal(signal.SIGTERM)
        _, err = parent.communicate(timeout=30)
        assert parent.returncode == 143
        assert err == "parent: terminated\n"  # no traceback from the child (it had the parent's handler)
        assert not _alive(child)
    finally:
        _end(child)
