"""Where a batch of runs is done: local worker processes, or a Dask cluster.

Both map a module-level function over items and return the results in the
items' order, calling `progress` once per finished item. Every run carries
its own seed (`RunSpec.seed`), so the results are the same, bit for bit,
whatever the executor and however many workers: nothing relies on a task's
purity, worker placement or order of completion.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from types import TracebackType
from typing import Any, Protocol, TypeVar

from rlsdrive.run.batch import default_jobs, gc_paused, parallel_map

__all__ = ["DaskExecutor", "Executor", "ExecutorKind", "LocalExecutor"]

T = TypeVar("T")
R = TypeVar("R")


class ExecutorKind(StrEnum):
    """The executors `--executor` chooses from."""

    LOCAL = "local"
    DASK = "dask"


class Executor(Protocol):
    """Maps a function over items, in order, telling `progress` of each finished one."""

    def map(
        self, function: Callable[[T], R], items: Sequence[T], progress: Callable[[], None] | None = None
    ) -> list[R]: ...


@dataclass(frozen=True, slots=True)
class LocalExecutor:
    """Worker processes on this machine (`parallel_map`); `jobs` 1 runs in this process."""

    jobs: int | None = None

    def map(
        self, function: Callable[[T], R], items: Sequence[T], progress: Callable[[], None] | None = None
    ) -> list[R]:
        return parallel_map(function, items, self.jobs, progress)


class DaskExecutor:
    """A Dask cluster: the scheduler at `scheduler` (``tcp://host:8786``), or a `LocalCluster` of
    `workers` single-threaded worker processes started here when no address is given.

    Use it as a context manager (the client, and a local cluster, are closed on exit). A task whose
    worker is lost is run again elsewhere (Dask reschedules it; `retries` more attempts for a task
    that raised), so a lost worker costs only its runs' time.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None, retries: int = 2) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"DaskExecutor.workers must be >= 1, got {workers!r}")
        self.scheduler = scheduler
        self.workers = workers
        self.retries = retries
        self.client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskExecutor:
        from distributed import Client, LocalCluster  # optional: pip install 'rlsdrive[dask]'

        if self.scheduler is None:
            self._cluster = LocalCluster(
                n_workers=self.workers or default_jobs(),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            self.client = Client(self._cluster)  # a failure here: the caller's __exit__ closes the cluster
        else:
            self.client = Client(self.scheduler, timeout=5)
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        """Close the client and, if it was started here, the local cluster (also after a failed start)."""
        if self.client is not None:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()
        self.client = self._cluster = None

    def map(
        self, function: Callable[[T], R], items: Sequence[T], progress: Callable[[], None] | None = None
    ) -> list[R]:
        if self.client is None:
            raise RuntimeError("a DaskExecutor maps inside its `with` block")
        from distributed import as_completed

        # pure=False: every item is its own task, even two equal ones (no reliance on purity).
        futures = self.client.map(function, list(items), pure=False, retries=self.retries)
        with gc_paused():
            for _ in as_completed(futures):
                if progress:
                    progress()
            return list(self.client.gather(futures))
