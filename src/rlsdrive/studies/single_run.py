"""One run on the simulated robot, as `rlsdrive run` drives it (the dashboard drives the same)."""

from __future__ import annotations

from pathlib import Path as FilePath
from typing import Any

from rlsdrive.paths import Path
from rlsdrive.run.config import ExperimentConfig
from rlsdrive.run.methods import Method, method_spec
from rlsdrive.run.record import RunListener, RunRecord
from rlsdrive.run.simulate import sensor_noise, simulate
from rlsdrive.sim.models import SensorModel, get_surface
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.studies.comparison import umbmark_calibration

__all__ = ["simulated_run"]


def simulated_run(
    method: Method | str,
    surface: str,
    seed: int,
    path: Path | None,
    config: ExperimentConfig,
    sensors: SensorModel,
    *,
    journal: str | FilePath | None = None,
    listener: RunListener | None = None,
    robot_options: dict[str, Any] | None = None,
) -> tuple[RunRecord, SimulatedRobot]:
    """Run `method` on `surface` with `seed`, calibrated first on the simulator when the method needs it
    (`umbmark_calibration`), the filters told the sensors' noise (`sensor_noise`)."""
    spec, floor = method_spec(method), get_surface(surface)
    calibration = umbmark_calibration(floor, seed) if spec.calibrated else None
    return simulate(
        spec.method,
        floor,
        seed,
        path,
        config=sensor_noise(config, sensors),
        params=spec.start.params(calibration),
        robot_options={"sensors": sensors, **(robot_options or {})},
        journal=journal,
        listener=listener,
    )
