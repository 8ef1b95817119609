"""The comparison's numbers: every method on every floor, from finished runs however they were driven.

Run k of every method on every floor carries seed ``seed + k``; convergence
pairs each method with the reference method (`REFERENCE_METHOD`, open loop)
on the seeds both completed (common random numbers in simulation).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rlsdrive.analysis.metrics import SCALAR_METRICS, TRACKING_METRICS, ErrorMetrics, RunMetrics, evaluate
from rlsdrive.analysis.stats import Estimate, bootstrap_ci, mean_ci
from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.paths import WaypointPath
from rlsdrive.run.batch import RunFailure
from rlsdrive.run.methods import REFERENCE_METHOD, Method
from rlsdrive.run.record import RunRecord

__all__ = ["METRICS", "SCHEMA", "Comparison", "MethodResult", "summarise"]

SCHEMA = 1
METRICS = (
    "mean_position_error_m",
    "mean_orientation_error_deg",
    "final_position_error_m",
    "final_orientation_error_deg",
    "convergence_position_pct",
    "convergence_orientation_pct",
    "kinetic_energy_j",
    "motor_energy_j",
    "duration_s",
    *TRACKING_METRICS,
)
"""The metric names of results.json, in order (the tracking ones null for turn-and-go methods)."""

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
    method: Method
    records: tuple[RunRecord, ...]
    metrics: tuple[RunMetrics, ...]
    failures: tuple[RunFailure, ...]
    measured: dict[str, Estimate | None]
    true: dict[str, Estimate | None]

    def per_run(self, kind: str) -> list[ErrorMetrics]:
        """Return the per-run metrics, ``kind`` = ``measured`` or ``true``."""
        if kind == "measured":
            return [m.measured for m in self.metrics]
        return [m.true for m in self.metrics if m.true is not None]


@dataclass(frozen=True, slots=True)
class Comparison:
    """The whole comparison."""

    path: WaypointPath
    runs: int
    seed: int
    surfaces: tuple[str, ...]
    methods: tuple[Method, ...]
    results: dict[tuple[str, Method], MethodResult]
    umbmark: dict[str, UmbmarkRecord] = field(default_factory=dict)
    umbmark_floor: str | None = None
    """The one floor every calibration was done on, when not each floor's own."""

    def result(self, surface: str, method: Method | str) -> MethodResult:
        """One (floor, method) cell."""
        return self.results[(surface, Method.parse(method))]

    @property
    def has_reference(self) -> bool:
        """Whether the reference method ran beside others, so that convergence %C exists."""
        return REFERENCE_METHOD in self.methods and len(self.methods) > 1

    def to_json_dict(self) -> dict[str, Any]:
        """Return the results.json contract (see docs/results.md)."""
        rows = []
        for surface in self.surfaces:
            for method in self.methods:
                r = self.result(surface, method)
                rows.append(
                    {
                        "surface": surface,
                        "method": str(method),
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
            data["umbmark"] = {surface: record.to_dict() for surface, record in self.umbmark.items()}
            data["umbmark_floor"] = self.umbmark_floor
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
    scalars = [m.scalars() for m in metrics.values()]
    for name in SCALAR_METRICS:
        out[name] = mean_ci([v[name] for v in scalars])
    for name in TRACKING_METRICS:
        if all(name in v for v in scalars):
            out[name] = mean_ci([v[name] for v in scalars])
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
        ) -> NDArray[np.float64]:
            # %C = (E_f(open loop) - E_f(method)) / E_f(open loop) * 100  (eq. 4.2)
            base = theirs[idx].mean(axis=-1)
            return (base - ours[idx].mean(axis=-1)) / base * 100.0  # type: ignore[no-any-return]

        out[name] = bootstrap_ci(convergence, len(common))
    return out


def summarise(
    path: WaypointPath,
    runs: int,
    seed: int,
    surfaces: Sequence[str],
    methods: Sequence[Method | str],
    outcomes: Sequence[RunRecord | RunFailure],
    umbmark: dict[str, UmbmarkRecord] | None = None,
) -> Comparison:
    """Summarise finished runs, however they were driven.

    `outcomes` holds `runs` results per (floor, method) cell, floors outer,
    methods inner, in run order; records carry their seed (run k: ``seed + k``),
    by which convergence pairs each method with the reference method (open loop).
    """
    chosen = [Method.parse(m) for m in methods]
    cells = [(s, m) for s in surfaces for m in chosen]
    if len(outcomes) != len(cells) * runs:
        raise ValueError(f"expected {len(cells) * runs} outcomes ({runs} per cell), got {len(outcomes)}")
    records: dict[tuple[str, Method], list[RunRecord]] = {cell: [] for cell in cells}
    failures: dict[tuple[str, Method], list[RunFailure]] = {cell: [] for cell in cells}
    for i, outcome in enumerate(outcomes):
        cell = cells[i // runs]
        if isinstance(outcome, RunFailure):
            failures[cell].append(outcome)
        else:
            records[cell].append(outcome)
    metrics = {cell: [evaluate(r) for r in recs] for cell, recs in records.items()}

    def by_seed(cell: tuple[str, Method], kind: str) -> dict[int, ErrorMetrics]:
        out = {}
        for record, m in zip(records[cell], metrics[cell], strict=True):
            chosen = m.measured if kind == "measured" else m.true
            if chosen is not None and record.header.seed is not None:
                out[record.header.seed] = chosen
        return out

    results: dict[tuple[str, Method], MethodResult] = {}
    for surface, method in cells:
        cell = (surface, method)
        baseline = (surface, REFERENCE_METHOD)
        reference = baseline if method != REFERENCE_METHOD and baseline in records else None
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
    return Comparison(path, runs, seed, tuple(surfaces), tuple(chosen), results, umbmark or {})
