"""Writing a comparison to disk: results.json, results.csv, results.xlsx, records, figures, report."""

from __future__ import annotations

import csv
import json
import math
import os
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path as FilePath
from typing import Any

from rustpy_xlsxwriter import write_worksheets

from rlsdrive.analysis.metrics import RUN_METRICS
from rlsdrive.analysis.summary import METRICS, Comparison, summarise
from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.paths import reference_poses
from rlsdrive.report import plots
from rlsdrive.report.files import OutputError, WriteFailures, replacing, save_figure, write_text
from rlsdrive.report.forked import Alongside
from rlsdrive.report.mcap import write_mcap
from rlsdrive.report.tables import (
    adaptation_verdicts,
    adaptive_discussion,
    convergence_table,
    energy_table,
    error_table,
    failure_notes,
    feedback_verdicts,
    tracking_table,
    tracking_verdicts,
    umbmark_lines,
)
from rlsdrive.run.batch import RunFailure
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord
from rlsdrive.studies.paper import PAPER_TABLE_II, PaperResult

__all__ = [
    "COMPARISON_FILES",
    "EXCEL_ROWS",
    "RUN_FILES",
    "UMBMARK_FILES",
    "RecordsAlongside",
    "comparison_figures",
    "paper_files",
    "record_files",
    "write_comparison",
    "write_csv",
    "write_json",
    "write_localization",
    "write_mcap_folder",
    "write_paper",
    "write_report",
    "write_run",
    "write_run_files",
    "write_umbmark",
    "write_xlsx",
]

_FIGURES = {
    "positions": plots.positions_figure,
    "orientations": plots.orientations_figure,
    "position_errors": plots.position_errors_figure,
    "orientation_errors": plots.orientation_errors_figure,
}


COMPARISON_FILES = ("report.md", "results.json", "results.csv", "results.xlsx", "localization.md")
"""The files `write_comparison` (and `write_localization`) write into a comparison's folder."""

RUN_FILES = ("record.jsonl", "trajectory.png", "errors.png", "estimates.png")
"""The files of one run's folder (`write_run`; the record a journal or saved)."""

UMBMARK_FILES = ("umbmark.json", "umbmark.png")
"""The files `write_umbmark` writes into its folder."""


def comparison_figures(surfaces: Iterable[str], methods: Iterable[Method | str]) -> Iterator[str]:
    """The figures `write_comparison` may write in its ``figures/`` folder, as ``figures/<name>``."""
    chosen = list(methods)
    for surface in surfaces:
        yield from (f"figures/{surface}_{name}.png" for name in _FIGURES)
        yield from (f"figures/{surface}_{method}_estimates.png" for method in chosen)


def record_files(
    surfaces: Iterable[str], methods: Iterable[Method], seed: int, runs: int, suffix: str = ".jsonl"
) -> Iterator[str]:
    """The name of every run's file of a comparison (its record, or its MCAP file with `suffix`)."""
    chosen = list(methods)
    for surface in surfaces:
        for method in chosen:
            for k in range(runs):
                yield _record_name(surface, method, seed + k) + suffix


def paper_files(floors: Iterable[str]) -> Iterator[str]:
    """The files `write_paper` writes into its folder."""
    yield "paper.json"
    for floor in floors:
        yield from (f"paper-path-{floor}.png", f"paper-errors-{floor}.png")


def write_json(comparison: Comparison, file: FilePath) -> None:
    """The results.json contract (docs/results.md), written whole or not at all."""
    write_text(file, json.dumps(comparison.to_json_dict(), indent=2, allow_nan=False) + "\n")


def write_localization(lines: Sequence[str], out: FilePath) -> FilePath:
    """The localization tables (`console.localization_lines`) as ``localization.md`` in `out`."""
    file = out / "localization.md"
    write_text(file, "# Localization\n\n```\n" + "\n".join(lines).strip("\n") + "\n```\n")
    return file


def _summary_rows(comparison: Comparison) -> tuple[list[str], list[list[object]]]:
    header = ["surface", "method", "runs", "kind"]
    for metric in METRICS:
        header += [metric, f"{metric}_ci95_low", f"{metric}_ci95_high"]
    rows: list[list[object]] = []
    for surface in comparison.surfaces:
        for method in comparison.methods:
            r = comparison.result(surface, method)
            for kind, stats in (("measured", r.measured), ("true", r.true)):
                row: list[object] = [surface, str(method), len(r.records), kind]
                for metric in METRICS:
                    e = stats[metric]
                    row += [None, None, None] if e is None else [e.mean, e.ci95[0], e.ci95[1]]
                rows.append(row)
    return header, rows


