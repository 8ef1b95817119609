"""Calibration of the simulated floors against the thesis's open-loop errors.

Each floor has two calibrated knobs (`rlsdrive.sim.surface_presets.CALIBRATED_FIELDS`):
its turn resistance and its compression stiffness. They are fitted so that open-loop
navigation of the thesis path, averaged over many seeds, gives the thesis's
measured mean position and orientation errors (SPEC §10, open-loop row). Only
the open-loop row is used: the other methods' errors are predictions.

The seeds used here (from `CALIBRATION_SEED`) are disjoint from the seeds of
`rlsdrive compare` (which start at 0 by default), and are the same for every
trial value of the knobs (common random numbers), which makes the fitted
function smooth in the knobs.

The MuJoCo plant's floors (`rlsdrive.sim.mujoco.floors`) are fitted the same way,
on their own two knobs (`rlsdrive.sim.mujoco.floors.CALIBRATED_KNOBS`: the
wheels' torsional and rolling friction), into their
own file (``rlsdrive/sim/mujoco/calibration.json``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.analysis.thesis_results import THESIS_RESULTS
from rlsdrive.paths import thesis_path
from rlsdrive.run.batch import RunFailure, RunSpec, run_batch
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.mujoco import floors as mujoco_floors
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.robot_physics import X80_PHYSICS
from rlsdrive.sim.surface import Surface
from rlsdrive.sim.surface_presets import CALIBRATED_FIELDS, get_uniform_surface

__all__ = [
    "CALIBRATION_SEED",
    "THESIS_OPEN_LOOP",
    "FloorCalibration",
    "calibrate_floor",
    "open_loop_errors",
    "write_calibration",
]

CALIBRATION_SEED = 1_000_000

THESIS_OPEN_LOOP = {
    surface: (rows[Method.OPEN_LOOP].mean_position_error_m, rows[Method.OPEN_LOOP].mean_orientation_error_deg)
    for surface, rows in THESIS_RESULTS.items()
}
"""The thesis's open-loop mean errors per floor: (position m, orientation deg), tables 4.3, 4.5, 4.7."""


@dataclass(frozen=True, slots=True)
class FloorCalibration:
    """Result of calibrating one floor."""

    surface: str
    parameters: dict[str, float]
    target_position_m: float
    target_orientation_deg: float
    achieved_position_m: float
    achieved_orientation_deg: float
    seeds: int
    evaluations: int

    @property
    def position_deviation(self) -> float:
        """(achieved - target) / target for the position error."""
        return self.achieved_position_m / self.target_position_m - 1.0

    @property
    def orientation_deviation(self) -> float:
        """(achieved - target) / target for the orientation error."""
        return self.achieved_orientation_deg / self.target_orientation_deg - 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "parameters": self.parameters,
            "target": {
                "mean_position_error_m": self.target_position_m,
                "mean_orientation_error_deg": self.target_orientation_deg,
            },
            "achieved": {
                "mean_position_error_m": self.achieved_position_m,
                "mean_orientation_error_deg": self.achieved_orientation_deg,
            },
            "seeds": self.seeds,
            "evaluations": self.evaluations,
        }


def open_loop_errors(
    surface: Surface,
    seeds: int,
    first_seed: int = CALIBRATION_SEED,
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
    plant: PlantKind = PlantKind.COMPILED,
) -> tuple[float, float]:
    """Mean measured open-loop (position m, orientation deg) errors over `seeds` runs on `plant`;
    `progress` is called after each."""
    path = thesis_path()
    config = ExperimentConfig()
    specs = [
        RunSpec(Method.OPEN_LOOP, surface, first_seed + k, path, config, plant=plant) for k in range(seeds)
    ]
    metrics = []
    for result in run_batch(specs, jobs, progress):
        if isinstance(result, RunFailure):  # open loop has no estimate to diverge
            raise RuntimeError(f"open-loop run failed: {result.reason}")
        metrics.append(evaluate(result).measured)
    return (
        float(np.mean([m.mean_position_error_m for m in metrics])),
        float(np.mean([m.mean_orientation_error_deg for m in metrics])),
    )


CALIBRATION_RUNS = 200
"""Seeded open-loop runs per trial of the knobs, by default."""


