"""Where a batch of runs is done: local worker processes, or a Dask cluster.

Both map a module-level function over items and return the results in the
items' order, calling `progress` once per finished item. Every run carries
its own seed (`RunSpec.seed`), so the results are the same, bit for bit,
whatever the executor and however many workers: nothing relies on a task's
purity, worker placement or order of completion.

A Dask scheduler is never waited for without bound: its address must be
``tcp://host:port`` (`scheduler_address`); it must answer as a scheduler
within `timeout` seconds (`DASK_TIMEOUT` by default: no connection, a
server that is not a scheduler, silent or talking garbage, are refused),
and have a worker within as long; mid-run, a cluster left without workers
for as long, or a scheduler lost, is a `LostWorkError`.
"""

from __future__ import annotations

import asyncio
import logging
import socket
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from types import TracebackType
from typing import Any, Protocol, TypeVar

from rlsdrive.run.pool import LostWorkError, default_jobs, gc_paused, parallel_map

__all__ = ["DASK_TIMEOUT", "DaskExecutor", "Executor", "ExecutorKind", "LocalExecutor", "scheduler_address"]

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


DASK_TIMEOUT = 30.0
"""Seconds a `DaskExecutor` waits, at most: for its scheduler to answer, for a first worker, and
mid-run with no worker at all."""

_CLIENT_LOG = logging.getLogger("distributed.client")

_POLL = 1.0
"""Seconds between checks of the cluster while no task finishes."""


def scheduler_address(text: str) -> str:
    """Check a Dask scheduler's address, ``tcp://host:port`` (``host:port`` taken as TCP); `ValueError` saying
    what is wrong with any other (TLS needs certificates and UCX its own build: neither is set up)."""
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme != "tcp":
        raise ValueError(
            f"{scheme}:// is not supported, only tcp://host:port (TLS needs certificates, UCX a UCX build)"
        )
    host, colon, port = rest.rpartition(":")
    if not (
        colon and host and port.isascii() and port.isdigit() and len(port) <= 5 and 0 < int(port) < 65536
    ):
        raise ValueError("give the address as tcp://host:port, the port a whole number in [1, 65535]")
    return f"tcp://{rest}"


def _answers_as_scheduler(address: str, timeout: float) -> None:
    """Refuse (`OSError` saying why) an address where no Dask scheduler answers within `timeout` s: a
    closed port, a server silent or talking garbage (whose first bytes, read as a frame's length,
    may ask for an absurd allocation)."""
    from distributed.comm.core import connect

    host, _, port = address.removeprefix("tcp://").rpartition(":")
    try:  # a refused connection at once: distributed's connect would retry it for the whole timeout
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout).close()
    except OSError as error:
        raise OSError(f"cannot reach the Dask scheduler: {error.strerror or error}") from None

    async def identity() -> object:
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    answer: list[object] = []

    def ask() -> None:  # a thread of its own: its event loop is not the caller's, nor Dask's
        try:
            answer.append(
                asyncio.run(asyncio.wait_for(identity(), 2.0 * timeout))
            )  # connect's own, then as long
        except BaseException as error:  # any failure is the address's: said below
            answer.append(error)

    thread = threading.Thread(target=ask, name="dask-probe", daemon=True)
    thread.start()
    thread.join(2.0 * timeout + 5.0)  # the wait above is bounded: this is its margin
    reply = answer[0] if answer else TimeoutError()
    if isinstance(reply, (TimeoutError, asyncio.TimeoutError)):
        raise OSError(f"cannot reach the Dask scheduler: connected, but no answer within {timeout:g} s")
    if isinstance(reply, OSError):  # no connection: refused, unreachable, timed out
        raise OSError(f"cannot reach the Dask scheduler: {reply}")
    if isinstance(reply, BaseException):
        raise OSError(
            f"cannot reach the Dask scheduler: what answers is not one ({type(reply).__name__}: {reply})"
        )
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise OSError("cannot reach the Dask scheduler: what answers is not one")


