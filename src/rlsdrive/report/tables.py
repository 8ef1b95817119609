"""The thesis's two tables per floor (mean errors; convergence), as text and Markdown."""

from __future__ import annotations

from collections.abc import Sequence

from rlsdrive.analysis.localization import DropoutSplit, LocalizationChoice
from rlsdrive.analysis.stats import Estimate
from rlsdrive.analysis.summary import Comparison
from rlsdrive.analysis.thesis_results import thesis_figures
from rlsdrive.analysis.verdicts import (
    Outcome,
    Verdict,
    against_feedback,
    against_nominal_tracker,
    against_static,
    increments_against_rls,
)
from rlsdrive.run.methods import REFERENCE_METHOD, Method

__all__ = [
    "adaptation_verdicts",
    "adaptive_discussion",
    "convergence_table",
    "energy_table",
    "error_table",
    "failure_notes",
    "feedback_verdicts",
    "format_estimate",
    "render_table",
    "tracking_line",
    "tracking_table",
    "tracking_verdicts",
    "umbmark_lines",
    "verdict_line",
]


def format_estimate(estimate: Estimate | None, digits: int) -> str:
    """``mean [lo, hi]``, or an em dash for a missing value."""
    if estimate is None:
        return "—"
    lo, hi = estimate.ci95
    return f"{estimate.mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _thesis(value: float | None, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def render_table(header: list[str], rows: list[list[str]], markdown: bool) -> str:
    """Lay out `rows` under `header`: a Markdown table, or aligned text columns (the first to the left)."""
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in rows]
        return "\n".join(lines)
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    fmt = "  ".join(f"{{:<{w}}}" if i == 0 else f"{{:>{w}}}" for i, w in enumerate(widths))
    return "\n".join(fmt.format(*r) for r in [header, *rows])


def _two_metric_table(
    comparison: Comparison,
    surface: str,
    columns: tuple[tuple[str, str, int, int], tuple[str, str, int, int]],
    methods: list[Method],
    markdown: bool,
) -> str:
    """Rows of methods; per metric (label, name, digits, thesis digits): measured, true, thesis."""
    header = ["method"]
    for label, _, _, _ in columns:
        header += [f"{label} measured", "true", "thesis"]
    rows = []
    for method in methods:
        r = comparison.result(surface, method)
        thesis = thesis_figures(surface, method)
        row = [str(method)]
        for _, name, digits, thesis_digits in columns:
            thesis_value = getattr(thesis, name) if thesis else None
            row += [
                format_estimate(r.measured[name], digits),
                format_estimate(r.true[name], digits),
                _thesis(thesis_value, thesis_digits),
            ]
        rows.append(row)
    return render_table(header, rows, markdown)


def error_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Mean position and orientation errors (eq. 4.1), measured and true, beside the thesis's."""
    columns = (
        ("position [m]", "mean_position_error_m", 3, 3),
        ("orientation [deg]", "mean_orientation_error_deg", 2, 2),
    )
    return _two_metric_table(comparison, surface, columns, list(comparison.methods), markdown)


def convergence_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Convergence %C to the final pose against open loop (eq. 4.2), beside the thesis's."""
    columns = (
        ("position [%]", "convergence_position_pct", 1, 2),
        ("orientation [%]", "convergence_orientation_pct", 1, 2),
    )
    methods = [m for m in comparison.methods if m != REFERENCE_METHOD]
    return _two_metric_table(comparison, surface, columns, methods, markdown)


def energy_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Kinetic energy (mean m V^2 / 2; measured, true) and the energy the motors spend (from the commands)."""
    header = ["method", "kinetic [J] measured", "true", "motor [J]"]
    rows = []
    for method in comparison.methods:
        r = comparison.result(surface, method)
        rows.append(
            [
                str(method),
                format_estimate(r.measured["kinetic_energy_j"], 3),
                format_estimate(r.true["kinetic_energy_j"], 3),
                format_estimate(r.measured["motor_energy_j"], 2),
            ]
        )
    return render_table(header, rows, markdown)


def _tracking_methods(comparison: Comparison) -> list[Method]:
    return [m for m in comparison.methods if m.tracks]


def tracking_table(comparison: Comparison, surface: str, markdown: bool = False) -> str:
    """Tabulate the tracking methods' cross-track error (RMS, largest), time to finish and motor energy."""
    header = ["method", "cross-track RMS [m] true", "measured", "largest [m] true", "time [s]", "motor [J]"]
    rows = []
    for method in _tracking_methods(comparison):
        r = comparison.result(surface, method)
        rows.append(
            [
                str(method),
                format_estimate(r.true["cross_track_rms_m"], 4),
                format_estimate(r.measured["cross_track_rms_m"], 4),
                format_estimate(r.true["cross_track_max_m"], 3),
                format_estimate(r.measured["duration_s"], 1),
                format_estimate(r.measured["motor_energy_j"], 2),
            ]
        )
    return render_table(header, rows, markdown)