def calibrate_floor(
    name: str,
    seeds: int = CALIBRATION_RUNS,
    jobs: int | None = None,
    log: Callable[[str], None] | None = None,
    progress: Callable[[], None] | None = None,
    plant: PlantKind = PlantKind.COMPILED,
    base: Surface | None = None,
) -> FloorCalibration:
    """Fit the floor's calibrated knobs to the thesis's open-loop errors, on `plant` (MuJoCo's floors have
    knobs of their own), from the preset `name` or from `base`, a variant of that floor (its other
    constants changed: `benchmarks/turn_slip.py`).

    Solves, in log-space of the knobs, for mean errors equal to the targets
    (relative residuals) with a trust-region least-squares solver. `log` gets
    a line per trial of the knobs, `progress` a call per run.
    """
    if name not in THESIS_OPEN_LOOP:
        raise ValueError(f"no thesis target for surface {name!r}; calibrated: {', '.join(THESIS_OPEN_LOOP)}")
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds!r}")
    base = get_uniform_surface(name) if base is None else base
    target = np.array(THESIS_OPEN_LOOP[name])
    cache: dict[tuple[float, ...], np.ndarray] = {}
    fields, bounds = _FITTED.get(plant, (CALIBRATED_FIELDS, _BOUNDS))

    def _knobs(z: np.ndarray) -> dict[str, Any]:
        # Both knobs are positive and act multiplicatively: solved for in log-space.
        return {field: float(math.exp(v)) for field, v in zip(fields, z, strict=True)}

    def surface_at(z: np.ndarray) -> Surface:
        return _with(base, _knobs(z), plant)

    def residual(z: np.ndarray) -> np.ndarray:
        key = tuple(np.round(z, 12))
        if key not in cache:
            achieved = np.array(
                open_loop_errors(surface_at(z), seeds, jobs=jobs, progress=progress, plant=plant)
            )
            cache[key] = achieved
            if log:
                knobs = ", ".join(f"{k}={v:.4g}" for k, v in _knobs(z).items())
                log(f"{name}: {knobs} -> {achieved[0]:.4f} m, {achieved[1]:.3f} deg")
        result: np.ndarray = cache[key] / target - 1.0
        return result

    start = np.log(_start(base, plant))
    low, high = np.log(bounds[0]), np.log(bounds[1])
    if plant is PlantKind.MUJOCO:  # its errors are not monotonic in a knob: the best of a grid starts
        torsions, fractions = mujoco_floors.KNOB_GRID
        grid = [np.log([t, f * math.exp(start[1])]) for t in torsions for f in fractions]
        start = min(grid, key=lambda z: float(np.sum(residual(np.clip(z, low, high)) ** 2)))
    solution = least_squares(
        residual,
        np.clip(start, low, high),
        bounds=(low, high),
        diff_step=[0.03, 0.03],
        xtol=1e-4,
        ftol=1e-4,
        max_nfev=40,
    )
    # Stored values are rounded; what is reported is what the rounded values give.
    parameters: dict[str, Any] = {field: float(f"{v:.6g}") for field, v in _knobs(solution.x).items()}
    achieved_position, achieved_orientation = open_loop_errors(
        _with(base, parameters, plant), seeds, jobs=jobs, progress=progress, plant=plant
    )
    return FloorCalibration(
        surface=name,
        parameters=parameters,
        target_position_m=float(target[0]),
        target_orientation_deg=float(target[1]),
        achieved_position_m=achieved_position,
        achieved_orientation_deg=achieved_orientation,
        seeds=seeds,
        evaluations=len(cache) + 1,
    )


# Physically plausible ranges of (turn_resistance, compression_stiffness N/m).
_BOUNDS = ((0.01, 5.0e3), (2.0, 1.0e7))

_FITTED = {
    PlantKind.MUJOCO: (
        mujoco_floors.CALIBRATED_KNOBS,
        tuple(zip(*mujoco_floors.KNOB_BOUNDS, strict=True)),
    )
}
"""The knobs and their bounds (lows, highs) of the plants whose floors have knobs of their own."""


def _with(base: Surface, knobs: dict[str, Any], plant: PlantKind) -> Surface:
    """Return `base` with `knobs` set (MuJoCo's on a `MujocoSurface`)."""
    if plant is PlantKind.MUJOCO:
        return mujoco_floors.with_knobs(base, knobs)
    return replace(base, **knobs)


def _start(base: Surface, plant: PlantKind) -> list[float]:
    """Return the knobs' values the fit starts from: the stored ones (MuJoCo's, or the defaults)."""
    if plant is not PlantKind.MUJOCO:
        return [getattr(base, field) for field in CALIBRATED_FIELDS]
    g = X80_PHYSICS.geometry
    radius = 0.5 * (
        g.wheel_radius_right * (1.0 + X80_PHYSICS.radius_error_right)
        + g.wheel_radius_left * (1.0 + X80_PHYSICS.radius_error_left)
    )
    stored = mujoco_floors.mujoco_floor(base, base.rolling_resistance, radius)
    return [stored.torsional, 0.5 * (stored.rolling_right + stored.rolling_left)]


def write_calibration(
    results: list[FloorCalibration], file: str | Path, plant: PlantKind = PlantKind.COMPILED
) -> None:
    """Store calibration results where `rlsdrive.sim.surface_presets` (`plant`'s floors: MuJoCo's,
    `rlsdrive.sim.mujoco.floors`) reads them."""
    data = {
        "schema": 1,
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "method": f"open-loop, thesis path, mean measured errors, seeds from {CALIBRATION_SEED}",
        **({} if plant is PlantKind.COMPILED else {"plant": str(plant)}),
        "surfaces": {r.surface: r.to_dict() for r in results},
    }
    Path(file).write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
