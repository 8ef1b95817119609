"""A worker process that dies (SIGKILL, as the out-of-memory killer sends) is never waited for: its
unfinished tasks are done again once, with the same results, and a second death is reported."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rlsdrive.run.pool import LostWorkError, LostWorkerWarning, parallel_map
from tests.processes import children

_MARK = "RLSDRIVE_TEST_MARK"


def _square_or_die(item: int) -> int:
    """Kills its own worker at item 7: once (while the file named by $RLSDRIVE_TEST_MARK is not
    there yet), or every time (when no file is named)."""
    if item == 7:
        mark = os.environ.get(_MARK)
        if not mark or not os.path.exists(mark):
            if mark:
                Path(mark).write_text("died\n")
            os.kill(os.getpid(), signal.SIGKILL)
    return item * item


def test_a_killed_worker_s_tasks_are_done_again_with_the_same_results(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(_MARK, str(tmp_path / "mark"))
    ticks: list[None] = []
    with pytest.warns(LostWorkerWarning, match=r"^a worker process was killed by SIGKILL .*done again"):
        results = parallel_map(_square_or_die, list(range(40)), jobs=2, progress=lambda: ticks.append(None))
    assert results == [k * k for k in range(40)]
    assert len(ticks) == 40  # each task counted once, done again or not
    assert (tmp_path / "mark").read_text() == "died\n"


def test_a_worker_killed_again_is_reported_not_waited_for(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(_MARK, raising=False)
    killed = r"a worker process was killed by SIGKILL \(what the out-of-memory killer sends\)"
    twice = rf"^worker processes died twice \({killed}; then {killed}\): \d+ of 40 tasks were not done$"
    with pytest.warns(LostWorkerWarning), pytest.raises(LostWorkError, match=twice):
        parallel_map(_square_or_die, list(range(40)), jobs=2)


# The command line: a real `compare --jobs 2`, one of its real workers killed from outside.


def _wait_for_workers(pid: int, besides: set[int] = frozenset(), timeout: float = 120.0) -> set[int]:  # type: ignore[assignment]
    """The parent's two live worker processes, other than `besides`, once both are there."""
    deadline = time.monotonic() + timeout
    while len(workers := set(children(pid, zombies=False)) - besides) < 2:
        assert time.monotonic() < deadline, "timed out waiting for the workers"
        time.sleep(0.02)
    return workers


def _compare(out: Path, runs: int) -> list[str]:
    """`compare` on the Python plant: slow enough runs (some 50 ms each) that a kill lands mid-batch."""
    return [
        sys.executable, "-m", "rlsdrive.cli", "compare", "--methods", "rls", "--surfaces", "carpet",
        "--runs", str(runs), "--jobs", "2", "--plant", "reference", "--out", str(out),
    ]  # fmt: skip


def test_compare_survives_a_killed_worker_with_the_same_results(tmp_path: Path) -> None:
    runs = 120
    process = subprocess.Popen(
        _compare(tmp_path / "killed", runs), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    os.kill(min(_wait_for_workers(process.pid)), signal.SIGKILL)
    _, err = process.communicate(timeout=600)
    assert process.returncode == 0, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        "rlsdrive: warning: a worker process was killed by SIGKILL (what the out-of-memory killer sends): "
        "its unfinished tasks ("
    ), err
    assert lines[0].endswith(f" of {runs}) are done again in new worker processes")
    assert len(list((tmp_path / "killed" / "records").iterdir())) == runs
    quiet = subprocess.run(_compare(tmp_path / "quiet", runs), capture_output=True, text=True, timeout=600)
    assert quiet.returncode == 0 and quiet.stderr == ""
    for name in ("results.json", "results.csv"):
        assert (tmp_path / "killed" / name).read_bytes() == (tmp_path / "quiet" / name).read_bytes()
    assert json.loads((tmp_path / "killed" / "results.json").read_text())  # a whole document


def test_compare_reports_workers_killed_twice_in_one_line(tmp_path: Path) -> None:
    process = subprocess.Popen(
        _compare(tmp_path / "out", 400), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    first = _wait_for_workers(process.pid)
    os.kill(min(first), signal.SIGKILL)
    os.kill(min(_wait_for_workers(process.pid, besides=first)), signal.SIGKILL)  # the new pool's
    _, err = process.communicate(timeout=600)
    assert process.returncode == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 2 and "Traceback" not in err, err
    assert lines[0].startswith("rlsdrive: warning: a worker process was killed by SIGKILL")
    assert lines[1].startswith(
        "rlsdrive: worker processes died twice (a worker process was killed by SIGKILL"
    )
    assert lines[1].endswith(" of 400 tasks were not done")
    assert not (tmp_path / "out" / "results.json").exists()
