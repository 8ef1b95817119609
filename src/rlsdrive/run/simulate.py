"""Runs on the simulated robot: the runner wired to a `SimulatedRobot`."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path as FilePath
from typing import Any

from rlsdrive.datatypes import KinematicParams
from rlsdrive.paths import Path, reference_poses, thesis_path
from rlsdrive.run.config import ExperimentConfig
from rlsdrive.run.methods import Method
from rlsdrive.run.record import FloorResistance, RunListener, RunRecord
from rlsdrive.run.runner import run_experiment
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.sensor_models import SensorModel
from rlsdrive.sim.surface import Floor, Surface

__all__ = ["floor_resistance", "sensor_noise", "simulate"]


def floor_resistance(robot: SimulatedRobot) -> FloorResistance:
    """The rolling resistance of the simulated robot's floor, as the record keeps it (on sand, with
    the sinkage's compaction resistance)."""
    floor, plant = robot.surface, robot.plant
    if isinstance(floor, Surface):
        return FloorResistance((plant.static_resistance(floor),))
    return FloorResistance(tuple(plant.static_resistance(s) for s in floor.surfaces), floor.band)


def sensor_noise(config: ExperimentConfig, sensors: SensorModel) -> ExperimentConfig:
    """`config` with the filters told the simulated sensors' noise (their tuning kept).

    The filter treats each reading as independent: a position coordinate's
    smooth error and jitter together, sqrt(bias^2 + noise^2); a heading's
    noise and deviation curve (a sine of amplitude A has the RMS A / sqrt 2)
    together, the constant bias being a state of its own; the positions'
    latency as it is.
    """
    ekf = replace(
        config.ekf,
        position_sigma=math.hypot(sensors.position_bias, sensors.position_noise),
        heading_sigma=math.hypot(sensors.heading_noise, sensors.heading_deviation / math.sqrt(2.0)),
        position_latency=sensors.position_latency,
    )
    return replace(config, ekf=ekf)


def simulate(
    method: Method | str,
    floor: Floor,
    seed: int,
    path: Path | None = None,
    *,
    config: ExperimentConfig | None = None,
    params: KinematicParams | None = None,
    robot_options: dict[str, Any] | None = None,
    journal: str | FilePath | None = None,
    listener: RunListener | None = None,
) -> tuple[RunRecord, SimulatedRobot]:
    """One run of `method` on a simulated floor; returns the record and the robot.

    The robot starts at the path's first reference pose. The robot is
    returned so its true trajectory can be plotted; the record holds the true
    poses and parameters along the way. With `journal`, the record is also
    written there line by line as the run goes (`run_experiment`); `listener`
    is told of it as it goes.
    """
    path = path or thesis_path()
    robot = SimulatedRobot(floor, seed, start=reference_poses(path)[0], **(robot_options or {}))
    record = run_experiment(
        method,
        robot,
        robot,
        path,
        geometry=robot.physics.geometry,
        config=config,
        params=params,
        truth=robot,
        clock=robot,
        surface=robot.surface.name,
        seed=seed,
        floor_resistance=floor_resistance(robot),
        metadata={"sensors": robot.sensors.to_dict()},
        sensor_timeout=None,  # the simulated sensors answer at once, in this thread
        journal=journal,
        listener=listener,
    )
    return record, robot