def write_csv(comparison: Comparison, file: FilePath) -> None:
    """One row per (surface, method, measured/true): every metric's mean and 95 % CI."""
    header, rows = _summary_rows(comparison)
    with replacing(file) as temporary, temporary.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if v is None else v for v in row])


_WAYPOINT_COLUMNS = (
    "surface",
    "method",
    "seed",
    "waypoint",
    "x_ref_m",
    "y_ref_m",
    "theta_ref_deg",
    "x_measured_m",
    "y_measured_m",
    "theta_measured_deg",
    "x_true_m",
    "y_true_m",
    "theta_true_deg",
    "position_error_m",
    "orientation_error_deg",
)


def _run_rows(comparison: Comparison) -> tuple[list[list[object]], list[list[object]]]:
    """One row per completed run (its scalar metrics) and one per waypoint of every run."""
    runs: list[list[object]] = []
    waypoints: list[list[object]] = []
    for surface in comparison.surfaces:
        for method in comparison.methods:
            result = comparison.result(surface, method)
            for record, metrics in zip(result.records, result.metrics, strict=True):
                cell: list[object] = [surface, str(method), record.header.seed]
                true_values = metrics.true.row() if metrics.true else [None] * len(RUN_METRICS)
                runs.append([*cell, *metrics.measured.row(), *true_values])
                refs = reference_poses(record.header.path)
                for w in record.waypoints[1:]:
                    ref, t = refs[w.index], w.true
                    waypoints.append(
                        [
                            *cell,
                            w.index,
                            ref.x,
                            ref.y,
                            math.degrees(ref.theta),
                            w.measured.x,
                            w.measured.y,
                            math.degrees(w.measured.theta),
                            t.x if t else None,
                            t.y if t else None,
                            math.degrees(t.theta) if t else None,
                            metrics.measured.position_errors[w.index - 1],
                            math.degrees(metrics.measured.orientation_errors[w.index - 1]),
                        ]
                    )
    return runs, waypoints


EXCEL_ROWS = 1_048_576
"""Rows in an Excel sheet, its header included: a longer table goes on in a sheet named ``<name> 2``."""


def write_xlsx(comparison: Comparison, file: FilePath) -> None:
    """An Excel workbook: summary, one row per run, one row per waypoint of every run.

    Written by rust_xlsxwriter (through `rustpy_xlsxwriter`), row by row as the rows are made, in
    its constant-memory mode: five times as fast as XlsxWriter on a large comparison's waypoints
    (`benchmarks/campaign_phases.py --write`), and every float written in its shortest form that
    reads back to the same number. A table longer than a sheet (`EXCEL_ROWS`: the waypoints of some
    3,800 runs per cell of the default comparison) goes on in further sheets, ``waypoints 2`` and
    on, each with the header. A value that is missing or not a finite number is an empty cell.
    """
    header, rows = _summary_rows(comparison)
    run_rows, waypoint_rows = _run_rows(comparison)
    run_header = [
        "surface",
        "method",
        "seed",
        *[f"measured_{n}" for n in RUN_METRICS],
        *[f"true_{n}" for n in RUN_METRICS],
    ]
    sheets: list[tuple[str, Iterable[dict[str, Any]]]] = [
        (
            f"{title} {k // (EXCEL_ROWS - 1) + 1}" if k else title,
            _records(columns, content[k : k + EXCEL_ROWS - 1]),
        )
        for title, columns, content in (
            ("summary", header, rows),
            ("runs", run_header, run_rows),
            ("waypoints", list(_WAYPOINT_COLUMNS), waypoint_rows),
        )
        for k in range(0, max(len(content), 1), EXCEL_ROWS - 1)
    ]
    with replacing(file) as temporary:
        try:
            write_worksheets(
                sheets, str(temporary), freeze_panes={"general": {"row": 1, "col": 0}}, bold_headers=True
            )
        except BaseException as error:  # the writer panics on a failed write: its OS error as ours
            code = re.search(r"Os \{ code: (\d+)", str(error))
            if type(error).__name__ != "PanicException" or code is None:
                raise
            raise OSError(int(code[1]), os.strerror(int(code[1]))) from None