def tracking_verdicts(comparison: Comparison, surface: str) -> list[str]:
    """Each adapted tracker's true cross-track RMS against the nominal tracker's on the same seeds: the
    ratio nominal / adapted of the means (> 1: adaptation helps), with a paired bootstrap 95 % CI."""
    return [tracking_line(v) for v in against_nominal_tracker(comparison, surface)]


_TRACKING_WORDS = {Outcome.BETTER: "smaller", Outcome.WORSE: "larger", Outcome.TIED: "not told apart"}


def tracking_line(verdict: Verdict) -> str:
    """Render a tracking verdict (`Question.TRACKING`) as the report's sentence."""
    assert verdict.ratio is not None
    e = verdict.ratio
    lo, hi = e.ci95
    return (
        f"{verdict.surface}: true cross-track RMS, {verdict.baseline}'s over {verdict.method}'s: "
        f"{e.mean:.2f}x [{lo:.2f}, {hi:.2f}] ({verdict.method}'s {_TRACKING_WORDS[verdict.outcome]}; "
        f"{verdict.paired} paired seeds)"
    )


def _final_estimate_gaps(comparison: Comparison, surface: str) -> list[float]:
    """Largest |difference| of alpha..psi between the two variants' final estimates, seed by seed."""
    finals: dict[Method, dict[int | None, tuple[float, ...]]] = {}
    for method in (Method.RLS, Method.RLS_INCREMENTS):
        finals[method] = {
            r.header.seed: r.estimates[-1][1].as_tuple()
            for r in comparison.result(surface, method).records
            if r.estimates
        }
    common = [k for k in finals[Method.RLS] if k in finals[Method.RLS_INCREMENTS]]
    return [
        max(abs(a - b) for a, b in zip(finals[Method.RLS][k], finals[Method.RLS_INCREMENTS][k], strict=True))
        for k in common
    ]


_INCREMENTS_WORDS = {
    Outcome.BETTER: "rls-increments lower",
    Outcome.WORSE: "rls lower",
    Outcome.TIED: "intervals overlap",
}


def _increments_cell(verdicts: dict[str, Verdict], metric: str, digits: int) -> str:
    """rls-increments against rls on `metric`: which is lower, when the intervals say so."""
    verdict = verdicts.get(metric)
    if verdict is None:
        return "not comparable (no completed runs)"
    theirs, ours = format_estimate(verdict.theirs, digits), format_estimate(verdict.ours, digits)
    both = f"rls {theirs}, rls-increments {ours}"
    return f"{_INCREMENTS_WORDS[verdict.outcome]}: {both}"


def adaptive_discussion(comparison: Comparison) -> list[str]:
    """When both adaptive variants ran: how they compare on each floor, computed from the runs (Markdown)."""
    if not {Method.RLS, Method.RLS_INCREMENTS} <= set(comparison.methods):
        return []
    gate = {
        r.header.config.estimator.min_update_duration
        for res in comparison.results.values()
        for r in res.records
    }
    lines = [
        "## Speed-based and increment-based RLS",
        "",
        "`rls` (the thesis) fits the parameters to the body speeds measured over each segment; "
        "`rls-increments` (the appended paper) to the pose increments, projected on the midpoint "
        "heading. On turn-and-go segments (straight legs, turns on the spot) the increment equations are "
        "the speed equations multiplied by the duration, so with the same segments both should land on "
        "close estimates. Duration gate of these runs: " + ", ".join(f"{g:g} s" for g in sorted(gate)) + ".",
        "",
        "| floor | final estimates apart, median [max] | mean position error [m] "
        "| mean orientation error [deg] |",
        "|---|---|---|---|",
    ]
    for surface in comparison.surfaces:
        gaps = sorted(_final_estimate_gaps(comparison, surface))
        apart = f"{gaps[len(gaps) // 2]:.1e} [{gaps[-1]:.1e}] over {len(gaps)} paired runs" if gaps else "—"
        verdicts = {v.metric: v for v in increments_against_rls(comparison, surface)}
        position = _increments_cell(verdicts, "mean_position_error_m", 3)
        heading = _increments_cell(verdicts, "mean_orientation_error_deg", 2)
        lines.append(f"| {surface} | {apart} | {position} | {heading} |")
    lines.append("")
    return lines


