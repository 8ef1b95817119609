"""The thesis's measured results (its tables 4.2-4.7; SPEC §10), to print beside ours."""

from __future__ import annotations

from dataclasses import dataclass

from rlsdrive.run.methods import Method

__all__ = ["SEED_FLOORS", "SEED_RESULTS", "SeedFigures", "seed_figures"]


@dataclass(frozen=True, slots=True)
class SeedFigures:
    """One method on one floor, as the thesis measured it (one run on the real robot)."""

    mean_position_error_m: float
    mean_orientation_error_deg: float
    convergence_position_pct: float | None
    convergence_orientation_pct: float | None


SEED_RESULTS: dict[str, dict[Method, SeedFigures]] = {
    "carpet": {
        Method.OPEN_LOOP: SeedFigures(0.119, 2.43, None, None),
        Method.UMBMARK: SeedFigures(0.023, 1.77, 72.84, 63.08),
        Method.RLS: SeedFigures(0.016, 0.47, 84.92, 74.19),
    },
    "cement": {
        Method.OPEN_LOOP: SeedFigures(0.221, 4.81, None, None),
        Method.UMBMARK: SeedFigures(0.031, 3.01, 69.28, 60.44),
        Method.RLS: SeedFigures(0.023, 2.33, 80.18, 72.85),
    },
    "plywood": {
        Method.OPEN_LOOP: SeedFigures(0.297, 6.65, None, None),
        Method.UMBMARK: SeedFigures(0.043, 4.52, 66.79, 58.03),
        Method.RLS: SeedFigures(0.038, 3.32, 77.04, 70.94),
    },
}


SEED_FLOORS = tuple(SEED_RESULTS)
"""The thesis's three floors, in its order: the default floors of every comparison."""


def seed_figures(surface: str, method: Method) -> SeedFigures | None:
    """Return the thesis's figures for a floor and method, or None where the thesis has none."""
    return SEED_RESULTS.get(surface, {}).get(method)
