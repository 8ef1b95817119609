"""The core installs and works alone: numpy and scipy, no extra (issue 28).

The package is built as a wheel and installed into a new virtual environment with its
declared dependencies only; there an estimator learns a known model, the runner drives a
robot of the script's own and its record survives a save and a load, the simulator runs on its
Python plant, and a command whose extra is absent says which to install.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TRUE = (1.04, 0.97, 0.95, 1.02)


def _pip(python: Path, *args: str) -> None:
    subprocess.run([str(python), "-m", "pip", "--quiet", "--disable-pip-version-check", *args], check=True)


@pytest.fixture(scope="module")
def core(tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = tmp_path_factory.mktemp("core")
    _pip(Path(sys.executable), "wheel", "--no-deps", "--wheel-dir", str(where / "wheel"), str(ROOT))
    subprocess.run([sys.executable, "-m", "venv", str(where / "venv")], check=True)
    python = where / "venv" / "bin" / "python"
    wheel = next((where / "wheel").glob("rlsdrive-*.whl"))
    _pip(python, "install", str(wheel))  # with its dependencies: the core's alone
    return python


def test_the_core_alone_estimates_runs_a_robot_of_its_own_and_keeps_its_record(
    core: Path, tmp_path: Path
) -> None:
    installed = subprocess.run(
        [str(core), "-m", "pip", "list", "--format=json"], capture_output=True, text=True, check=True
    )
    names = {p["name"].lower() for p in json.loads(installed.stdout)} - {"pip", "setuptools"}
    assert names == {"rlsdrive", "numpy", "scipy"}
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run(
        [str(core), str(ROOT / "tests" / "packaging" / "core_script.py"), str(tmp_path / "run.jsonl")],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert set(result["missing"]) == {"numba", "matplotlib", "orjson", "yaml", "tqdm", "starlette", "serial",
                                      "foxglove", "filterpy"}  # fmt: skip
    assert result["estimate"] == pytest.approx(TRUE, abs=1e-3)  # the robot's true model, learnt
    assert result["round_trip"] and result["segments"] >= 14  # a translation, at least, per leg
    assert result["final_error_m"] < 0.05  # RLS brings the robot to the path's end
    assert result["simulated"] == "completed"  # the simulator's Python plant needs no numba


def test_a_command_whose_extra_is_not_installed_names_it(core: Path, tmp_path: Path) -> None:
    command = core.parent / "rlsdrive"
    version = subprocess.run([str(command), "--version"], capture_output=True, text=True, cwd=tmp_path)
    assert version.returncode == 0 and version.stdout.startswith("rlsdrive ")
    done = subprocess.run([str(command), "run"], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr == "rlsdrive: error: run needs matplotlib: pip install 'rlsdrive[plots]'\n"
    assert list(tmp_path.iterdir()) == []
