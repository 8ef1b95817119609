"""Results written to disk, one module per study: `comparison` (results.json, results.csv, report.md,
figures), `workbook` (results.xlsx), `records` (the run records and MCAP files), `run` (one run's
files), `umbmark` and `paper`; every public name is re-exported here."""

from rlsdrive.report.export.comparison import (
    COMPARISON_FILES,
    comparison_figures,
    write_comparison,
    write_csv,
    write_json,
    write_localization,
    write_report,
)
from rlsdrive.report.export.paper import paper_files, write_paper
from rlsdrive.report.export.records import RecordsAlongside, record_files, write_mcap_file, write_mcap_folder
from rlsdrive.report.export.run import RUN_FILES, write_run, write_run_files
from rlsdrive.report.export.umbmark import UMBMARK_FILES, umbmark_json, write_umbmark
from rlsdrive.report.export.workbook import EXCEL_ROWS, write_xlsx

__all__ = [
    "COMPARISON_FILES",
    "EXCEL_ROWS",
    "RUN_FILES",
    "UMBMARK_FILES",
    "RecordsAlongside",
    "comparison_figures",
    "paper_files",
    "record_files",
    "umbmark_json",
    "write_comparison",
    "write_csv",
    "write_json",
    "write_localization",
    "write_mcap_file",
    "write_mcap_folder",
    "write_paper",
    "write_report",
    "write_run",
    "write_run_files",
    "write_umbmark",
    "write_xlsx",
]
