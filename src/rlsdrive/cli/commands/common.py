"""What the commands share: how failures are reported, the settings and the method read from the
options, the bench file, the progress bar, the Dask executor."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from tqdm import tqdm

from rlsdrive.bench.config import BenchConfig, BenchFileError, load_bench_config
from rlsdrive.bench.runs import BenchHaltedError
from rlsdrive.cli.edge import UsageError
from rlsdrive.cli.options import config_from
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import LinkLostError
from rlsdrive.ports import HaltedError
from rlsdrive.run.executors import DaskExecutor, Executor, ExecutorKind
from rlsdrive.run.methods import Method, MethodError
from rlsdrive.run.runner import SegmentTooLongError, SensorError
from rlsdrive.run.tracking import TrackingTimeoutError
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind

__all__ = [
    "FAILURES",
    "chosen_method",
    "executor_of",
    "existing",
    "experiment_config",
    "failed",
    "load_bench",
    "note",
    "print_lines",
    "progress_bar",
    "ready_engines",
]


_HALTS = (HaltedError, LinkLostError, StaleSensorError, BenchHaltedError)


_FAILURE_WORDS: tuple[tuple[tuple[type[BaseException], ...], str], ...] = (
    (_HALTS, "the robot was halted"),
    ((SensorError,), "the pose sensor failed"),
    ((SegmentTooLongError, TrackingTimeoutError), "the run was abandoned"),
    ((OSError,), "cannot open the robot's devices"),
)
"""How each way a robot, a bench or a run can fail is reported (exit status 1)."""


FAILURES = tuple(kind for kinds, _ in _FAILURE_WORDS for kind in kinds)


def failed(error: BaseException, where: str = "") -> int:
    words = next(w for kinds, w in _FAILURE_WORDS if isinstance(error, kinds))
    print(f"rlsdrive: {words}: {error}{where}", file=sys.stderr)
    return 1


def experiment_config(args: argparse.Namespace, several: bool = False) -> ExperimentConfig:
    """Return the experiment's settings; with several localizations (compare), the first's."""
    if len(args.localization) > 1 and not several:
        where = f"{args.command} --bench" if getattr(args, "bench", None) is not None else args.command
        raise UsageError(f"--localization: {where} takes one, got {len(args.localization)}")
    try:
        return config_from(args)
    except ValueError as error:
        raise UsageError(str(error)) from None


def chosen_method(args: argparse.Namespace) -> Method:
    """Return the run's method: --method, or composed from --controller, --estimator and --start."""
    parts = {name: getattr(args, name) for name in ("controller", "estimator", "start")}
    given = {name: value for name, value in parts.items() if value is not None}
    if args.method is not None and given:
        raise UsageError(f"--method or --{', --'.join(given)}: give the method one way")
    if args.method is not None:
        if len(args.method) > 1:
            raise UsageError("run takes one --method and one --surface")
        return args.method[0]  # type: ignore[no-any-return]
    try:
        return Method(**given) if given else Method.RLS
    except MethodError as error:
        raise UsageError(str(error)) from None


def ready_engines(plants: Iterable[PlantKind]) -> None:
    """Import the optional engines of `plants` now (`PlantKind.prepare`, mujoco's): a missing one is the
    one line of its extra, before any work or any output folder. The compiled plant's loops are left to
    the runs (`run_batch`): compiling them here would keep a usage error waiting 30 s on a fresh cache."""
    for plant in plants:
        if plant is PlantKind.MUJOCO:
            plant.prepare()


def load_bench(file: Path) -> BenchConfig:
    try:
        return load_bench_config(file)
    except BenchFileError as error:
        raise UsageError(str(error)) from None


@contextmanager
def progress_bar(total: int | None, unit: str) -> Iterator[Callable[[], None]]:
    """Show a bar on stderr (tqdm; none where stderr is not a terminal), and yield the call that moves
    it on; a count without an end where `total` is None."""
    with tqdm(total=total, desc=f"{unit}s", unit=unit, file=sys.stderr, disable=None) as bar:

        def advance() -> None:
            bar.update(1)

        yield advance


def note(line: str) -> None:
    """Print `line` on stderr above a progress bar, if one is shown (not through it)."""
    tqdm.write(line, file=sys.stderr)


def print_lines(lines: Sequence[str]) -> None:
    for line in lines:
        print(line)


def existing(folder: Path, names: Iterable[str]) -> list[str]:
    """Those of `names` (files of `folder`) already there: the only ones that can be in the way."""
    try:
        there = set(os.listdir(folder))
    except OSError:
        return []
    return [name for name in names if name in there]


@contextmanager
def executor_of(args: argparse.Namespace) -> Iterator[Executor | None]:
    """Return the runs' executor of `--executor` / `--scheduler`: None for local processes, or a Dask cluster
    reached (or started) now, before any run."""
    if ExecutorKind(args.executor) is ExecutorKind.LOCAL:
        if args.scheduler is not None:
            raise UsageError("--scheduler is for --executor dask")
        yield None
        return
    try:
        import distributed  # noqa: F401  (only to say what is missing)
    except ImportError:
        raise UsageError("--executor dask needs Dask: pip install 'rlsdrive[dask]'") from None
    where = f"--scheduler {args.scheduler}" if args.scheduler else "--executor dask (a local cluster)"
    try:
        executor = DaskExecutor(args.scheduler, args.jobs, timeout=args.dask_timeout)
    except ValueError as error:
        raise UsageError(f"{where}: {error}") from None
    try:
        executor.__enter__()
    except (OSError, TimeoutError, ValueError) as error:
        executor.__exit__(None, None, None)
        raise UsageError(f"{where}: {error}") from None
    try:
        yield executor
    finally:
        executor.__exit__(None, None, None)
