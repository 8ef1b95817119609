"""The seed's comparison: every method on every floor, many seeded runs each.

Run k of every method on every floor uses the simulator seed ``seed + k``:
the same floor irregularities, compass bias and sensor-noise streams, so the
methods are compared on paired runs (common random numbers).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rlsdrive.control.turn_and_go import Method
from rlsdrive.experiments.batch import RunFailure, RunSpec, parallel_map, run_batch
from rlsdrive.experiments.config import ExperimentConfig
from rlsdrive.experiments.metrics import SCALAR_METRICS, ErrorMetrics, RunMetrics, evaluate
from rlsdrive.experiments.record import RunRecord
from rlsdrive.experiments.stats import Estimate, bootstrap_ci, mean_ci
from rlsdrive.experiments.umbmark import UmbmarkRecord, UmbmarkSettings, simulate_umbmark
from rlsdrive.paths import Path, thesis_path
from rlsdrive.sim.models import get_surface

__all__ = ["METRICS", "UMBMARK_SEED", "Comparison", "MethodResult", "compare", "summarise"]

SCHEMA = 1
UMBMARK_SEED = 2_000_000
"""UMBmark calibrations in `compare` use simulator seed UMBMARK_SEED + seed."""

METRICS = (
    "mean_position_error_m",
    "mean_orientation_error_deg",
    "final_position_error_m",
    "final_orientation_error_deg",
    "convergence_position_pct",
    "convergence_orientation_pct",
    "kinetic_energy_j",
    "motor_energy_j",
)
"""The metric names of results.json, in order."""

_CONVERGENCE = {
    "convergence_position_pct": "final_position_error_m",
    "convergence_orientation_pct": "final_orientation_error_deg",
}


@dataclass(frozen=True, slots=True)
class MethodResult:
    """All runs of one method on one floor, and their statistics.

    `records` and `metrics` hold the completed runs; `failures` the runs the
    navigation abandoned because the estimates diverged. Statistics are over
    the completed runs.
    """

    surface: str
    method: str
    records: tuple[RunRecord, ...]
    metrics: tuple[RunMetrics, ...]
    failures: tuple[RunFailure, ...]
    measured: dict[str, Estimate | None]
    true: dict[str, Estimate | None]

    def per_run(self, kind: str) -> list[ErrorMetrics]:
        """The per-run metrics, ``kind`` = ``measured`` or ``true``."""
        if kind == "measured":
            return [m.measured for m in self.metrics]
        return [m.true for m in self.metrics if m.true is not None]


@dataclass(frozen=True, slots=True)
class Comparison:
    """The whole comparison."""

    path: Path
    runs: int
    seed: int
    surfaces: tuple[str, ...]
    methods: tuple[str, ...]
    results: dict[tuple[str, str], MethodResult]
    umbmark: dict[str, UmbmarkRecord] = field(default_factory=dict)

    def result(self, surface: str, method: str) -> MethodResult:
        """One (floor, method) cell."""
        return self.results[(surface, method)]

    def to_json_dict(self) -> dict[str, Any]:
        """The results.json contract (see docs/results.md)."""
        rows = []
        for surface in self.surfaces:
            for method in self.methods:
                r = self.result(surface, method)
                rows.append(
                    {
                        "surface": surface,
                        "method": method,
                        "runs": len(r.records),
                        "failed": len(r.failures),
                        "measured": {k: _estimate_dict(r.measured[k]) for k in METRICS},
                        "true": {k: _estimate_dict(r.true[k]) for k in METRICS},
                    }
                )
        data: dict[str, Any] = {
            "schema": SCHEMA,
            "path": self.path.name,
            "runs": self.runs,
            "seed": self.seed,
            "rows": rows,
        }
        if self.umbmark:
            data["umbmark"] = {
                surface: {"seed": UMBMARK_SEED + self.seed, **record.to_dict()}
                for surface, record in self.umbmark.items()
            }
        return data


def _estimate_dict(e: Estimate | None) -> dict[str, Any] | None:
    return None if e is None else e.to_dict()


def _statistics(
    metrics: dict[int, ErrorMetrics], reference: dict[int, ErrorMetrics] | None
) -> dict[str, Estimate | None]:
    """Means and intervals over runs (keyed by seed); convergence on the seeds both completed."""
    out: dict[str, Estimate | None] = dict.fromkeys(METRICS)
    if not metrics:
        return out
    for name in SCALAR_METRICS:
        out[name] = mean_ci([m.scalars()[name] for m in metrics.values()])
    if reference is None:
        return out
    common = sorted(set(metrics) & set(reference))
    if not common:
        return out
    for name, final in _CONVERGENCE.items():
        ours = np.array([metrics[k].scalars()[final] for k in common])
        theirs = np.array([reference[k].scalars()[final] for k in common])

        def convergence(
            idx: NDArray[np.intp], ours: NDArray[np.float64] = ours, theirs: NDArray[np.float64] = theirs
        ) -> float:
            # %C = (E_f(open loop) - E_f(method)) / E_f(open loop) * 100  (eq. 4.2)
            base = float(theirs[idx].mean())
            return (base - float(ours[idx].mean())) / base * 100.0

        out[name] = bootstrap_ci(convergence, len(common))
    return out


def _calibrate(task: tuple[str, int, str]) -> UmbmarkRecord:
    surface, seed, correction = task
    return simulate_umbmark(surface, seed, settings=UmbmarkSettings(correction=correction))


def compare(
    surfaces: Sequence[str] = ("carpet", "cement", "plywood"),
    methods: Sequence[str] = ("open-loop", "umbmark", "feedback", "rls", "rls-robust"),
    runs: int = 50,
    seed: int = 0,
    path: Path | None = None,
    config: ExperimentConfig | None = None,
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
    umbmark_correction: str = "exact",
) -> Comparison:
    """Run every method on every floor `runs` times and summarise.

    Convergence %C is computed against ``open-loop`` on the same floor from
    the mean final errors over the runs (eq. 4.2), on the seeds both
    completed, with a paired bootstrap interval; it is None for open loop
    itself and when open loop is not among `methods`. Runs whose estimates
    diverge are kept apart as failures (`MethodResult.failures`).

    ``umbmark`` first calibrates each floor once, by UMBmark on the simulated
    robot with its own seed (``UMBMARK_SEED + seed``, disjoint from the
    navigation seeds), then navigates open loop with the corrected parameters;
    `umbmark_correction` chooses how the squares are solved (see
    `UmbmarkSettings.correction`). `progress` is called once per calibration and once per run.
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    for name in surfaces:
        get_surface(name)
    methods = [str(Method(m)) for m in methods]
    if not surfaces or not methods:
        raise ValueError("give at least one surface and one method")
    path = path or thesis_path()
    config = config or ExperimentConfig()
    UmbmarkSettings(correction=umbmark_correction)  # checked before any run
    umbmark: dict[str, UmbmarkRecord] = {}
    if "umbmark" in methods:
        tasks = [(surface, UMBMARK_SEED + seed, umbmark_correction) for surface in surfaces]
        umbmark = dict(zip(surfaces, parallel_map(_calibrate, tasks, jobs, progress), strict=True))
    cells = [(s, m) for s in surfaces for m in methods]
    specs = [
        RunSpec(m, s, seed + k, path, config, umbmark[s].result.params if m == "umbmark" else None)
        for s, m in cells
        for k in range(runs)
    ]
    outcomes = run_batch(specs, jobs, progress)
    return summarise(path, runs, seed, surfaces, methods, outcomes, umbmark)


