"""The thesis's comparison on the simulated robot: every method on every floor, many seeded runs each.

Run k of every method on every floor uses the simulator seed ``seed + k``:
the same floor irregularities, compass bias and sensor-noise streams, so the
methods are compared on paired runs (common random numbers).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

from rlsdrive.analysis.summary import Comparison, summarise
from rlsdrive.analysis.thesis_results import THESIS_FLOORS
from rlsdrive.calibration import Correction, UmbmarkRecord, UmbmarkSettings
from rlsdrive.localization import Localization
from rlsdrive.paths import WaypointPath, thesis_path
from rlsdrive.run.batch import RunFailure, RunSpec, run_batch
from rlsdrive.run.build import start_params
from rlsdrive.run.executors import Executor
from rlsdrive.run.methods import DEFAULT_METHODS, Method
from rlsdrive.run.pool import gc_paused, parallel_map
from rlsdrive.run.record import RunRecord
from rlsdrive.run.simulate import sensor_noise
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.sensor_models import SENSORS, SensorModel
from rlsdrive.sim.surface import Floor
from rlsdrive.sim.surface_presets import get_surface
from rlsdrive.studies.umbmark import umbmark_calibration

__all__ = [
    "DEFAULT_RUNS",
    "Collected",
    "compare",
    "compare_localizations",
    "comparison_size",
    "needs_calibration",
]

DEFAULT_RUNS = 100
"""Seeded runs per method and floor unless told otherwise."""

Collected = Callable[[Sequence[RunRecord | RunFailure]], None]
"""What `compare` gives the runs' outcomes to once they are all in, before it summarises them."""


def _calibrate(task: tuple[Floor, int, Correction, PlantKind]) -> UmbmarkRecord:
    return umbmark_calibration(*task)


def needs_calibration(methods: Sequence[Method | str]) -> bool:
    """Whether any of `methods` drives with a UMBmark calibration's parameters (one per floor first)."""
    return any(Method.parse(m).calibrated for m in methods)


def comparison_size(
    surfaces: Sequence[str], methods: Sequence[Method | str], runs: int, umbmark_floor: str | None = None
) -> int:
    """How many times `compare` calls its `progress`: one per calibration, one per run."""
    calibrations = 0 if not needs_calibration(methods) else 1 if umbmark_floor else len(surfaces)
    return len(surfaces) * len(methods) * runs + calibrations


def compare_localizations(
    localizations: Sequence[Localization | str],
    config: ExperimentConfig | None = None,
    collected: Collected | None = None,
    **options: Any,
) -> dict[str, Comparison]:
    """`compare` once per localization, the same seeds and options; keyed by name, in the order given.

    The first is the baseline the report sets each method's best beside
    (`rlsdrive.analysis.localization.best_localizations`); `collected` is its `compare`'s.
    """
    chosen = [Localization(name) for name in localizations]
    if not chosen:
        raise ValueError("give at least one localization")
    config = config or ExperimentConfig()
    return {
        str(loc): compare(
            config=config.updated(localization=loc), collected=None if k else collected, **options
        )
        for k, loc in enumerate(chosen)
    }


def compare(
    surfaces: Sequence[str] = THESIS_FLOORS,
    methods: Sequence[Method | str] = DEFAULT_METHODS,
    runs: int = DEFAULT_RUNS,
    seed: int = 0,
    path: WaypointPath | None = None,
    config: ExperimentConfig | None = None,
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
    umbmark_correction: Correction | str = Correction.EXACT,
    umbmark_floor: str | None = None,
    sensors: SensorModel = SENSORS,
    executor: Executor | None = None,
    plant: PlantKind = PlantKind.COMPILED,
    collected: Collected | None = None,
) -> Comparison:
    """Run every method on every floor `runs` times and summarise.

    Convergence %C is computed against the reference method (open loop) on
    the same floor from the mean final errors over the runs (eq. 4.2), on the
    seeds both completed, with a paired bootstrap interval; it is None for
    open loop itself and when open loop is not among `methods`. Runs whose
    estimates diverge are kept apart as failures (`MethodResult.failures`).

    A method that starts from a calibration (``umbmark``, ``umbmark-scaled``,
    ``rls-umbmark`` ...) makes each floor first calibrated once, by UMBmark on
    the simulated robot with its own seed (``UMBMARK_SEED + seed``, disjoint
    from the navigation seeds); it then drives with (or starts estimating
    from) the correction its row names. With `umbmark_floor` the robot is
    calibrated once, on that floor, and drives every floor with that
    correction: the static calibration gone stale. `umbmark_correction`
    chooses how the squares are solved (see `UmbmarkSettings.correction`).
    `sensors` is the simulated positioning system and compass of the runs
    (`SENSOR_MODELS`; the calibrations keep the thesis's); the filters are
    told their noise (`rlsdrive.run.simulate.sensor_noise`). `progress` is called
    once per calibration and once per run (`comparison_size` times). With
    `executor` (`rlsdrive.run.executors`) the calibrations and runs are done
    there instead of on `jobs` local processes; the results are the same.
    `plant` integrates the simulated robots (`PlantKind`: compiled, or the
    Python reference, the same results within round-off). `collected` is
    given the runs' outcomes as soon as they are all in, before the summary
    (`rlsdrive compare` starts writing the records then).
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    floors = {name: get_surface(name) for name in surfaces}
    chosen = [Method.parse(m) for m in methods]
    if not surfaces or not chosen:
        raise ValueError("give at least one surface and one method")
    path = path or thesis_path()
    config = sensor_noise(config or ExperimentConfig(), sensors)
    correction = UmbmarkSettings(correction=Correction(umbmark_correction)).correction  # before any run
    calibrated_on = {name: umbmark_floor or name for name in surfaces}
    if umbmark_floor is not None:
        get_surface(umbmark_floor)
    umbmark: dict[str, UmbmarkRecord] = {}
    if executor is None:
        plant.prepare()  # before the calibrations' workers are forked: they share it
    if needs_calibration(chosen):
        where = list(dict.fromkeys(calibrated_on.values()))  # each calibration floor once, in order
        tasks = [(get_surface(name), seed, correction, plant) for name in where]
        calibrated = (
            executor.map(_calibrate, tasks, progress)
            if executor
            else parallel_map(_calibrate, tasks, jobs, progress)
        )
        umbmark = dict(zip(where, calibrated, strict=True))
    specs = [
        RunSpec(
            m,
            floors[s],
            seed + k,
            path,
            config,
            start_params(m.start, umbmark.get(calibrated_on[s])),
            sensors,
            plant,
        )
        for s in surfaces
        for m in chosen
        for k in range(runs)
    ]
    outcomes = run_batch(specs, jobs, progress, executor)
    if collected is not None:
        collected(outcomes)
    with gc_paused():  # the summary's metrics: as many objects again
        comparison = summarise(path, runs, seed, surfaces, chosen, outcomes, umbmark)
    return replace(comparison, umbmark_floor=umbmark_floor)
