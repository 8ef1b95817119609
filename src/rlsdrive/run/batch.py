"""Many simulated runs at once, in parallel processes, deterministically.

Every run is seeded on its own, so the results do not depend on the number of
worker processes or on the order in which runs finish. The workers die with
their parent: on any exit of `parallel_map` (an error, Ctrl-C, SIGTERM) the
pool is terminated, and on Linux each worker asks the kernel to kill it if
the parent itself is killed (``PR_SET_PDEATHSIG``), SIGKILL included.
"""

from __future__ import annotations

import ctypes
import gc
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

from rlsdrive.datatypes import KinematicParams
from rlsdrive.kinematics import SingularKinematicsError
from rlsdrive.paths import Path
from rlsdrive.run.config import ExperimentConfig
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord
from rlsdrive.run.runner import SegmentTooLongError, SensorError
from rlsdrive.run.simulate import simulate
from rlsdrive.run.tracking import TrackingTimeoutError
from rlsdrive.sim.models import SENSORS, Floor, SensorModel
from rlsdrive.sim.robot import PlantKind

if TYPE_CHECKING:
    from rlsdrive.run.executors import Executor

__all__ = ["RunFailure", "RunSpec", "default_jobs", "gc_paused", "parallel_map", "run_batch", "run_one"]

T = TypeVar("T")
R = TypeVar("R")


@dataclass(frozen=True, slots=True)
class RunSpec:
    """One simulated run to do: the method on a floor (the floor itself, not its name), with a seed."""

    method: Method
    floor: Floor
    seed: int
    path: Path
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
            robot_options={"sensors": spec.sensors, "plant": spec.plant},
        )
    except (SegmentTooLongError, TrackingTimeoutError, SingularKinematicsError, SensorError) as error:
        return RunFailure(spec.method, spec.seed, f"{type(error).__name__}: {error}")
    return record


@contextmanager
def gc_paused() -> Iterator[None]:
    """No cyclic garbage collection inside the block (reference counting still frees everything).

    A campaign's parent process receives its results by the million objects (a record holds some
    three hundred values), and every full collection walks all it holds so far: some 12 % of the
    parent's time at 5,400 runs, taken from the workers on a two-core machine. The results hold no
    reference cycles; any made inside the block are collected after it.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def default_jobs() -> int:
    """Worker processes to use by default: the CPUs this process may run on."""
    return max(1, len(os.sched_getaffinity(0)))


def parallel_map(
    function: Callable[[T], R],
    items: Sequence[T],
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
) -> list[R]:
    """``[function(item) for item in items]`` in worker processes, in order.

    Parameters
    ----------
    function : callable
        A picklable (module-level) function.
    items : sequence
        Its arguments.
    jobs : int, optional
        Worker processes; 1 runs in this process. Default: `default_jobs()`.
    progress : callable, optional
        Called once per finished item.
    """
    jobs = default_jobs() if jobs is None else jobs
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs!r}")
    with gc_paused():
        return _map(function, items, jobs, progress)


def _map(
    function: Callable[[T], R], items: Sequence[T], jobs: int, progress: Callable[[], None] | None
) -> list[R]:
    results: list[R] = []
    if jobs == 1 or len(items) <= 1:
        for item in items:
            results.append(function(item))
            if progress:
                progress()
        return results
    # Chunks small enough that no worker waits long for the last one, large enough to cost nothing.
    chunk = max(1, min(_MAX_CHUNK, len(items) // (jobs * 8)))
    workers = min(jobs, len(items))
    # Leaving the block for any reason terminates the workers (Pool.__exit__).
    with multiprocessing.Pool(workers, initializer=_die_with_parent, initargs=(os.getpid(),)) as pool:
        for result in pool.imap(function, items, chunksize=chunk):
            results.append(result)
            if progress:
                progress()
    return results


_MAX_CHUNK = 32
"""Items a worker process is handed at once, at most."""

_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with_parent(parent: int) -> None:
    """Worker set-up: signals are the parent's business, the worker ends when the parent does, and
    it collects its garbage (forked from a parent that paused it, `gc_paused`)."""
    gc.enable()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform == "linux":
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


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
