"""A full disk, simulated: every file the command writes limited to a size (RLIMIT_FSIZE, SIGXFSZ
ignored, so that a write past it fails with EFBIG as on a full disk), in a real process.

Each case must end with status 1, one line on stderr naming the file that could not be written,
no traceback, and no file cut at the limit under its real name (a file written whole goes to a
temporary beside it and is renamed once complete); only a journal, appended as the run goes,
keeps what it has, and loads.
"""

from __future__ import annotations

import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from rlsdrive.run.record import RunRecord


def _limited(limit: int, cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    def limit_files() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run(
        [sys.executable, "-m", "rlsdrive.cli", *args],
        cwd=cwd,
        preexec_fn=limit_files,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


def _assert_one_line_naming(result: subprocess.CompletedProcess[str], file: str) -> None:
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert result.stderr.startswith(f"rlsdrive: cannot write {file}: File too large"), result.stderr


def _nothing_cut(folder: Path, limit: int, journal: str | None = None) -> None:
    """No temporary left, and no file but the journal at the limit: none pretends to be whole."""
    files = [p for p in folder.rglob("*") if p.is_file()]
    assert not [p for p in files if p.name.endswith(".part")]
    assert not [p for p in files if p.stat().st_size >= limit and p.name != journal]


@pytest.fixture(scope="module")
def record(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("whole")
    result = _limited(resource.RLIM_INFINITY, folder, "run", "--out", "r")
    assert result.returncode == 0, result.stderr
    return folder / "r" / "record.jsonl"


def test_run_keeps_the_journal_it_could_write(tmp_path: Path) -> None:
    result = _limited(20_000, tmp_path, "run", "--out", "r")
    assert result.returncode == 1
    assert result.stderr == (
        "rlsdrive: cannot write r/record.jsonl: File too large; the record keeps the lines written before\n"
    )
    journal = RunRecord.load(tmp_path / "r" / "record.jsonl")  # cut mid-line: loads what was whole
    assert journal.end is None and 0 < len(journal.segments) < 28
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["record.jsonl"]


def test_run_s_figures_are_whole_or_absent(tmp_path: Path, record: Path) -> None:
    limit = record.stat().st_size + 1000  # the journal fits, the error figure does not
    result = _limited(limit, tmp_path, "run", "--out", "r")
    _assert_one_line_naming(result, "r/errors.png")
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["record.jsonl", "trajectory.png"]
    assert RunRecord.load(tmp_path / "r" / "record.jsonl").end == "completed"
    _nothing_cut(tmp_path, limit)


def test_run_with_mcap(tmp_path: Path) -> None:
    result = _limited(20_000, tmp_path, "run", "--out", "r", "--mcap", "m/run.mcap")
    assert result.returncode == 1 and result.stderr.startswith("rlsdrive: cannot write r/record.jsonl")
    assert not (tmp_path / "m" / "run.mcap").exists()


def test_convert(tmp_path: Path, record: Path) -> None:
    result = _limited(10_000, tmp_path, "convert", str(record), "--mcap", "c/run.mcap")
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("rlsdrive: cannot write c/run.mcap: MCAP error"), result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert list((tmp_path / "c").iterdir()) == []


def test_compare_s_figures(tmp_path: Path) -> None:
    args = ("compare", "--runs", "2", "--surfaces", "carpet", "--methods", "rls", "--out", "c")
    result = _limited(20_000, tmp_path, *args)
    _assert_one_line_naming(result, "c/figures/carpet_positions.png")
    _nothing_cut(tmp_path, 20_000)


def test_compare_s_workbook_written_in_its_own_process(tmp_path: Path) -> None:
    # 40 runs: the workbook (some 87 kB) is the one file past the limit; it is written in a forked
    # process, which must say so through its parent in one line, its writer's panic kept quiet.
    args = ("compare", "--runs", "40", "--surfaces", "carpet", "--methods", "rls", "--no-records")
    result = _limited(60_000, tmp_path, *args, "--out", "c")
    _assert_one_line_naming(result, "c/results.xlsx")
    assert not (tmp_path / "c" / "results.xlsx").exists()
    assert (tmp_path / "c" / "results.json").exists()
    _nothing_cut(tmp_path, 60_000)


def test_umbmark_json(tmp_path: Path) -> None:
    result = _limited(1000, tmp_path, "umbmark", "--runs", "2", "--out", "u", "--json", "u/copy.json")
    _assert_one_line_naming(result, "u/umbmark.json")
    assert list((tmp_path / "u").iterdir()) == []


def test_export_out(tmp_path: Path, record: Path) -> None:
    result = _limited(300, tmp_path, "export", "ros2-control", "--record", str(record), "--out", "ddc.yaml")
    _assert_one_line_naming(result, "ddc.yaml")
    assert not (tmp_path / "ddc.yaml").exists()


# sweep.json is some 3.4 kB (every component's settings), sweep.parquet some 7.5 kB: each limit stops one
@pytest.mark.parametrize(("limit", "file"), [(1000, "s/sweep.json"), (5000, "s/sweep.parquet")])
def test_sweep(tmp_path: Path, limit: int, file: str) -> None:
    pytest.importorskip("pyarrow")
    result = _limited(limit, tmp_path, "sweep", "--grid", "lam=0.9,0.95", "--runs", "2", "--out", "s")
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith(f"rlsdrive: cannot write {file}: "), result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert not [
        p
        for p in (tmp_path / "s").iterdir()
        if p.name in ("sweep.csv", "sweep.parquet") and p.stat().st_size >= limit
    ]
