"""One run on the simulated robot, as `rlsdrive run` drives it (the dashboard drives the same)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from rlsdrive.paths import WaypointPath
from rlsdrive.run.build import start_params
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunListener, RunRecord
from rlsdrive.run.simulate import RobotOptions, sensor_noise, simulate
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.sensor_models import SensorModel
from rlsdrive.sim.surface_presets import get_surface
from rlsdrive.studies.umbmark import umbmark_calibration

__all__ = ["simulated_run"]


def simulated_run(
    method: Method | str,
    surface: str,
    seed: int,
    path: WaypointPath | None,
    config: ExperimentConfig,
    sensors: SensorModel,
    *,
    journal: str | Path | None = None,
    listener: RunListener | None = None,
    robot_options: RobotOptions | None = None,
) -> tuple[RunRecord, SimulatedRobot]:
    """Run `method` on `surface` with `seed`, calibrated first on the simulator when the method needs it
    (`umbmark_calibration`), the filters told the sensors' noise (`sensor_noise`)."""
    chosen, floor = Method.parse(method), get_surface(surface)
    calibration = umbmark_calibration(floor, seed) if chosen.calibrated else None
    return simulate(
        chosen,
        floor,
        seed,
        path,
        config=sensor_noise(config, sensors),
        params=start_params(chosen.start, calibration),
        robot_options=replace(robot_options or RobotOptions(), sensors=sensors),
        journal=journal,
        listener=listener,
    )
