"""A sweep's outputs: its tidy table (CSV, Parquet) and heat maps of a metric over two knobs."""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from rlsdrive.report.files import replacing, save_figure
from rlsdrive.studies.sweep import KNOBS, Knob, Sweep

__all__ = ["heatmap", "write_table"]


def write_table(sweep: Sweep) -> list[Path]:
    """``sweep.csv`` and, where pyarrow is installed, ``sweep.parquet``: one row per run, the knobs first.

    Returns the files written (pyarrow is optional: ``pip install 'rlsdrive[parquet]'``).
    """
    rows = list(sweep.table())
    names = list(rows[0]) if rows else []
    written = [sweep.out / "sweep.csv"]
    with replacing(written[0]) as temporary, temporary.open("w", newline="", encoding="utf-8") as stream:
        writer = csv.DictWriter(stream, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
    try:
        import pyarrow as pa  # optional: only this writer needs it
        import pyarrow.parquet as pq
    except ImportError:
        return written
    table = pa.Table.from_pylist(rows)
    with replacing(sweep.out / "sweep.parquet") as temporary:
        pq.write_table(table, temporary)
    written.append(sweep.out / "sweep.parquet")
    return written


def heatmap(sweep: Sweep, metric: str, knobs: Sequence[Knob], file: Path) -> Path:
    """Draw the mean of `metric` (a column of the table, e.g. ``true_mean_position_error_m``) over the
    completed runs of each pair of values of two knobs, averaged over every other knob; written to `file`."""
    x_knob, y_knob = knobs
    x_values, y_values = sweep.grid[x_knob], sweep.grid[y_knob]
    sums: dict[tuple[str, str], list[float]] = defaultdict(list)
    for row in sweep.table():
        value = row.get(metric)
        if row["completed"] and isinstance(value, float):
            sums[(_key(x_knob, row[str(x_knob)]), _key(y_knob, row[str(y_knob)]))].append(value)
    cells = [
        [
            (sum(v) / len(v)) if (v := sums.get((_key(x_knob, x), _key(y_knob, y)))) else math.nan
            for x in x_values
        ]
        for y in y_values
    ]
    figure = Figure(figsize=(1.2 * len(x_values) + 3.0, 0.8 * len(y_values) + 2.2))
    axes = figure.add_subplot(1, 1, 1)
    image = axes.imshow(cells, origin="lower", aspect="auto", cmap="viridis")
    axes.set_xticks(range(len(x_values)), list(x_values))
    axes.set_yticks(range(len(y_values)), list(y_values))
    axes.set_xlabel(str(x_knob))
    axes.set_ylabel(str(y_knob))
    for j, line in enumerate(cells):
        for i, value in enumerate(line):
            if not math.isnan(value):
                axes.text(i, j, f"{value:.3g}", ha="center", va="center", color="white", fontsize=8)
    others = [str(k) for k in sweep.grid if k not in (x_knob, y_knob)]
    averaged = f"; averaged over {', '.join(others)}" if others else ""
    axes.set_title(f"{metric}, mean over {sweep.runs} seeds{averaged}", fontsize=9)
    figure.colorbar(image, ax=axes)
    figure.tight_layout()
    save_figure(figure, file)
    return file


def _key(knob: Knob, value: object) -> str:
    """Return a knob's value as a key, the same from the grid (text) or the table (floats if numeric)."""
    return f"{float(value):.12g}" if KNOBS[knob].numeric else str(value)  # type: ignore[arg-type]
