"""The extras: the table that names them agrees with pyproject.toml, and a missing one is one line."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from rlsdrive.cli import main
from rlsdrive.extras import EXTRAS

ROOT = Path(__file__).resolve().parent.parent
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]

IMPORT_NAMES = {
    "pyserial": "serial",
    "pyyaml": "yaml",
    "foxglove-sdk": "foxglove",
    "rustpy-xlsxwriter": "rustpy_xlsxwriter",
}
"""A distribution whose import name is not its own (dask[distributed] brings both dask and distributed)."""


def _imported(requirement: str) -> set[str]:
    name = re.split(r"[<>=\[; ]", requirement, maxsplit=1)[0].lower()
    if name == "dask":
        return {"dask", "distributed"}
    return {IMPORT_NAMES.get(name, name.replace("-", "_"))}


def test_each_optional_library_is_named_with_the_extra_that_installs_it() -> None:
    extras = PROJECT["optional-dependencies"]
    declared = {
        module: extra
        for extra, requirements in extras.items()
        if extra not in ("all", "fuzz", "bench")
        for requirement in requirements
        for module in _imported(requirement)
    }
    assert declared == EXTRAS
    assert {_imported(r).pop() for r in PROJECT["dependencies"]} == {"numpy", "scipy"}  # the core
    all_of = re.fullmatch(r"rlsdrive\[(.*)\]", extras["all"][0])
    assert all_of is not None and set(all_of.group(1).split(",")) == set(EXTRAS.values()) - {
        "dask",
        "parquet",
    }


@pytest.mark.parametrize(
    ("blocked", "argv", "line"),
    [
        ("matplotlib", ["run"], "run needs matplotlib: pip install 'rlsdrive[plots]'"),
        ("rustpy_xlsxwriter", ["compare"], "compare needs rustpy_xlsxwriter: pip install 'rlsdrive[excel]'"),
        ("yaml", ["export", "ros2-control", "--record", "r.jsonl"], "pip install 'rlsdrive[ros2]'"),
    ],
)
def test_a_command_whose_extra_is_missing_says_which_in_one_line(
    blocked: str, argv: list[str], line: str, tmp_path: Path
) -> None:
    code = f"import sys; sys.modules[{blocked!r}] = None\nfrom rlsdrive.cli import main\n"
    code += f"raise SystemExit(main({argv!r}))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2 and line in done.stderr and done.stderr.startswith("rlsdrive: error: ")
    assert done.stderr.count("\n") == 1 and list(tmp_path.iterdir()) == []  # before any work


def test_with_the_extras_installed_no_command_misses_one(capsys: pytest.CaptureFixture[str]) -> None:
    # the control: here (make test installs every extra) the same command does not stop at the check
    assert main(["export", "ros2-control", "--record", "absent.jsonl"]) == 2
    assert "cannot read the calibration" in capsys.readouterr().err


def test_run_needs_no_mcap_writer_unless_asked_for_one(tmp_path: Path) -> None:
    code = "import sys; sys.modules['foxglove'] = None\nfrom rlsdrive.cli import main\n"
    code += f"raise SystemExit(main(['run', '--out', {str(tmp_path / 'run')!r}]))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "run" / "record.jsonl").is_file()