def _records(columns: Sequence[str], rows: Sequence[Sequence[object]]) -> Iterator[dict[str, Any]]:
    """`rows` as the writer takes them, a mapping of `columns` to values each (made as it reads
    them); no rows: one of empty cells, so that the sheet still has its header."""
    if not rows:
        yield dict.fromkeys(columns)
    for row in rows:
        yield dict(zip(columns, row, strict=True))


def write_report(comparison: Comparison, directory: FilePath, figures: dict[str, list[str]]) -> FilePath:
    """A one-page Markdown report embedding the tables and figures."""
    lines = [
        "# rlsdrive comparison",
        "",
        f"Path `{comparison.path.name}` ({comparison.path.length:.1f} m, "
        f"{len(comparison.path.waypoints)} waypoints); {comparison.runs} runs per method and floor, "
        f"simulator seeds {comparison.seed}..{comparison.seed + comparison.runs - 1} "
        "(paired across methods).",
        "",
        "Values are means over the runs with their 95 % confidence intervals; *measured* is what",
        "the simulated positioning system and compass saw (comparable with the seed), *true* is",
        "what the simulated robot really did. The seed's figures are single runs on the real robot.",
        "",
    ]
    lines += [f"- {line}" for line in umbmark_lines(comparison)]
    if comparison.umbmark:
        lines.append("")
    for surface in comparison.surfaces:
        lines += [
            f"## {surface}",
            "",
            "Mean errors (eq. 4.1)",
            "",
            error_table(comparison, surface, True),
            "",
        ]
        lines += [f"*Note: {note}.*\n" for note in failure_notes(comparison, surface)]
        if comparison.has_reference:
            lines += [
                "Convergence to the final pose against open loop, % (eq. 4.2)",
                "",
                convergence_table(comparison, surface, True),
                "",
            ]
        lines += ["Energy: kinetic (mean m V² / 2) and spent by the motors (docs/estimation.md)", ""]
        lines += [energy_table(comparison, surface, True), ""]
        if any(m.tracks for m in comparison.methods):
            lines += [
                "Continuous tracking: distance from the path at every control tick (docs/control.md)",
                "",
            ]
            lines += [tracking_table(comparison, surface, True), ""]
            lines += [f"- {v}" for v in tracking_verdicts(comparison, surface)]
            lines.append("")
        for name in figures.get(surface, []):
            lines += [f"![{surface} {name}](figures/{name})", ""]
    verdicts = [
        v
        for s in comparison.surfaces
        for k in ("true", "measured")
        for v in adaptation_verdicts(comparison, s, k)
    ]
    if verdicts:
        where = (
            f"calibrated on {comparison.umbmark_floor}" if comparison.umbmark_floor else "each floor's own"
        )
        lines += [
            "## When does adaptation pay?",
            "",
            f"Each adaptive method against the best static calibration (UMBmark, {where}) on the same "
            "floor; better or worse only where the 95 % intervals are apart.",
            "",
            *[f"- {v}" for v in verdicts],
            "",
        ]
    against_feedback = [
        v
        for s in comparison.surfaces
        for k in ("true", "measured")
        for v in feedback_verdicts(comparison, s, k)
    ]
    if against_feedback:
        lines += [
            "## Adaptation against plain feedback",
            "",
            "Each adaptive method against `feedback`, which re-plans from every reading with the nominal "
            "model: what the estimated parameters add to the same feedback; better or worse only where the "
            "95 % intervals are apart. On ice and sand, where one move's effective parameters depend on its "
            'length (docs/simulation.md, "Sand and ice"), this is where adaptation can lose.',
            "",
            *[f"- {v}" for v in against_feedback],
            "",
        ]
    lines += adaptive_discussion(comparison)
    lines += [
        "Files: `results.json`, `results.csv`, `results.xlsx`, one record per run in `records/`.",
        "",
    ]
    report = directory / "report.md"
    write_text(report, "\n".join(lines))
    return report


