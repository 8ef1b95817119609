"""Importing rlsdrive does nothing but define names: no backend chosen, no file read."""

import importlib
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

from rlsdrive import RunRecord, run_experiment
from rlsdrive.run.options import RobotSetup
from tests.kinematic_robot import KinematicRobot

ROOT = Path(__file__).resolve().parent.parent


def _run(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return done.stdout.strip()


def test_importing_everything_chooses_no_matplotlib_backend_and_reads_no_preset() -> None:
    code = (
        "import matplotlib, pkgutil, importlib, rlsdrive\n"
        "for m in pkgutil.walk_packages(rlsdrive.__path__, 'rlsdrive.'):\n"
        "    if not m.name.endswith('__main__'): importlib.import_module(m.name)\n"
        "from rlsdrive.sim import surface_presets as models\n"
        "print(matplotlib.rcParams._get_backend_or_none(), models.surfaces.cache_info().currsize)"
    )
    assert _run(code) == "None 0"
    # Negative control: the probe sees a backend chosen at import, and presets once read.
    code = "import matplotlib; matplotlib.use('Agg'); print(matplotlib.rcParams._get_backend_or_none())"
    assert _run(code) == "Agg"
    assert (
        _run(
            "from rlsdrive.sim import surface_presets as models; "
            "models.surfaces(); print(models.surfaces.cache_info().currsize)"
        )
        == "1"
    )


HEAVY = ("numba", "scipy", "matplotlib", "filterpy", "starlette", "serial", "foxglove", "rustpy_xlsxwriter")
"""What a light entry point must not load: the compiler, the science and plotting stacks, the
dashboard's server, the drivers' serial stack, the MCAP and workbook writers."""

PROBE = "import sys\n{code}\nprint(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r})))"


def _loaded(code: str) -> str:
    return _run(PROBE.format(code=code, heavy=HEAVY))


def test_the_package_the_record_and_the_command_line_help_load_no_heavy_library(tmp_path: Path) -> None:
    assert _loaded("import rlsdrive") == "[]"
    record = tmp_path / "record.jsonl"
    robot = KinematicRobot()
    run_experiment("rls", robot, robot, robot=RobotSetup(clock=robot)).save(record)
    load = f"from rlsdrive.run.record import RunRecord\nprint(len(RunRecord.load({str(record)!r}).segments))"
    assert _loaded(load).splitlines() == [str(len(RunRecord.load(record).segments)), "[]"]
    for argv in (["--help"], ["--version"]):
        code = f"from rlsdrive.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass"
        assert _loaded(code).splitlines()[-1] == "[]", argv
    # Negative control: the probe sees what a command that simulates loads.
    drive = "from rlsdrive import DriveCommand, WheelSpeeds\nfrom rlsdrive.sim import SimulatedRobot\n"
    drive += "SimulatedRobot('cement', 0).drive(DriveCommand(WheelSpeeds(1.0, 1.0), 0.1))"
    assert "numba" in _loaded(drive)


def test_every_lazily_exported_name_is_there_and_an_unknown_one_is_refused() -> None:
    import rlsdrive

    packages = [
        "rlsdrive",
        *(m.name for m in pkgutil.walk_packages(rlsdrive.__path__, "rlsdrive.") if m.ispkg),
    ]
    lazy = [m for m in map(importlib.import_module, packages) if getattr(m, "__getattr__", None)]
    assert {m.__name__ for m in lazy} >= {"rlsdrive", "rlsdrive.sim", "rlsdrive.localization"}
    for module in lazy:
        for name in module.__all__:
            assert getattr(module, name) is not None, (module.__name__, name)
            assert name in dir(module)
    with pytest.raises(AttributeError, match=r"module 'rlsdrive\.sim' has no attribute 'SimulatedRobbot'"):
        _ = rlsdrive.sim.SimulatedRobbot  # type: ignore[attr-defined]