def summarise(
    path: Path,
    runs: int,
    seed: int,
    surfaces: Sequence[str],
    methods: Sequence[str],
    outcomes: Sequence[RunRecord | RunFailure],
    umbmark: dict[str, UmbmarkRecord] | None = None,
) -> Comparison:
    """The comparison of finished runs, however they were driven.

    `outcomes` holds `runs` results per (floor, method) cell, floors outer,
    methods inner, in run order; records carry their seed (run k: ``seed + k``),
    by which convergence pairs each method with open loop.
    """
    cells = [(s, m) for s in surfaces for m in methods]
    if len(outcomes) != len(cells) * runs:
        raise ValueError(f"expected {len(cells) * runs} outcomes ({runs} per cell), got {len(outcomes)}")
    records: dict[tuple[str, str], list[RunRecord]] = {cell: [] for cell in cells}
    failures: dict[tuple[str, str], list[RunFailure]] = {cell: [] for cell in cells}
    for i, outcome in enumerate(outcomes):
        cell = cells[i // runs]
        if isinstance(outcome, RunFailure):
            failures[cell].append(outcome)
        else:
            records[cell].append(outcome)
    metrics = {cell: [evaluate(r) for r in recs] for cell, recs in records.items()}

    def by_seed(cell: tuple[str, str], kind: str) -> dict[int, ErrorMetrics]:
        out = {}
        for record, m in zip(records[cell], metrics[cell], strict=True):
            chosen = m.measured if kind == "measured" else m.true
            if chosen is not None and record.header.seed is not None:
                out[record.header.seed] = chosen
        return out

    results: dict[tuple[str, str], MethodResult] = {}
    for surface, method in cells:
        cell = (surface, method)
        reference = (
            (surface, "open-loop") if method != "open-loop" and (surface, "open-loop") in records else None
        )
        stats = {
            kind: _statistics(by_seed(cell, kind), by_seed(reference, kind) if reference else None)
            for kind in ("measured", "true")
        }
        results[cell] = MethodResult(
            surface,
            method,
            tuple(records[cell]),
            tuple(metrics[cell]),
            tuple(failures[cell]),
            stats["measured"],
            stats["true"],
        )
    return Comparison(path, runs, seed, tuple(surfaces), tuple(methods), results, umbmark or {})
