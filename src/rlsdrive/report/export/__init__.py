"""Results written to disk, one module per study: `comparison` (results.json, results.csv, report.md,
figures), `workbook` (results.xlsx), `records` (the run records and MCAP files), `run` (one run's
files), `umbmark` and `paper`; every public name is re-exported here."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.report.export.comparison import COMPARISON_FILES as COMPARISON_FILES
    from rlsdrive.report.export.comparison import comparison_figures as comparison_figures
    from rlsdrive.report.export.comparison import write_comparison as write_comparison
    from rlsdrive.report.export.comparison import write_csv as write_csv
    from rlsdrive.report.export.comparison import write_json as write_json
    from rlsdrive.report.export.comparison import write_localization as write_localization
    from rlsdrive.report.export.comparison import write_report as write_report
    from rlsdrive.report.export.paper import paper_files as paper_files
    from rlsdrive.report.export.paper import write_paper as write_paper
    from rlsdrive.report.export.records import RecordsAlongside as RecordsAlongside
    from rlsdrive.report.export.records import record_files as record_files
    from rlsdrive.report.export.records import write_mcap_file as write_mcap_file
    from rlsdrive.report.export.records import write_mcap_folder as write_mcap_folder
    from rlsdrive.report.export.run import RUN_FILES as RUN_FILES
    from rlsdrive.report.export.run import write_run as write_run
    from rlsdrive.report.export.run import write_run_files as write_run_files
    from rlsdrive.report.export.umbmark import UMBMARK_FILES as UMBMARK_FILES
    from rlsdrive.report.export.umbmark import umbmark_json as umbmark_json
    from rlsdrive.report.export.umbmark import write_umbmark as write_umbmark
    from rlsdrive.report.export.workbook import EXCEL_ROWS as EXCEL_ROWS
    from rlsdrive.report.export.workbook import write_xlsx as write_xlsx

__all__, __getattr__, __dir__ = exports(__name__, __file__)
