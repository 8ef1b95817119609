"""The seed's two tables per floor (mean errors; convergence), as text and Markdown."""

from __future__ import annotations

from rlsdrive.experiments.compare import Comparison
from rlsdrive.experiments.seed_results import seed_figures
from rlsdrive.experiments.stats import Estimate

__all__ = ["convergence_table", "error_table", "failure_notes", "format_estimate"]


def format_estimate(estimate: Estimate | None, digits: int) -> str:
    """``mean [lo, hi]``, or an em dash for a missing value."""
    if estimate is None:
        return "—"
    lo, hi = estimate.ci95
    return f"{estimate.mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _seed(value: float | None, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def _render(header: list[str], rows: list[list[str]], markdown: bool) -> str:
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        return "\n".join(lines)
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    fmt = "  ".join(f"{{:<{w}}}" if i == 0 else f"{{:>{w}}}" for i, w in enumerate(widths))
    return "\n".join(fmt.format(*r) for r in [header, *rows])


def error_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Mean position and orientation errors (eq. 4.1), measured and true, beside the seed's."""
    header = [
        "method",
        "position [m] measured",
        "true",
        "seed",
        "orientation [deg] measured",
        "true",
        "seed",
    ]
    rows = []
    for method in comparison.methods:
        r = comparison.result(surface, method)
        seed = seed_figures(surface, method)
        rows.append(
            [
                method,
                format_estimate(r.measured["mean_position_error_m"], 3),
                format_estimate(r.true["mean_position_error_m"], 3),
                _seed(seed.mean_position_error_m if seed else None, 3),
                format_estimate(r.measured["mean_orientation_error_deg"], 2),
                format_estimate(r.true["mean_orientation_error_deg"], 2),
                _seed(seed.mean_orientation_error_deg if seed else None, 2),
            ]
        )
    return _render(header, rows, markdown)


def convergence_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Convergence %C to the final pose against open loop (eq. 4.2), beside the seed's."""
    header = [
        "method",
        "position [%] measured",
        "true",
        "seed",
        "orientation [%] measured",
        "true",
        "seed",
    ]
    rows = []
    for method in comparison.methods:
        if method == "open-loop":
            continue
        r = comparison.result(surface, method)
        seed = seed_figures(surface, method)
        rows.append(
            [
                method,
                format_estimate(r.measured["convergence_position_pct"], 1),
                format_estimate(r.true["convergence_position_pct"], 1),
                _seed(seed.convergence_position_pct if seed else None, 2),
                format_estimate(r.measured["convergence_orientation_pct"], 1),
                format_estimate(r.true["convergence_orientation_pct"], 1),
                _seed(seed.convergence_orientation_pct if seed else None, 2),
            ]
        )
    return _render(header, rows, markdown)


def failure_notes(comparison: Comparison, surface: str) -> list[str]:
    """One line per method that had to abandon runs on this floor."""
    notes = []
    for method in comparison.methods:
        r = comparison.result(surface, method)
        if r.failures:
            total = len(r.failures) + len(r.records)
            notes.append(
                f"{method}: {len(r.failures)} of {total} runs abandoned (estimates diverged, e.g. seed "
                f"{r.failures[0].seed}); statistics over the {len(r.records)} completed runs"
            )
    return notes
