"""Many simulated runs at once, in parallel processes, deterministically.

Every run is seeded on its own, so the results do not depend on the number of
worker processes or on the order in which runs finish; the worker processes
are `rlsdrive.run.pool`'s (they die with their parent; a lost worker's tasks
are done again once), or an executor's (`rlsdrive.run.executors`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rlsdrive.datatypes import KinematicParams
from rlsdrive.kinematics import SingularKinematicsError
from rlsdrive.paths import WaypointPath
from rlsdrive.run.methods import Method
from rlsdrive.run.pool import parallel_map
from rlsdrive.run.record import RunRecord
from rlsdrive.run.runner import SegmentTooLongError, SensorError
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.run.tracking import TrackingTimeoutError
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.sensor_models import SENSORS, SensorModel
from rlsdrive.sim.surface import Floor

if TYPE_CHECKING:
    from rlsdrive.run.executors import Executor

__all__ = ["RunFailure", "RunSpec", "run_batch", "run_one"]


@dataclass(frozen=True, slots=True)
class RunSpec:
    """One simulated run to do: the method on a floor (the floor itself, not its name), with a seed."""

    method: Method
    floor: Floor
    seed: int
    path: WaypointPath
    config: ExperimentConfig
    params: KinematicParams | None = None
    sensors: SensorModel = SENSORS
    plant: PlantKind = PlantKind.COMPILED


@dataclass(frozen=True, slots=True)
class RunFailure:
    """A run that had to be abandoned: its estimates diverged, its sensor failed, or its tracker stalled."""

    method: Method
    seed: int
    reason: str


def run_one(spec: RunSpec) -> RunRecord | RunFailure:
    """Do one run (in whichever process); a diverged run comes back as a `RunFailure`."""
    try:
        record, _ = simulate(
            spec.method,
            spec.floor,
            spec.seed,
            spec.path,
            config=spec.config,
            params=spec.params,
            robot_options=RobotOptions(sensors=spec.sensors, plant=spec.plant),
        )
    except (SegmentTooLongError, TrackingTimeoutError, SingularKinematicsError, SensorError) as error:
        return RunFailure(spec.method, spec.seed, f"{type(error).__name__}: {error}")
    return record


def run_batch(
    specs: Sequence[RunSpec],
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
    executor: Executor | None = None,
) -> list[RunRecord | RunFailure]:
    """Run every spec; the records (or failures) come back in the order of `specs`.

    On `executor` (`rlsdrive.run.executors`: a Dask cluster, say) when given, else on `jobs` local
    worker processes.
    """
    if executor is not None:
        return executor.map(run_one, specs, progress)
    for plant in {spec.plant for spec in specs}:
        plant.prepare()  # before the workers are forked: they share it
    return parallel_map(run_one, specs, jobs, progress)
