"""Outputs in the way, outputs that cannot be replaced, a standard output that cannot be written.

A file or folder inside `--out` of the wrong kind (or read-only) is refused before any work, in
one line, exit 2, nothing written; a standard output on /dev/full is said in one line, exit 1,
no traceback (the interpreter's flush at exit included).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from rlsdrive.cli import main

_COMPARE = ["compare", "--runs", "1", "--surfaces", "carpet", "--methods", "rls"]
_SWEEP = ["sweep", "--grid", "lam=0.9", "--heatmap", "lam,delta", "--grid", "delta=1"]

IN_THE_WAY = [
    (_COMPARE, "figures", "file"),
    (_COMPARE, "records", "file"),
    (_COMPARE, "report.md", "folder"),
    (_COMPARE, "results.json", "folder"),
    (_COMPARE, "results.xlsx", "folder"),
    (_COMPARE, "figures/carpet_positions.png", "folder"),
    (_COMPARE, "figures/carpet_rls_estimates.png", "folder"),
    (_COMPARE, "records/carpet_rls_seed0.jsonl", "folder"),
    ([*_COMPARE, "--localization", "raw,ekf"], "localization.md", "folder"),
    (["run"], "record.jsonl", "folder"),
    (["run"], "trajectory.png", "folder"),
    (["run"], "estimates.png", "folder"),
    (_SWEEP, "sweep.csv", "folder"),
    (_SWEEP, "sweep.json", "folder"),
    (_SWEEP, "sweep.parquet", "folder"),
    (_SWEEP, "cells", "file"),
    (_SWEEP, "heatmap-true_mean_position_error_m-lam-delta.png", "folder"),
    (["umbmark"], "umbmark.png", "folder"),
    (["paper", "kachour2017", "--floors", "carpet"], "paper-path-carpet.png", "folder"),
    (["bench", "--fake", "--surfaces", "carpet", "--methods", "rls"], "records", "file"),
]


@pytest.mark.parametrize(
    ("command", "name", "kind"), IN_THE_WAY, ids=[f"{c[0]}:{n}" for c, n, _ in IN_THE_WAY]
)
def test_an_output_in_the_way_is_refused_before_any_work(
    command: list[str], name: str, kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    (out / name).parent.mkdir(parents=True, exist_ok=True)
    if kind == "folder":
        (out / name).mkdir()
    else:
        (out / name).write_text("in the way\n")
    before = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    assert main([*command, "--out", str(out)]) == 2
    stdout, err = capsys.readouterr()
    what = "a folder" if kind == "file" else "a regular file"
    # a record's file is checked in records/, the others as named inside --out
    folder, shown = (out / "records", name[len("records/") :]) if name.startswith("records/") else (out, name)
    assert err == f"rlsdrive: error: --out {folder}: {shown} is in the way: it exists and is not {what}\n"
    assert stdout == ""
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*")) == before


def test_an_mcap_folder_s_file_in_the_way(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "m" / "carpet_rls_seed0.mcap").mkdir(parents=True)
    assert main([*_COMPARE, "--out", str(tmp_path / "o"), "--mcap", str(tmp_path / "m")]) == 2
    _, err = capsys.readouterr()
    assert err == (
        f"rlsdrive: error: --mcap {tmp_path / 'm'}: carpet_rls_seed0.mcap is in the way: "
        "it exists and is not a regular file\n"
    )


def test_run_s_mcap_onto_its_own_record_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r"
    assert main(["run", "--out", str(out), "--mcap", str(out / "record.jsonl")]) == 2
    _, err = capsys.readouterr()
    assert (
        err
        == f"rlsdrive: error: --mcap {out / 'record.jsonl'}: is one of the run's own files in --out {out}\n"
    )


def _as_nobody() -> dict[str, int]:
    """Run as an unprivileged user where this is root (root writes a read-only file regardless);
    skipped where that user cannot run this interpreter (one under /root)."""
    if os.geteuid() != 0:
        return {}
    nobody = {"user": 65534, "group": 65534}
    try:
        subprocess.run([sys.executable, "-c", "pass"], check=True, timeout=60, cwd="/", **nobody)  # type: ignore[arg-type]
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("root, and an unprivileged user cannot run this interpreter")
    return nobody


def test_a_read_only_output_is_refused_before_any_work() -> None:
    user = _as_nobody()
    folder = Path(tempfile.mkdtemp(prefix="rlsdrive-ro-"))
    try:
        os.chmod(folder, 0o777)
        out = folder / "out"
        out.mkdir()
        os.chmod(out, 0o777)
        (out / "results.json").write_text("{}\n")
        os.chmod(out / "results.json", 0o444)
        result = subprocess.run(
            [sys.executable, "-m", "rlsdrive.cli", *_COMPARE, "--no-records", "--out", str(out)],
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
            cwd=folder,
            **user,  # type: ignore[arg-type]
        )
        assert result.returncode == 2, result.stderr
        assert result.stderr == (
            f"rlsdrive: error: --out {out}: results.json is read-only: it would be replaced\n"
        )
        assert sorted(p.name for p in out.iterdir()) == ["results.json"]
        assert (out / "results.json").read_text() == "{}\n"
    finally:
        shutil.rmtree(folder)


FULL_OUTPUT = [
    ["paths", "show", "thesis"],
    ["sim", "surfaces"],
    ["export", "ros2-control", "--umbmark", "{u}"],
    [
        "compare",
        "--runs",
        "1",
        "--surfaces",
        "carpet",
        "--methods",
        "open-loop",
        "--no-records",
        "--out",
        "{t}/c",
    ],
]


@pytest.fixture(scope="module")
def umbmark_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("umbmark")
    assert main(["umbmark", "--runs", "1", "--out", str(folder)]) == 0
    return folder / "umbmark.json"


@pytest.mark.parametrize("command", FULL_OUTPUT, ids=lambda c: c[0])
def test_a_full_standard_output_is_said_in_one_line(
    command: list[str], tmp_path: Path, umbmark_json: Path
) -> None:
    argv = [a.replace("{t}", str(tmp_path)).replace("{u}", str(umbmark_json)) for a in command]
    with open("/dev/full", "w") as full:
        result = subprocess.run(
            [sys.executable, "-m", "rlsdrive.cli", *argv],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            check=False,
        )
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if not line.startswith("wrote ")]
    assert lines == ["rlsdrive: cannot write to standard output: No space left on device"], result.stderr
