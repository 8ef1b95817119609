"""Two commands, one output folder: the second refused in one line naming the folder and the
holder's pid; and two runs started in the same second get folders of their own."""

from __future__ import annotations

import argparse
import datetime as dt
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from rlsdrive.cli import edge, main
from rlsdrive.cli.edge import LOCK_NAME, UsageError, locked_folder, output_folder
from tests.processes import interruptible


@pytest.fixture
def dashboard(tmp_path: Path):  # type: ignore[no-untyped-def]
    """A real dashboard holding `tmp_path / "out"`, ready (it printed its address)."""
    out = tmp_path / "out"
    with interruptible():
        process = subprocess.Popen(
            [sys.executable, "-m", "rlsdrive.cli", "dashboard", "--port", "0", "--out", str(out)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
    assert process.stdout is not None
    for line in process.stdout:  # blocks until the line comes (or the process ends)
        if line.startswith("open "):
            break
    else:
        pytest.fail(f"the dashboard did not start: {process.stderr.read() if process.stderr else ''}")
    yield out, process
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=60)


@pytest.mark.parametrize(
    "command",
    [
        ["compare", "--runs", "1", "--surfaces", "carpet", "--methods", "rls"],
        ["run"],
        ["sweep", "--grid", "lam=0.9"],
        ["dashboard", "--port", "0"],
        ["umbmark"],
    ],
    ids=lambda c: c[0],
)
def test_a_second_command_into_a_held_folder_is_refused_naming_the_holder(
    dashboard: tuple[Path, subprocess.Popen[str]], command: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    out, process = dashboard
    before = sorted(p.name for p in out.iterdir())
    assert main([*command, "--out", str(out)]) == 2
    _, err = capsys.readouterr()
    assert err == (
        f"rlsdrive: error: --out {out}: in use by another rlsdrive (pid {process.pid}); "
        "wait for it or choose another folder\n"
    )
    assert sorted(p.name for p in out.iterdir()) == before  # nothing written by the second
    assert process.poll() is None  # the first goes on


def test_the_lock_is_let_go_and_its_file_removed_when_the_command_ends(tmp_path: Path) -> None:
    with locked_folder(tmp_path):
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()}\n"
        with pytest.raises(UsageError, match="in use by another rlsdrive"), locked_folder(tmp_path):
            pass  # flock: a second open file description of the same process is refused too
    assert not (tmp_path / LOCK_NAME).exists()
    with locked_folder(tmp_path):  # free again
        pass


def test_a_run_into_a_free_folder_leaves_no_lock_file(tmp_path: Path) -> None:
    out = tmp_path / "r"
    assert main(["run", "--out", str(out)]) == 0
    assert LOCK_NAME not in os.listdir(out)


class _FrozenClock(dt.datetime):
    @classmethod
    def now(cls, tz: dt.tzinfo | None = None) -> _FrozenClock:
        return cls(2024, 5, 6, 7, 8, 9)


def test_runs_started_in_the_same_second_get_folders_of_their_own(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(edge, "datetime", _FrozenClock)
    folders = [output_folder(argparse.Namespace(out=None)) for _ in range(3)]
    assert folders == [
        Path("runs/20240506-070809"),
        Path("runs/20240506-070809-2"),
        Path("runs/20240506-070809-3"),
    ]
    assert all(f.is_dir() for f in folders)
