"""The edge of the command line: the one-line refusal, and outputs and inputs checked before any work."""

from __future__ import annotations

import argparse
import json
import os
from datetime import datetime
from pathlib import Path as FilePath
from typing import Any

from rlsdrive import checks

__all__ = ["MAX_INPUT_BYTES", "UsageError", "output_file", "output_folder", "read_json", "writable_folder"]


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit status 2."""


MAX_INPUT_BYTES = 1 << 20
"""A calibration (JSON) given to a command is a few kilobytes; larger files are refused unread."""


def output_folder(args: argparse.Namespace) -> FilePath:
    """The output folder, created now, before any work: refused if it cannot be written."""
    return writable_folder(args.out or FilePath("runs") / datetime.now().strftime("%Y%m%d-%H%M%S"), "--out")


def writable_folder(out: FilePath, option: str) -> FilePath:
    """A folder given with `option`, created now, before any work: refused if it cannot be written."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"{option} {out}: cannot create the folder: {error.strerror or error}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise UsageError(f"{option} {out}: the folder is not writable")
    return out


def output_file(file: FilePath | None, option: str) -> FilePath | None:
    """An output file, checked before any work: its folder exists (or is made) and is writable."""
    if file is None:
        return None
    if file.exists() and not file.is_file():
        raise UsageError(f"{option} {file}: exists and is not a regular file")
    folder = file.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"{option} {file}: cannot create its folder: {error.strerror or error}") from None
    if not os.access(folder, os.W_OK | os.X_OK) or (file.exists() and not os.access(file, os.W_OK)):
        raise UsageError(f"{option} {file}: not writable")
    return file


def read_json(file: FilePath, option: str) -> Any:
    """A JSON document from a regular file of at most `MAX_INPUT_BYTES`; any fault is a `UsageError`."""
    try:
        problem = checks.file_problem(file, MAX_INPUT_BYTES) or (None if file.exists() else "no such file")
        if problem:
            raise UsageError(f"{option} {file}: {problem}")
        return json.loads(file.read_text(encoding="utf-8"), parse_int=checks.json_integer)
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise UsageError(f"{option} {file}: not a JSON file: {error}") from None
    except RecursionError:
        raise UsageError(f"{option} {file}: nested too deeply to be a calibration") from None
