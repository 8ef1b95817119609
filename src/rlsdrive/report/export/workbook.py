"""The comparison's workbook (results.xlsx): its summary, one row per run and one per waypoint."""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from rustpy_xlsxwriter import write_worksheets

from rlsdrive.analysis.metrics import RUN_METRICS
from rlsdrive.analysis.summary import METRICS, Comparison
from rlsdrive.paths import reference_poses
from rlsdrive.report.files import replacing

__all__ = ["EXCEL_ROWS", "summary_rows", "write_xlsx"]


def summary_rows(comparison: Comparison) -> tuple[list[str], list[list[object]]]:
    """Return the summary's header and rows: one per (surface, method, measured/true), every metric's mean and
    95 % CI."""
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


def write_xlsx(comparison: Comparison, file: Path) -> None:
    """Write an Excel workbook: summary, one row per run, one row per waypoint of every run.

    Written by rust_xlsxwriter (through `rustpy_xlsxwriter`), row by row as the rows are made, in
    its constant-memory mode: five times as fast as XlsxWriter on a large comparison's waypoints
    (`benchmarks/campaign_phases.py --write`), and every float written in its shortest form that
    reads back to the same number. A table longer than a sheet (`EXCEL_ROWS`: the waypoints of some
    3,800 runs per cell of the default comparison) goes on in further sheets, ``waypoints 2`` and
    on, each with the header. A value that is missing or not a finite number is an empty cell.
    """
    header, rows = summary_rows(comparison)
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
