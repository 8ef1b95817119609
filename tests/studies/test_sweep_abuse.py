"""`sweep` refuses, in one line and before any run, what would otherwise fail after all the work or
never end: a grid too large, seeds past the maximum, a damaged sweep folder."""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

import pytest

from rlsdrive.checks import MAX_SEED
from rlsdrive.cli import main
from rlsdrive.studies.sweep import MAX_CELLS, Sweep, parse_grid

_GRID = ["--grid", "lam=0.9,0.95", "--runs", "1"]


def _refused(arguments: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """The one line `sweep` refuses `arguments` with (exit status 2)."""
    assert main(["sweep", *arguments]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1, captured.err
    assert captured.err.startswith("rlsdrive: error: ")
    return captured.err.strip()


def test_a_grid_of_a_million_cells_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    values = ",".join(f"{0.9 + k * 0.001:.3f}" for k in range(100))
    scales = ",".join(str(k + 1) for k in range(100))
    grid = ["--grid", f"lam={values}", "--grid", f"delta={scales}", "--grid", f"noise-scale={scales}"]
    line = _refused([*grid, "--out", str(tmp_path / "s")], capsys)
    assert line == (
        "rlsdrive: error: --grid: 100 x 100 x 100 = 1000000 cells, "
        f"more than the {MAX_CELLS} a sweep may have"
    )
    assert not (tmp_path / "s").exists()


def test_the_largest_grid_allowed_is_accepted(tmp_path: Path) -> None:
    side = ",".join(str(k + 1) for k in range(100))
    sweep = Sweep(parse_grid([f"delta={side}", f"noise-scale={side}"]), tmp_path / "s", runs=1)
    assert len(sweep.cells) == MAX_CELLS == 100 * 100


@pytest.mark.parametrize(("seed", "runs"), [(MAX_SEED, 2), (MAX_SEED - 5, 10), (2**63, 1)])
def test_seeds_past_the_maximum_are_refused_before_any_run(
    seed: int, runs: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _refused(
        ["--grid", "lam=0.9", "--seed", str(seed), "--runs", str(runs), "--out", str(tmp_path / "s")], capsys
    )
    if seed <= MAX_SEED:
        assert line == (
            f"rlsdrive: error: --seed {seed} with --runs {runs}: the runs' seeds {seed} .. {seed + runs - 1} "
            f"must lie in [0, {MAX_SEED}] (2^63 - 1)"
        )
    else:
        assert "--seed" in line  # the option's own check
    assert not (tmp_path / "s").exists()


def test_the_last_seed_allowed_is_accepted(tmp_path: Path) -> None:
    sweep = Sweep(parse_grid(["lam=0.9"]), tmp_path / "s", runs=3, seed=MAX_SEED - 2)
    assert sweep.seed + sweep.runs - 1 == MAX_SEED


def _truncate(file: Path) -> None:
    file.write_bytes(file.read_bytes()[: file.stat().st_size // 2])


def _latin1(file: Path) -> None:
    text = json.loads(file.read_text())
    text["path"] = "caf\u00e9"
    file.write_bytes(json.dumps(text, ensure_ascii=False).encode("latin-1"))


def _folder(file: Path) -> None:
    file.unlink()
    file.mkdir()
    (file / "inside").write_text("{}")


def _nested(file: Path) -> None:
    file.write_text("[" * 200_000 + "]" * 200_000)


def _cells_a_file(file: Path) -> None:
    (file.parent / "cells").rmdir()
    (file.parent / "cells").write_text("not a folder")


def _cell_a_folder(file: Path) -> None:
    (file.parent / "cells" / "00000.csv").mkdir()


def _cell_truncated(file: Path) -> None:
    (file.parent / "cells" / "00001.csv").write_text("lam,seed,completed\n0.95,0,True\n")


_DAMAGES: dict[str, tuple[Callable[[Path], None], str]] = {
    "truncated": (
        _truncate,
        r"sweep\.json: damaged, not a sweep's description \(not JSON: .*\): choose another --out",
    ),
    "empty": (lambda f: f.write_bytes(b""), r"sweep\.json: damaged, not a sweep's description \(not JSON: "),
    "latin-1": (_latin1, r"sweep\.json: damaged, not a sweep's description \(not UTF-8 text\)"),
    # The command's check of its outputs comes first for these two (the sweep's own is the Python API's).
    "a folder": (_folder, r"sweep\.json is in the way: it exists and is not a regular file$"),
    "nested": (_nested, r"sweep\.json: damaged, not a sweep's description \(nested too deeply\)"),
    "cells a file": (
        _cells_a_file,
        r"cells is in the way: it exists and is not a folder$",
    ),
    "a cell a folder": (
        _cell_a_folder,
        r"cells/00000\.csv: not a regular file: delete it to run that cell again$",
    ),
    "a cell truncated": (
        _cell_truncated,
        r"cells/00001\.csv: not a whole cell of this sweep \(a header and 1 rows\): delete it to run",
    ),
}


@pytest.mark.parametrize("damage", list(_DAMAGES))
def test_a_damaged_sweep_folder_is_refused_before_any_run(
    damage: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "s"
    Sweep(parse_grid(["lam=0.9,0.95"]), out, runs=1).prepare()  # what a killed sweep leaves: no cell yet
    spoil, message = _DAMAGES[damage]
    spoil(out / "sweep.json")
    before = sorted(str(p) for p in out.rglob("*"))
    line = _refused([*_GRID, "--out", str(out)], capsys)
    assert re.search(message, line), line
    assert sorted(str(p) for p in out.rglob("*")) == before  # nothing run, nothing written
