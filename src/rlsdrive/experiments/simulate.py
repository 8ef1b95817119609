"""Runs on the simulated robot: the runner wired to a `SimulatedRobot`."""

from __future__ import annotations

from typing import Any

from rlsdrive.control.turn_and_go import Method
from rlsdrive.datatypes import KinematicParams
from rlsdrive.experiments.config import ExperimentConfig
from rlsdrive.experiments.record import RunRecord
from rlsdrive.experiments.runner import run_experiment
from rlsdrive.paths import Path, reference_poses, thesis_path
from rlsdrive.sim.models import Floor
from rlsdrive.sim.robot import SimulatedRobot

__all__ = ["simulate", "true_params_along"]


def simulate(
    method: Method | str,
    surface: str | Floor,
    seed: int,
    path: Path | None = None,
    *,
    config: ExperimentConfig | None = None,
    params: KinematicParams | None = None,
    robot_options: dict[str, Any] | None = None,
) -> tuple[RunRecord, SimulatedRobot]:
    """One run of `method` on a simulated floor; returns the record and the robot.

    The robot starts at the path's first reference pose. The robot is
    returned so its true trajectory can be plotted.
    """
    path = path or thesis_path()
    robot = SimulatedRobot(surface, seed, start=reference_poses(path)[0], **(robot_options or {}))
    record = run_experiment(
        method,
        robot,
        robot,
        path,
        geometry=robot.physics.geometry,
        config=config,
        params=params,
        truth=robot,
        clock=robot.clock,
        surface=robot.surface.name,
        seed=seed,
    )
    return record, robot


def true_params_along(record: RunRecord) -> list[tuple[float, KinematicParams]]:
    """The floor's true effective parameters under the robot after every segment of a simulated run.

    Empty for records without truth or surface (hardware).
    """
    if record.header.surface is None or not record.has_truth:
        return []
    robot = SimulatedRobot(record.header.surface, record.header.seed or 0)
    plant = robot.plant
    out = []
    for segment in record.segments:
        pose = segment.true_after
        if pose is not None:
            out.append((segment.t_end, plant.effective_params(plant.surface_at(pose.x, pose.y))))
    return out
