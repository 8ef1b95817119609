"""One run's files: its record, figures, MCAP file and workbook (`rlsdrive run`, the dashboard's
downloads)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rlsdrive.analysis.summary import summarise
from rlsdrive.report import plots
from rlsdrive.report.export.records import write_mcap_file, write_record
from rlsdrive.report.export.workbook import write_xlsx
from rlsdrive.report.files import save_figure
from rlsdrive.run.record import RunRecord

__all__ = ["RUN_FILES", "write_run", "write_run_files"]


RUN_FILES = ("record.jsonl", "trajectory.png", "errors.png", "estimates.png")
"""The files of one run's folder (`write_run`; the record a journal or saved)."""


def write_run(
    record: RunRecord,
    directory: Path,
    true_trajectory: tuple[Sequence[float], Sequence[float]] | None = None,
    save_record: bool = True,
) -> list[str]:
    """One run's files: its record (unless journaled already) and its figures; returns their names."""
    directory.mkdir(parents=True, exist_ok=True)
    names = []
    if save_record:
        write_record(record, directory / "record.jsonl")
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
    directory: Path,
    true_trajectory: tuple[Sequence[float], Sequence[float]] | None = None,
) -> list[str]:
    """Write a finished run's downloads beside its record: its MCAP file, and, when it reached every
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