def write_comparison(
    comparison: Comparison, directory: FilePath, records: bool = True
) -> dict[str, FilePath]:
    """Write every output of a comparison into `directory`; returns the main files.

    The workbook and the run records, the longest to write, are each written alongside the rest in
    a process of their own (forked: it reads the comparison without a copy being sent), where the
    platform forks.
    """
    directory.mkdir(parents=True, exist_ok=True)
    figure_dir = directory / "figures"
    figure_dir.mkdir(exist_ok=True)
    files = {
        "json": directory / "results.json",
        "csv": directory / "results.csv",
        "xlsx": directory / "results.xlsx",
    }
    if records:
        (directory / "records").mkdir(exist_ok=True)
    reports = [WriteFailures(write_xlsx)]
    alongside = [Alongside(f"writing {files['xlsx'].name}", reports[0], comparison, files["xlsx"])]
    try:
        if records:
            reports.append(WriteFailures(_write_records))
            alongside.append(Alongside("writing the records", reports[-1], comparison, directory / "records"))
        figures: dict[str, list[str]] = {}
        for surface in comparison.surfaces:
            figures[surface] = []
            for name, make in _FIGURES.items():
                file_name = f"{surface}_{name}.png"
                save_figure(make(comparison, surface), figure_dir / file_name)
                figures[surface].append(file_name)
            for method in comparison.methods:
                completed = comparison.result(surface, method).records
                if completed and completed[0].estimates:
                    file_name = f"{surface}_{method}_estimates.png"
                    figure = plots.estimates_figure(completed[0], completed[0].true_params_along)
                    save_figure(figure, figure_dir / file_name)
                    figures[surface].append(file_name)
        write_json(comparison, files["json"])
        write_csv(comparison, files["csv"])
        files["report"] = write_report(comparison, directory, figures)
        for process, report in zip(alongside, reports, strict=False):
            try:
                process.wait()
            except RuntimeError:
                report.raise_reported()  # a file it could not write, in one line; else its traceback
                raise
    finally:
        for process in alongside:  # those not waited for: this failed, or one of them did
            process.cancel()
        for report in reports:
            report.close()
    return files


def _write_records(comparison: Comparison, folder: FilePath) -> None:
    """Every completed run's record in `folder`, as ``<floor>_<method>_seed<N>.jsonl``."""
    for name, record in _named_records(comparison):
        _save(record, folder / f"{name}.jsonl")


def _save(record: RunRecord, file: FilePath) -> None:
    """`record` as `file`, written whole or not at all."""
    with replacing(file) as temporary:
        record.save(temporary)


class RecordsAlongside:
    """The records of a comparison's runs written into `folder` in a process of their own from the
    moment the runs are in (this is `compare`'s ``collected``), while the summary and the other
    outputs are made. A context: leaving it waits for that process (and raises if it failed);
    leaving it by an exception ends it. Each file is named as `write_comparison` names it, from the
    record's own floor, method and seed.
    """

    def __init__(self, folder: FilePath) -> None:
        self._folder = folder
        self._process: Alongside | None = None
        self._report: WriteFailures | None = None

    def __call__(self, outcomes: Sequence[RunRecord | RunFailure]) -> None:
        if self._process is not None:
            raise RuntimeError("RecordsAlongside writes one comparison's records: it was given them already")
        self._folder.mkdir(parents=True, exist_ok=True)
        self._report = WriteFailures(_write_outcomes)
        self._process = Alongside("writing the records", self._report, outcomes, self._folder)

    def wait(self) -> None:
        """Until the records are written (at once if they are, or were never begun); raises if their
        process failed."""
        if self._process is not None:
            try:
                self._process.wait()
            except RuntimeError:
                if self._report is not None:
                    self._report.raise_reported()  # a record it could not write, in one line
                raise

    def __enter__(self) -> RecordsAlongside:
        return self

    def __exit__(self, kind: type[BaseException] | None, *_: object) -> None:
        try:
            if self._process is not None:
                if kind is None:
                    self.wait()
                else:
                    self._process.cancel()
        finally:
            if self._report is not None:
                self._report.close()


def _write_outcomes(outcomes: Sequence[RunRecord | RunFailure], folder: FilePath) -> None:
    """Every completed run of `outcomes` in `folder`, named by its record's floor, method and seed."""
    for record in outcomes:
        if isinstance(record, RunRecord):
            header = record.header
            if header.surface is None or header.seed is None:
                raise ValueError("a comparison's record names its floor and its seed")
            _save(record, folder / f"{_record_name(header.surface, header.method, header.seed)}.jsonl")


def _record_name(surface: str, method: Method, seed: int | None) -> str:
    """A run's file name (without suffix) among a comparison's outputs."""
    return f"{surface}_{method}_seed{seed}"


def _named_records(comparison: Comparison) -> Iterator[tuple[str, RunRecord]]:
    """Every completed run with its file name (without suffix): ``<floor>_<method>_seed<N>``."""
    for (surface, method), result in comparison.results.items():
        for record in result.records:
            yield _record_name(surface, method, record.header.seed), record


