"""A comparison's run records and MCAP files: one file per completed run, named by floor, method and
seed, written whole or not at all, and `RecordsAlongside`, which writes them in a process of its own."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

from rlsdrive.analysis.summary import Comparison
from rlsdrive.report.files import OutputError, WriteFailures, replacing
from rlsdrive.run.batch import RunFailure
from rlsdrive.run.forked import Alongside
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord

__all__ = [
    "RecordsAlongside",
    "named_records",
    "record_files",
    "record_name",
    "write_mcap_file",
    "write_mcap_folder",
    "write_record",
    "write_records",
]


def record_files(
    surfaces: Iterable[str], methods: Iterable[Method], seed: int, runs: int, suffix: str = ".jsonl"
) -> Iterator[str]:
    """Return the name of every run's file of a comparison (its record, or its MCAP file with `suffix`)."""
    chosen = list(methods)
    for surface in surfaces:
        for method in chosen:
            for k in range(runs):
                yield record_name(surface, method, seed + k) + suffix


def write_records(comparison: Comparison, folder: Path) -> None:
    """Every completed run's record in `folder`, as ``<floor>_<method>_seed<N>.jsonl``."""
    for name, record in named_records(comparison):
        write_record(record, folder / f"{name}.jsonl")


def write_record(record: RunRecord, file: Path) -> None:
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

    def __init__(self, folder: Path) -> None:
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


def _write_outcomes(outcomes: Sequence[RunRecord | RunFailure], folder: Path) -> None:
    """Every completed run of `outcomes` in `folder`, named by its record's floor, method and seed."""
    for record in outcomes:
        if isinstance(record, RunRecord):
            header = record.header
            if header.surface is None or header.seed is None:
                raise ValueError("a comparison's record names its floor and its seed")
            write_record(record, folder / f"{record_name(header.surface, header.method, header.seed)}.jsonl")


def record_name(surface: str, method: Method, seed: int | None) -> str:
    """Return a run's file name (without suffix) among a comparison's outputs."""
    return f"{surface}_{method}_seed{seed}"


def named_records(comparison: Comparison) -> Iterator[tuple[str, RunRecord]]:
    """Every completed run with its file name (without suffix): ``<floor>_<method>_seed<N>``."""
    for (surface, method), result in comparison.results.items():
        for record in result.records:
            yield record_name(surface, method, record.header.seed), record


def write_mcap_folder(comparison: Comparison, folder: Path) -> list[Path]:
    """Every completed run of `comparison` as an MCAP file in `folder`, named as its record."""
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for name, record in named_records(comparison):
        files.append(folder / f"{name}.mcap")
        write_mcap_file(record, files[-1])
    return files


def write_mcap_file(record: RunRecord, file: Path) -> None:
    """`record` as the MCAP file `file` (`write_mcap`), written whole or not at all."""
    from rlsdrive.report.mcap import write_mcap  # foxglove-sdk (the mcap extra): only to write one

    with replacing(file) as temporary:
        try:
            write_mcap(record, temporary)
        except RuntimeError as error:  # the writer's I/O errors come as its own
            if not str(error).startswith("FoxgloveError"):
                raise
            raise OutputError(f"cannot write {file}: {str(error).removeprefix('FoxgloveError: ')}") from None