def adaptation_verdicts(comparison: Comparison, surface: str, kind: str = "true") -> list[str]:
    """Against the best static calibration on this floor, what each adaptive method gains, from the runs.

    The best static calibration is the calibrated method that does not adapt
    with the lowest mean position error; each adaptive method is compared
    with it on the mean position error (`kind`: ``true`` or ``measured``),
    and called better or worse only when the 95 % intervals are apart
    (`rlsdrive.analysis.verdicts.against_static`).
    """
    return [verdict_line(v) for v in against_static(comparison, surface, kind)]


def feedback_verdicts(comparison: Comparison, surface: str, kind: str = "true") -> list[str]:
    """Against plain feedback (the nominal model, re-planned from every reading), what each adaptive
    method gains on this floor: adaptation's own share, with the same feedback around it."""
    return [verdict_line(v) for v in against_feedback(comparison, surface, kind)]


def verdict_line(verdict: Verdict) -> str:
    """Render a verdict on the mean position error (static, feedback) as the report's sentence."""
    change = verdict.change_pct
    word = {
        Outcome.BETTER: f"beats it by {-change:.0f} %",
        Outcome.WORSE: f"loses to it by {change:.0f} %",
        Outcome.TIED: f"is not told apart from it ({change:+.0f} %, intervals overlap)",
    }[verdict.outcome]
    return (
        f"{verdict.surface}: {verdict.method} {format_estimate(verdict.ours, 3)} m {word}: "
        f"{verdict.baseline} {format_estimate(verdict.theirs, 3)} m ({verdict.kind} mean position error)"
    )


def failure_notes(comparison: Comparison, surface: str) -> list[str]:
    """One line per method that had to abandon runs on this floor."""
    notes = []
    for method in comparison.methods:
        r = comparison.result(surface, method)
        if r.failures:
            total = len(r.failures) + len(r.records)
            why = ", ".join(sorted({f.reason.split(":")[0] for f in r.failures}))
            notes.append(
                f"{method}: {len(r.failures)} of {total} runs abandoned ({why}, e.g. seed "
                f"{r.failures[0].seed}); statistics over the {len(r.records)} completed runs"
            )
    return notes


def umbmark_lines(comparison: Comparison) -> list[str]:
    """One line per floor on the UMBmark calibration behind the ``umbmark`` row."""
    lines = []
    for surface, calibration in comparison.umbmark.items():
        r = calibration.result
        used = " (used on every floor)" if comparison.umbmark_floor else ""
        lines.append(
            f"umbmark calibration on {surface}{used}: E_d = {r.e_d:.5f}, E_b = {r.e_b:.5f}, "
            f"legs x{r.leg_scale:.4f}, E_max,syst = {r.e_max_syst:.3f} m ({2 * calibration.settings.runs} "
            f"squares of {calibration.settings.side:g} m, {calibration.settings.correction})"
        )
    return lines


def localization_table(
    choices: Sequence[LocalizationChoice], surface: str, floor: float = 0.0, markdown: bool = False
) -> str:
    """Per method on `surface`: mean position error with the first localization, and with its best.

    With the sensors' `floor` (m, > 0), the best error is also given as a multiple of it.
    """
    rows = []
    baseline = "first"
    for choice in choices:
        if choice.surface != surface:
            continue
        baseline = str(choice.baseline)
        gain = choice.gain
        rows.append(
            [
                str(choice.method),
                format_estimate(choice.baseline_error, 4),
                f"{choice.best} (own filter)" if choice.method.own_localizer else choice.best,
                format_estimate(choice.best_error, 4),
                "—" if gain is None else f"{gain:.2f}x",
                *(
                    [f"{choice.best_error.mean / floor:.2f}" if choice.best_error else "—"]
                    if floor > 0.0
                    else []
                ),
                format_estimate(choice.best_duration, 0),
                format_estimate(choice.best_motor_energy, 1),
            ]
        )
    header = ["method", f"{baseline} [m]", "best", "its error [m]", "gain"]
    header += [*(["/ floor"] if floor > 0.0 else []), "time [s]", "motor [J]"]
    return render_table(header, rows, markdown)


def dropout_table(splits: Sequence[DropoutSplit], markdown: bool = False) -> str:
    """Tabulate the true mean position error at waypoints inside the dropout zones, outside, and the ratio."""
    rows = [
        [
            split.surface,
            str(split.method),
            format_estimate(split.inside, 4),
            format_estimate(split.outside, 4),
            "—" if split.ratio is None else f"{split.ratio:.2f}",
        ]
        for split in splits
    ]
    return render_table(["floor", "method", "inside [m]", "outside [m]", "ratio"], rows, markdown)