def write_mcap_folder(comparison: Comparison, folder: FilePath) -> list[FilePath]:
    """Every completed run of `comparison` as an MCAP file in `folder`, named as its record."""
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for name, record in _named_records(comparison):
        files.append(folder / f"{name}.mcap")
        write_mcap_file(record, files[-1])
    return files


def write_mcap_file(record: RunRecord, file: FilePath) -> None:
    """`record` as the MCAP file `file` (`write_mcap`), written whole or not at all."""
    with replacing(file) as temporary:
        try:
            write_mcap(record, temporary)
        except RuntimeError as error:  # the writer's I/O errors come as its own
            if not str(error).startswith("FoxgloveError"):
                raise
            raise OutputError(f"cannot write {file}: {str(error).removeprefix('FoxgloveError: ')}") from None


def write_run(
    record: RunRecord,
    directory: FilePath,
    true_trajectory: tuple[Sequence[float], Sequence[float]] | None = None,
    save_record: bool = True,
) -> list[str]:
    """One run's files: its record (unless journaled already) and its figures; returns their names."""
    directory.mkdir(parents=True, exist_ok=True)
    names = []
    if save_record:
        _save(record, directory / "record.jsonl")
        names.append("record.jsonl")
    save_figure(plots.trajectory_figure(record, true_trajectory), directory / "trajectory.png")
    names.append("trajectory.png")
    if true_trajectory is not None:
        save_figure(plots.run_errors_figure(record), directory / "errors.png")
        save_figure(plots.estimates_figure(record, record.true_params_along), directory / "estimates.png")
        names += ["errors.png", "estimates.png"]
    return names


def write_run_files(
    record: RunRecord,
    directory: FilePath,
    true_trajectory: tuple[Sequence[float], Sequence[float]] | None = None,
) -> list[str]:
    """A finished run's downloads beside its record: its MCAP file, and, when it reached every
    waypoint, its figures and a workbook as `compare` writes one (else only the trajectory)."""
    write_mcap_file(record, directory / "run.mcap")
    names = ["run.mcap"]
    try:
        comparison = summarise(
            record.header.path,
            1,
            record.header.seed or 0,
            [record.header.surface or "floor"],
            [record.header.method],
            [record],
        )
    except ValueError:  # an incomplete run (stopped): no errors at every waypoint
        save_figure(plots.trajectory_figure(record, true_trajectory), directory / "trajectory.png")
        return [*names, "trajectory.png"]
    write_xlsx(comparison, directory / "run.xlsx")
    return [*names, "run.xlsx", *write_run(record, directory, true_trajectory, save_record=False)]


def umbmark_json(before: UmbmarkRecord, after: UmbmarkRecord, surface: str) -> str:
    """A calibration and its check as one JSON document (docs/calibration.md)."""
    data = {"surface": surface, **before.to_dict(), "after": after.to_dict()}
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


def write_umbmark(
    before: UmbmarkRecord, after: UmbmarkRecord, surface: str, directory: FilePath, copy: FilePath | None
) -> None:
    """umbmark.json (and a copy where asked) and the end-point figure."""
    directory.mkdir(parents=True, exist_ok=True)
    text = umbmark_json(before, after, surface)
    write_text(directory / "umbmark.json", text)
    save_figure(plots.umbmark_figure(before, after), directory / "umbmark.png")
    if copy is not None:
        copy.parent.mkdir(parents=True, exist_ok=True)
        write_text(copy, text)


def _paper_dict(results: Mapping[str, PaperResult], runs: int, seed: int, alpha: float) -> dict[str, Any]:
    return {
        "paper": PAPER_TABLE_II,
        "runs": runs,
        "seed": seed,
        "alpha": None if math.isinf(alpha) else alpha,
        "floors": {
            floor: {
                "desired_j": r.desired_j,
                "without_j": r.without.to_dict(),
                "with_j": r.with_adaptation.to_dict(),
                "true_params": r.true_params.to_dict(),
            }
            for floor, r in results.items()
        },
    }


def write_paper(
    results: Mapping[str, PaperResult], runs: int, seed: int, alpha: float, directory: FilePath
) -> None:
    """paper.json and the paper's figures per floor."""
    directory.mkdir(parents=True, exist_ok=True)
    for floor, r in results.items():
        save_figure(plots.paper_path_figure(r), directory / f"paper-path-{floor}.png")
        save_figure(plots.paper_errors_figure(r), directory / f"paper-errors-{floor}.png")
    text = json.dumps(_paper_dict(results, runs, seed, alpha), indent=2) + "\n"
    write_text(directory / "paper.json", text)
