"""A UMBmark calibration's files: umbmark.json and its end-point figure."""

from __future__ import annotations

import json
from pathlib import Path

from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.report import plots
from rlsdrive.report.files import save_figure, write_text

__all__ = ["UMBMARK_FILES", "umbmark_json", "write_umbmark"]


UMBMARK_FILES = ("umbmark.json", "umbmark.png")
"""The files `write_umbmark` writes into its folder."""


def umbmark_json(before: UmbmarkRecord, after: UmbmarkRecord, surface: str) -> str:
    """Return a calibration and its check as one JSON document (docs/calibration.md)."""
    data = {"surface": surface, **before.to_dict(), "after": after.to_dict()}
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


def write_umbmark(
    before: UmbmarkRecord, after: UmbmarkRecord, surface: str, directory: Path, copy: Path | None
) -> None:
    """umbmark.json (and a copy where asked) and the end-point figure."""
    directory.mkdir(parents=True, exist_ok=True)
    text = umbmark_json(before, after, surface)
    write_text(directory / "umbmark.json", text)
    save_figure(plots.umbmark_figure(before, after), directory / "umbmark.png")
    if copy is not None:
        copy.parent.mkdir(parents=True, exist_ok=True)
        write_text(copy, text)