class DaskExecutor:
    """A Dask cluster: the scheduler at `scheduler` (``tcp://host:8786``), or a `LocalCluster` of
    `workers` single-threaded worker processes started here when no address is given.

    Use it as a context manager (the client, and a local cluster, are closed on exit). A task whose
    worker is lost is run again elsewhere (Dask reschedules it; `retries` more attempts for a task
    that raised), so a lost worker costs only its runs' time. `timeout` bounds every wait (the
    module docstring); a scheduler that cannot be used raises `OSError` on entry, and `ValueError`
    for an address that is not ``tcp://host:port``.
    """

    def __init__(
        self,
        scheduler: str | None = None,
        workers: int | None = None,
        retries: int = 2,
        timeout: float = DASK_TIMEOUT,
    ) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"DaskExecutor.workers must be >= 1, got {workers!r}")
        if not timeout > 0.0:
            raise ValueError(f"DaskExecutor.timeout must be > 0 s, got {timeout!r}")
        self.scheduler = None if scheduler is None else scheduler_address(scheduler)
        self.workers = workers
        self.retries = retries
        self.timeout = timeout
        self.client: Any = None
        self._cluster: Any = None
        self._logger_level = logging.NOTSET

    def __enter__(self) -> DaskExecutor:
        from distributed import Client, LocalCluster  # optional: pip install 'rlsdrive[dask]'

        # A lost scheduler is said in one line (`map`), not also in the client's log.
        self._logger_level = _CLIENT_LOG.level
        _CLIENT_LOG.setLevel(logging.CRITICAL)

        if self.scheduler is None:
            self._cluster = LocalCluster(
                n_workers=self.workers or default_jobs(),
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            self.client = Client(self._cluster)  # a failure here: the caller's __exit__ closes the cluster
        else:
            _answers_as_scheduler(self.scheduler, self.timeout)
            self.client = Client(self.scheduler, timeout=self.timeout)
        try:
            self.client.wait_for_workers(1, timeout=self.timeout)
        except TimeoutError:
            raise OSError(f"the Dask scheduler has no worker (waited {self.timeout:g} s)") from None
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        """Close the client and, if it was started here, the local cluster (also after a failed start)."""
        if self.client is not None:
            self.client.close(timeout=self.timeout)
        if self._cluster is not None:
            self._cluster.close()
        self.client = self._cluster = None
        _CLIENT_LOG.setLevel(self._logger_level)

    def map(
        self, function: Callable[[T], R], items: Sequence[T], progress: Callable[[], None] | None = None
    ) -> list[R]:
        """Map `function` over `items` on the cluster, in order; `LostWorkError` if the scheduler is lost,
        or no worker is left for `timeout` s."""
        if self.client is None:
            raise RuntimeError("a DaskExecutor maps inside its `with` block")
        from distributed import as_completed
        from distributed.client import FutureCancelledError

        # pure=False: every item is its own task, even two equal ones (no reliance on purity).
        futures = self.client.map(function, list(items), pure=False, retries=self.retries)
        where = self.scheduler or "the local cluster"
        finished = as_completed(futures)
        checked = alone = time.monotonic()  # when the cluster was last checked, and last had a worker
        try:
            with gc_paused():
                while not finished.is_empty():
                    batch = finished.next_batch(block=False)
                    for _ in batch:
                        if progress:
                            progress()
                    now = time.monotonic()
                    if batch:
                        checked = alone = now
                        continue
                    time.sleep(_NAP)
                    if now - checked >= _POLL:
                        checked = now
                        if self._has_workers():
                            alone = now
                        elif now - alone > self.timeout:
                            raise LostWorkError(
                                f"no Dask worker left at {where} for {self.timeout:g} s: "
                                f"{finished.count()} of {len(futures)} tasks not done"
                            )
                return list(self.client.gather(futures))
        except FutureCancelledError as error:
            raise LostWorkError(f"lost the Dask scheduler at {where} mid-run ({error.reason})") from None

    def _has_workers(self) -> bool:
        """Whether the scheduler has a worker now (False if it cannot say: it is being reconnected)."""
        try:
            return bool(self.client.scheduler_info(n_workers=1)["workers"])
        except Exception:  # a scheduler that cannot answer has no worker for us
            return False


_NAP = 0.02
"""Seconds slept while no task has finished (a campaign's tasks take longer)."""
