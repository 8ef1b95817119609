"""Figures like the thesis's (its figures 4.6-4.17), from records; no plotting elsewhere.

Every function returns a `matplotlib.figure.Figure` and never shows it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.analysis.stats import mean_ci
from rlsdrive.analysis.summary import Comparison
from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.datatypes import KinematicParams
from rlsdrive.paths import WaypointPath, reference_poses
from rlsdrive.report import styles
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord
from rlsdrive.studies.paper import PaperResult

__all__ = [
    "estimates_figure",
    "orientation_errors_figure",
    "orientations_figure",
    "paper_errors_figure",
    "paper_path_figure",
    "position_errors_figure",
    "positions_figure",
    "run_errors_figure",
    "trajectory_figure",
    "umbmark_figure",
]


def _colour(method: Method) -> str:
    return styles.colour(method)


def _draw_reference(ax: Axes, path: WaypointPath) -> None:
    xs = [p.x for p in path.waypoints]
    ys = [p.y for p in path.waypoints]
    ax.plot(xs, ys, "k-", lw=1.5, label="reference", zorder=1)
    ax.plot(xs, ys, "o", mfc="none", mec="tab:blue", ms=8, zorder=2)


def _one_run(comparison: Comparison, surface: str) -> tuple[int | None, dict[Method, RunRecord]]:
    """Find the first seed every method completed, and each method's record of it."""
    seeds = [
        {r.header.seed for r in comparison.result(surface, m).records if r.header.seed is not None}
        for m in comparison.methods
    ]
    common = sorted(set.intersection(*seeds)) if seeds else []
    if not common:
        return None, {}
    seed = common[0]
    return seed, {
        m: next(r for r in comparison.result(surface, m).records if r.header.seed == seed)
        for m in comparison.methods
    }


def positions_figure(comparison: Comparison, surface: str) -> Figure:
    """Draw the reference path and the measured (solid) and true (dashed) waypoint positions of one run."""
    seed, chosen = _one_run(comparison, surface)
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    ax = fig.add_subplot()
    _draw_reference(ax, comparison.path)
    for method in comparison.methods:
        record = chosen.get(method)
        if record is None:
            continue
        xs = [w.measured.x for w in record.waypoints]
        ys = [w.measured.y for w in record.waypoints]
        ax.plot(xs, ys, "-s", color=_colour(method), ms=4, lw=1.2, label=f"{method} (measured)")
        if record.has_truth:
            tx = [w.true.x for w in record.waypoints if w.true]
            ty = [w.true.y for w in record.waypoints if w.true]
            ax.plot(tx, ty, "--", color=_colour(method), lw=0.8, alpha=0.7)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Positions at the waypoints ({surface}, seed {seed}; dashed: true)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center", fontsize=8)
    return fig


