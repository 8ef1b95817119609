"""`sweep`, `paper` and `dashboard` take `--plant` as `run` does: the plant chosen integrates their robots."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from rlsdrive.cli import main
from rlsdrive.dashboard import targets
from rlsdrive.dashboard.targets import RunRequest, SimulatorTarget
from rlsdrive.paths import thesis_path
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim import robot
from rlsdrive.sim.plant import Plant
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.sensor_models import SENSORS
from tests.processes import interruptible


@pytest.fixture
def built(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Count the reference plants built in this process (the commands below run with --jobs 1)."""
    made: list[str] = []

    class Counted(Plant):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            made.append("reference")
            super().__init__(*args, **kwargs)

    monkeypatch.setitem(robot._PLANTS, PlantKind.REFERENCE, Counted)
    return made


@pytest.fixture
def short_path(tmp_path: Path) -> Path:
    file = tmp_path / "short.csv"
    file.write_text("0,0\n0.5,0\n")
    return file


def test_a_sweep_runs_on_the_plant_given_stores_it_and_refuses_another_to_resume(
    tmp_path: Path, short_path: Path, built: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweep"
    argv = ["sweep", "--grid", "lam=0.95", "--runs", "1", "--jobs", "1", "--path", str(short_path)]
    assert main([*argv, "--plant", "reference", "--out", str(out)]) == 0
    assert "on the reference plant" in capsys.readouterr().out
    assert len(built) == 1  # the one run's robot
    assert json.loads((out / "sweep.json").read_text())["plant"] == "reference"
    assert main([*argv, "--plant", "compiled", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "a sweep on the reference plant: resume it with --plant reference" in err
    assert main([*argv, "--plant", "reference", "--out", str(out)]) == 0  # the same sweep: resumed, done
    assert len(built) == 1


def test_a_sweep_json_without_a_plant_is_the_compiled_plants(tmp_path: Path) -> None:
    from rlsdrive.studies.sweep import Sweep, SweepError, parse_grid

    sweep = Sweep(parse_grid(["lam=0.95"]), tmp_path, runs=1)
    sweep.prepare()
    manifest = tmp_path / "sweep.json"
    old = json.loads(manifest.read_text())
    del old["plant"]  # as a sweep written before the plant was stored
    manifest.write_text(json.dumps(old))
    assert sweep.prepare() == [0]
    with pytest.raises(SweepError, match="a sweep on the compiled plant"):
        Sweep(parse_grid(["lam=0.95"]), tmp_path, runs=1, plant=PlantKind.REFERENCE).prepare()


def test_the_paper_builds_its_true_robot_on_the_plant_given_and_says_which(
    tmp_path: Path, built: list[str]
) -> None:
    argv = ["paper", "kachour2017", "--runs", "2", "--floors", "plywood", "--jobs", "1"]
    assert main([*argv, "--plant", "reference", "--out", str(tmp_path)]) == 0
    assert len(built) == 1  # one true robot per floor
    data = json.loads((tmp_path / "paper.json").read_text())
    assert data["floors"]["plywood"]["plant"] == "reference"


def test_the_dashboards_simulator_drives_the_plant_given(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[object] = []

    def simulated_run(*args: Any, robot_options: Any, **kwargs: Any) -> Any:
        seen.append(robot_options.plant)
        raise RuntimeError("enough")

    monkeypatch.setattr(targets, "simulated_run", simulated_run)
    target = SimulatorTarget(1.0, ExperimentConfig(), SENSORS, PlantKind.REFERENCE)
    assert "reference plant" in target.description
    request = RunRequest(Method.RLS, "carpet", thesis_path(), 0)
    with pytest.raises(RuntimeError, match="enough"):
        target.run(request, Path("unused.jsonl"), None, lambda sample: None)  # type: ignore[arg-type]
    assert seen == [PlantKind.REFERENCE]


def test_the_dashboard_command_says_which_plant_it_drives(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "rlsdrive.cli", "dashboard", "--port", "0", "--out", str(tmp_path)]
    with interruptible():
        process = subprocess.Popen(
            [*command, "--plant", "reference"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
    try:
        assert process.stdout is not None
        first = process.stdout.readline()
        assert first.startswith("rlsdrive dashboard driving simulator (reference plant, 1x real time)"), first
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(15) == 130
