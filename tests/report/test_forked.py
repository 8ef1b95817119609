"""The records writer that `compare` forks (`RecordsAlongside`) dies with its parent and keeps none
of its signal handlers: a real parent process, real signals, the real fork."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from tests.processes import alive, children
from tests.waiting import wait_for

_PARENT = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from rlsdrive.cli import Terminated, _terminate
    from rlsdrive.report.export import records

    def endless(outcomes, folder):  # a writer that would go on for ever
        for k in range(10**9):
            (folder / f"{k}.jsonl").write_text("{}\\n")
            time.sleep(0.02)

    signal = __import__("signal")
    signal.signal(signal.SIGTERM, _terminate)  # the command line's own handler
    records._write_outcomes = endless
    try:
        with records.RecordsAlongside(Path(sys.argv[1])) as writer:
            writer([])
            time.sleep(600)
    except Terminated:
        print("parent: terminated", file=sys.stderr)
        sys.exit(143)
    """
)


def _end(child: int) -> None:
    """A child this test left behind, should it fail, ended."""
    if alive(child):
        os.kill(child, signal.SIGKILL)


def _writing(folder: Path) -> tuple[subprocess.Popen[str], int]:
    """The parent, and its records writer once that has written three files."""
    parent = subprocess.Popen([sys.executable, "-c", _PARENT, str(folder)], stderr=subprocess.PIPE, text=True)
    wait_for(lambda: folder.is_dir() and len(list(folder.iterdir())) >= 3, "three records")
    (child,) = children(parent.pid)
    return parent, child


def test_the_records_writer_dies_with_its_killed_parent(tmp_path: Path) -> None:
    folder = tmp_path / "records"
    parent, child = _writing(folder)
    try:
        parent.kill()
        parent.communicate(timeout=30)
        wait_for(lambda: not alive(child), "the child's end")  # would go on writing for ever, an orphan
        written = len(list(folder.iterdir()))
        assert not alive(child) and len(list(folder.iterdir())) == written
    finally:
        _end(child)


def test_the_records_writer_ends_quietly_when_its_parent_is_terminated(tmp_path: Path) -> None:
    parent, child = _writing(tmp_path / "records")
    try:
        parent.send_signal(signal.SIGTERM)
        _, err = parent.communicate(timeout=30)
        assert parent.returncode == 143
        assert err == "parent: terminated\n"  # no traceback from the child (it had the parent's handler)
        assert not alive(child)
    finally:
        _end(child)