def orientations_figure(comparison: Comparison, surface: str) -> Figure:
    """Draw the reference and measured headings at every waypoint, one run."""
    seed, chosen = _one_run(comparison, surface)
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    refs = reference_poses(comparison.path)
    index = np.arange(len(refs))
    ax.plot(index, np.degrees([r.theta for r in refs]), "k-o", lw=1.5, ms=4, label="reference")
    for method in comparison.methods:
        record = chosen.get(method)
        if record is None:
            continue
        headings = np.degrees(np.unwrap([w.measured.theta for w in record.waypoints]))
        ax.plot(
            [w.index for w in record.waypoints],
            headings,
            "-s",
            color=_colour(method),
            ms=3,
            label=method,
        )
    ax.set_xlabel("waypoint")
    ax.set_ylabel("heading [deg]")
    ax.set_title(f"Measured orientations ({surface}, seed {seed})")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _errors_figure(comparison: Comparison, surface: str, which: str) -> Figure:
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for method in comparison.methods:
        per_run = comparison.result(surface, method).per_run("measured")
        if not per_run:
            continue
        if which == "position":
            data = np.array([m.position_errors for m in per_run])
        else:
            data = np.degrees(np.array([m.orientation_errors for m in per_run]))
        waypoints = np.arange(1, data.shape[1] + 1)
        cis = [mean_ci(list(column)) for column in data.T]
        mean = np.array([c.mean for c in cis])
        ax.plot(waypoints, mean, "-o", color=_colour(method), ms=3, label=method)
        ax.fill_between(
            waypoints,
            [c.ci95[0] for c in cis],
            [c.ci95[1] for c in cis],
            color=_colour(method),
            alpha=0.2,
            lw=0,
        )
    unit = "m" if which == "position" else "deg"
    ax.set_xlabel("waypoint")
    ax.set_ylabel(f"{which} error [{unit}]")
    ax.set_title(f"Measured {which} error per waypoint ({surface}; mean of {comparison.runs} runs, 95 % CI)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def position_errors_figure(comparison: Comparison, surface: str) -> Figure:
    """Mean measured position error per waypoint with its 95 % band, every method."""
    return _errors_figure(comparison, surface, "position")


def orientation_errors_figure(comparison: Comparison, surface: str) -> Figure:
    """Mean measured orientation error per waypoint with its 95 % band, every method."""
    return _errors_figure(comparison, surface, "orientation")


def trajectory_figure(
    record: RunRecord,
    true_trajectory: tuple[Sequence[float], Sequence[float]] | None = None,
) -> Figure:
    """One run: reference path, measured poses after every segment, true trajectory."""
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    ax = fig.add_subplot()
    _draw_reference(ax, record.header.path)
    if true_trajectory is not None:
        ax.plot(
            true_trajectory[0],
            true_trajectory[1],
            "-",
            color="0.5",
            lw=1.0,
            label="true trajectory",
        )
    xs = [record.waypoints[0].measured.x] + [s.after.x for s in record.segments]
    ys = [record.waypoints[0].measured.y] + [s.after.y for s in record.segments]
    ax.plot(xs, ys, "s", color=_colour(record.header.method), ms=4, label="measured after each segment")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{record.header.method} on {record.header.surface or 'robot'}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def run_errors_figure(record: RunRecord) -> Figure:
    """One run: position and orientation error at every waypoint, measured and true."""
    metrics = evaluate(record)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    rows = [("measured", metrics.measured)]
    if metrics.true is not None:
        rows.append(("true", metrics.true))
    for label, m in rows:
        waypoints = np.arange(1, len(m.position_errors) + 1)
        style = "-o" if label == "measured" else "--^"
        top.plot(waypoints, m.position_errors, style, ms=3, label=label)
        bottom.plot(waypoints, np.degrees(m.orientation_errors), style, ms=3, label=label)
    top.set_ylabel("position error [m]")
    bottom.set_ylabel("orientation error [deg]")
    bottom.set_xlabel("waypoint")
    top.legend(fontsize=8)
    top.grid(True, alpha=0.3)
    bottom.grid(True, alpha=0.3)
    top.set_title(f"Errors per waypoint: {record.header.method} on {record.header.surface or 'robot'}")
    return fig


def estimates_figure(record: RunRecord, truth: Sequence[tuple[float, KinematicParams]] = ()) -> Figure:
    """Evolution of the estimated alpha, beta, gamma, psi over one run.

    With `truth` (time, parameters), the floor's true effective parameters
    are drawn as dashed steps of the same colours.
    """
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    estimates = record.estimates
    times = [0.0] + [t for t, _ in estimates]
    values = [record.header.initial_params.as_tuple()] + [p.as_tuple() for _, p in estimates]
    for i, name in enumerate(("alpha", "beta", "gamma", "psi")):
        line = ax.plot(times, [v[i] for v in values], "-", lw=1.2, label=name)[0]
        if truth:
            ax.step(
                [t for t, _ in truth],
                [p.as_tuple()[i] for _, p in truth],
                "--",
                where="post",
                color=line.get_color(),
                lw=0.9,
                alpha=0.8,
            )
    ax.axhline(1.0, color="k", lw=0.8, alpha=0.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("estimate")
    title = f"{record.header.method}: kinematic parameters estimated online ({len(estimates)} updates)"
    ax.set_title(title + ("; dashed: the floor's true values" if truth else ""), fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if not estimates:
        ax.text(0.5, 0.5, "no estimator in this method", transform=ax.transAxes, ha="center")
    return fig


def umbmark_figure(before: UmbmarkRecord, after: UmbmarkRecord | None = None) -> Figure:
    """End-point clusters of the CW and CCW squares with their centres of gravity (Borenstein's fig.).

    Before correction filled markers, after correction hollow ones; the
    centres of gravity are crosses.
    """
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    ax = fig.add_subplot()
    colours = {"cw": "tab:red", "ccw": "tab:blue"}
    stages = [("before", before, "o", "full")]
    if after is not None:
        stages.append(("after", after, "o", "none"))
    for stage, record, marker, fill in stages:
        for direction in ("cw", "ccw"):
            errors = np.array(record.errors(direction))
            cg = record.result.cg_cw if direction == "cw" else record.result.cg_ccw
            ax.plot(
                errors[:, 0],
                errors[:, 1],
                marker,
                color=colours[direction],
                fillstyle=fill,
                ms=6,
                ls="none",
                label=f"{direction.upper()} {stage}",
            )
            ax.plot(*cg, "x", color=colours[direction], ms=12, mew=2)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x error [m]")
    ax.set_ylabel("y error [m]")
    title = f"UMBmark, {before.settings.side:g} m square: E_max,syst {before.result.e_max_syst:.3f} m"
    if after is not None:
        title += f" -> {after.result.e_max_syst:.3f} m"
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def paper_path_figure(result: PaperResult, index: int = 0) -> Figure:
    """Draw the paper's figs. 2 and 4: the desired path and the followed one, without and with adaptation."""
    fig = Figure(figsize=(5.6, 6.4), layout="constrained")
    ax = fig.add_subplot()
    xs, ys = zip(*result.settings.via_points, strict=True)
    ax.plot(xs, ys, "k--o", mfc="none", label="desired")
    for runs, label, colour in (
        (result.runs_without, "without adaptation", "tab:red"),
        (result.runs_with, "with adaptation", "tab:blue"),
    ):
        poses = runs[index].poses
        ax.plot([p.x for p in poses], [p.y for p in poses], "-o", color=colour, ms=4, label=label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"Kachour et al. 2017 scenario on {result.settings.floor}, run {index}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def paper_errors_figure(result: PaperResult) -> Figure:
    """Draw the paper's figs. 3 and 5: distance to the via point per step, mean and 95 % CI over runs."""
    fig = Figure(figsize=(6.4, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for runs, label, colour in (
        (result.runs_without, "without adaptation", "tab:red"),
        (result.runs_with, "with adaptation", "tab:blue"),
    ):
        steps = len(runs[0].errors_m)
        estimates = [mean_ci([r.errors_m[k] for r in runs]) for k in range(steps)]
        ks = np.arange(1, steps + 1)
        ax.plot(ks, [e.mean for e in estimates], "-o", color=colour, label=label)
        ax.fill_between(
            ks, [e.ci95[0] for e in estimates], [e.ci95[1] for e in estimates], color=colour, alpha=0.2
        )
    ax.set_xlabel("step k")
    ax.set_ylabel("distance to via point k [m]")
    ax.set_title(f"Errors per step over {len(result.runs_with)} runs")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig
