"""Where a comparison's time goes: UMBmark calibrations, runs, summary (runs per second).

    .venv/bin/python benchmarks/campaign_phases.py [--runs 100] [--jobs 2] [--before REV] [--write DIR]

Runs `rlsdrive.studies.comparison.compare` (compare's default methods and
floors, `--runs` seeds each) and prints the wall time of each phase and the
runs per second; with `--write DIR` also the outputs `rlsdrive compare`
writes (`write_comparison`: the figures and the rest, while the workbook and
the records are each written alongside in a process of their own), then the
workbook and the records again, each on its own. With `--before REV`
it first does the same with the code of an earlier git revision (checked out
in a temporary worktree, imported from there), so both are measured side by
side on the same machine.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def measure(runs: int, jobs: int, write: Path | None = None) -> dict[str, float]:
    """Wall seconds of each phase of one comparison (and of its outputs, into `write`), and the runs."""
    from rlsdrive.report import export
    from rlsdrive.report.export import records
    from rlsdrive.studies import comparison

    marks: dict[str, float] = {}

    def timed(name: str, function: Any) -> Any:
        def call(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                marks[name] = marks.get(name, 0.0) + time.perf_counter() - start

        return call

    comparison.parallel_map = timed("calibrations", comparison.parallel_map)  # type: ignore[attr-defined]
    comparison.run_batch = timed("runs", comparison.run_batch)  # type: ignore[attr-defined]
    comparison.summarise = timed("summary", comparison.summarise)  # type: ignore[attr-defined]
    start = time.perf_counter()
    result = comparison.compare(runs=runs, jobs=jobs)
    marks["total"] = time.perf_counter() - start
    marks["count"] = float(sum(len(r.records) + len(r.failures) for r in result.results.values()))
    if write is not None:
        start = time.perf_counter()
        export.write_comparison(result, write)
        marks["outputs"] = time.perf_counter() - start
        # each of the two written alongside, again on its own in this process, for its share
        alone = write / "alone"
        (alone / "records").mkdir(parents=True, exist_ok=True)
        timed("workbook", export.write_xlsx)(result, alone / "results.xlsx")
        timed("records", records.write_records)(result, alone / "records")
    return marks


def _print(label: str, marks: dict[str, float]) -> None:
    phases = ", ".join(f"{k} {marks.get(k, 0.0):.2f} s" for k in ("calibrations", "runs", "summary", "total"))
    rate = marks["count"] / marks["runs"]
    print(f"  {label:10s} {phases}; {marks['count']:.0f} runs, {rate:.1f} runs/s")
    if "outputs" in marks:
        print(
            f"  {'':10s} outputs {marks['outputs']:.2f} s, the workbook and the records each alongside in "
            f"a process of its own (on their own: workbook {marks['workbook']:.2f} s, records "
            f"{marks['records']:.2f} s)"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--before", help="an earlier git revision, measured first")
    parser.add_argument("--write", type=Path, help="also time the outputs, written into this folder")
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # the child's output
    args = parser.parse_args()
    if args.runs < 1 or args.jobs < 1:
        parser.error("--runs and --jobs must be >= 1")
    if args.json:
        print(json.dumps(measure(args.runs, args.jobs)))
        return
    print(f"compare's default methods and floors, {args.runs} seeds each, {args.jobs} worker processes")
    if args.before:
        with tempfile.TemporaryDirectory() as scratch:
            tree = Path(scratch) / "before"
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(tree), args.before],
                check=True,
            )
            try:
                env = {**os.environ, "PYTHONPATH": str(tree / "src")}
                out = subprocess.run(
                    [sys.executable, __file__, "--json", "--runs", str(args.runs), "--jobs", str(args.jobs)],
                    env=env,
                    check=True,
                    capture_output=True,
                    text=True,
                ).stdout
            finally:
                subprocess.run(
                    ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=True
                )
        _print(args.before, json.loads(out.strip().splitlines()[-1]))
    if args.write is not None:
        args.write.mkdir(parents=True, exist_ok=True)
    _print("now", measure(args.runs, args.jobs, args.write))


if __name__ == "__main__":
    main()
