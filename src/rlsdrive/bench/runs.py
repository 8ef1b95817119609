"""The comparison, a run and the UMBmark squares, driven through the bench's drivers.

The same runner, navigators and estimators as in simulation; only the
ports differ. Runs are journaled line by line (`run_experiment(journal=)`).
A halt (watchdog, signal) ends the whole session: the robot stays stopped
and latched, and `BenchHaltedError` carries what was done so far.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path

from rlsdrive.analysis.summary import Comparison, summarise
from rlsdrive.bench.session import BenchSession
from rlsdrive.calibration import UmbmarkRecord, UmbmarkSettings
from rlsdrive.datatypes import KinematicParams
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import LinkLostError
from rlsdrive.kinematics import SingularKinematicsError
from rlsdrive.paths import WaypointPath
from rlsdrive.ports import HaltedError
from rlsdrive.run.batch import RunFailure
from rlsdrive.run.build import start_params
from rlsdrive.run.methods import Method
from rlsdrive.run.options import RobotSetup, RunLog
from rlsdrive.run.record import RunListener, RunRecord
from rlsdrive.run.runner import SegmentTooLongError, SensorError, run_experiment
from rlsdrive.settings import ExperimentConfig
from rlsdrive.studies.comparison import needs_calibration
from rlsdrive.studies.umbmark import drive_squares

__all__ = [
    "BENCH_RUNS",
    "FAKE_BENCH_SQUARES",
    "BenchHaltedError",
    "bench_compare",
    "bench_run",
    "bench_umbmark",
]

BENCH_RUNS = 1
"""Runs per method and floor on a bench, by default (each one is driven in real time)."""

FAKE_BENCH_SQUARES = UmbmarkSettings(side=1.0, runs=2)
"""The UMBmark squares on the fake bench, by default: small and few, in real time."""

SessionFactory = Callable[[str], AbstractContextManager[BenchSession]]
"""``factory(surface)`` opens the bench on that floor (the operator lays it; the fake simulates it)."""


class BenchHaltedError(RuntimeError):
    """The bench stopped the robot (watchdog, signal, lost link, stale sensor); nothing more was driven.

    Attributes
    ----------
    records : list of RunRecord
        The runs completed before the halt.
    """

    def __init__(self, reason: str, records: list[RunRecord]) -> None:
        super().__init__(reason)
        self.records = records


_HALTS = (HaltedError, LinkLostError, StaleSensorError)


def bench_run(
    session: BenchSession,
    method: Method | str,
    path: WaypointPath,
    *,
    config: ExperimentConfig | None = None,
    params: KinematicParams | None = None,
    surface: str | None = None,
    seed: int | None = None,
    journal: str | Path | None = None,
    listener: RunListener | None = None,
    log_file: Path | None = None,
) -> RunRecord:
    """One run from the start pose (the robot is put there first); `listener` is told as it goes;
    everything the library logs during it (drivers, watchdog, runner) goes to `log_file` too."""
    with _logged_to(log_file):
        session.to_start(str(method), seed or 0)
        return run_experiment(
            method,
            session.drive,
            session.sensor,
            path,
            config=config,
            params=params,
            robot=RobotSetup(geometry=session.geometry, truth=session.truth),
            log=RunLog(
                surface=surface,
                seed=seed,
                floor_resistance=session.floor_resistance,
                journal=journal,
                listener=listener,
            ),
        )


@contextmanager
def _logged_to(file: Path | None) -> Iterator[None]:
    """Copy the library's log, every level, into `file` while the block runs (nothing without one)."""
    if file is None:
        yield
        return
    logger = logging.getLogger("rlsdrive")
    handler = logging.FileHandler(file, mode="w", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
        handler.close()


def bench_umbmark(session: BenchSession, settings: UmbmarkSettings | None = None) -> UmbmarkRecord:
    """Drive the UMBmark squares on the bench (the robot is put back at the start before each)."""
    return drive_squares(
        session.drive, session.sensor, session.to_start, geometry=session.geometry, settings=settings
    )


def bench_compare(
    open_session: SessionFactory,
    surfaces: Sequence[str],
    methods: Sequence[Method | str],
    runs: int,
    path: WaypointPath,
    *,
    config: ExperimentConfig | None = None,
    umbmark: UmbmarkSettings | None = None,
    journal_dir: Path | None = None,
    progress: Callable[[], None] | None = None,
) -> Comparison:
    """Every method on every floor, `runs` times each, through the bench.

    Run k of each method is labelled seed k (convergence pairs it with open
    loop's run k). With ``umbmark`` among the methods, each floor is first
    calibrated with the squares of `umbmark`. Runs whose estimates diverge are
    kept as failures, as in simulation; a halt raises `BenchHaltedError`.
    """
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    chosen = [Method.parse(m) for m in methods]
    outcomes: list[RunRecord | RunFailure] = []
    calibrations: dict[str, UmbmarkRecord] = {}
    done: list[RunRecord] = []
    try:
        for surface in surfaces:
            with open_session(surface) as session:
                if needs_calibration(chosen):
                    calibrations[surface] = bench_umbmark(session, umbmark)
                    if progress:
                        progress()
                for method in chosen:
                    params = start_params(method.start, calibrations.get(surface))
                    for k in range(runs):
                        journal = None
                        if journal_dir is not None:
                            journal_dir.mkdir(parents=True, exist_ok=True)
                            journal = journal_dir / f"{surface}-{method}-{k:03d}.jsonl"
                        try:
                            record = bench_run(
                                session,
                                method,
                                path,
                                config=config,
                                params=params,
                                surface=surface,
                                seed=k,
                                journal=journal,
                                log_file=None if journal is None else journal.with_suffix(".log"),
                            )
                        except (SegmentTooLongError, SingularKinematicsError, SensorError) as error:
                            outcomes.append(RunFailure(method, k, f"{type(error).__name__}: {error}"))
                        else:
                            outcomes.append(record)
                            done.append(record)
                        if progress:
                            progress()
    except _HALTS as error:
        raise BenchHaltedError(f"{type(error).__name__}: {error}", done) from error
    return summarise(path, runs, 0, surfaces, chosen, outcomes, calibrations)
