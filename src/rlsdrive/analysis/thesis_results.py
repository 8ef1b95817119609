"""The thesis's measured results (its tables 4.2-4.7; SPEC §10), to print beside ours."""

from __future__ import annotations

from dataclasses import dataclass

from rlsdrive.run.methods import Method

__all__ = ["THESIS_FLOORS", "THESIS_RESULTS", "ThesisFigures", "thesis_figures"]


@dataclass(frozen=True, slots=True)
class ThesisFigures:
    """One method on one floor, as the thesis measured it (one run on the real robot)."""

    mean_position_error_m: float
    mean_orientation_error_deg: float
    convergence_position_pct: float | None
    convergence_orientation_pct: float | None


THESIS_RESULTS: dict[str, dict[Method, ThesisFigures]] = {
    "carpet": {
        Method.OPEN_LOOP: ThesisFigures(0.119, 2.43, None, None),
        Method.UMBMARK: ThesisFigures(0.023, 1.77, 72.84, 63.08),
        Method.RLS: ThesisFigures(0.016, 0.47, 84.92, 74.19),
    },
    "cement": {
        Method.OPEN_LOOP: ThesisFigures(0.221, 4.81, None, None),
        Method.UMBMARK: ThesisFigures(0.031, 3.01, 69.28, 60.44),
        Method.RLS: ThesisFigures(0.023, 2.33, 80.18, 72.85),
    },
    "plywood": {
        Method.OPEN_LOOP: ThesisFigures(0.297, 6.65, None, None),
        Method.UMBMARK: ThesisFigures(0.043, 4.52, 66.79, 58.03),
        Method.RLS: ThesisFigures(0.038, 3.32, 77.04, 70.94),
    },
}


THESIS_FLOORS = tuple(THESIS_RESULTS)
"""The thesis's three floors, in its order: the default floors of every comparison."""


def thesis_figures(surface: str, method: Method) -> ThesisFigures | None:
    """Return the thesis's figures for a floor and method, or None where the thesis has none."""
    return THESIS_RESULTS.get(surface, {}).get(method)
