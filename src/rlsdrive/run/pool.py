"""Worker processes on this machine: `parallel_map`, deterministically and dying with their parent.

The workers die with their parent: on any exit of `parallel_map` (an error,
Ctrl-C, SIGTERM) the pool is terminated, and on Linux each worker asks the
kernel to kill it if the parent itself is killed (``PR_SET_PDEATHSIG``,
`die_with_parent`), SIGKILL included.

A worker that dies (the out-of-memory killer's SIGKILL, say) is never waited
for: the pool (``concurrent.futures.ProcessPoolExecutor``, which notices a
dead worker, where ``multiprocessing.Pool`` replaces it and waits forever for
its task) breaks, and the tasks not yet finished are done again once, in a
new pool (a `LostWorkerWarning` says so); should that pool lose a worker too,
`LostWorkError` reports how many are missing. A task done again gives the
same result, bit for bit, where it carries its own seed (as every run does).
"""

from __future__ import annotations

import ctypes
import gc
import multiprocessing
import os
import signal
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import TypeVar

__all__ = [
    "LostWorkError",
    "LostWorkerWarning",
    "default_jobs",
    "die_with_parent",
    "gc_paused",
    "parallel_map",
]

T = TypeVar("T")
R = TypeVar("R")


@contextmanager
def gc_paused() -> Iterator[None]:
    """No cyclic garbage collection inside the block (reference counting still frees everything).

    A campaign's parent process receives its results by the million objects (a record holds some
    three hundred values), and every full collection walks all it holds so far: some 12 % of the
    parent's time at 5,400 runs, taken from the workers on a two-core machine. The results hold no
    reference cycles; any made inside the block are collected after it.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def default_jobs() -> int:
    """Worker processes to use by default: the CPUs this process may run on (all, off Linux)."""
    if hasattr(os, "sched_getaffinity"):  # Linux: the affinity a container or taskset gives
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def parallel_map(
    function: Callable[[T], R],
    items: Sequence[T],
    jobs: int | None = None,
    progress: Callable[[], None] | None = None,
) -> list[R]:
    """``[function(item) for item in items]`` in worker processes, in order.

    Parameters
    ----------
    function : callable
        A picklable (module-level) function.
    items : sequence
        Its arguments.
    jobs : int, optional
        Worker processes; 1 runs in this process. Default: `default_jobs()`.
    progress : callable, optional
        Called once per finished item.
    """
    jobs = default_jobs() if jobs is None else jobs
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs!r}")
    with gc_paused():
        return _map(function, items, jobs, progress)


class LostWorkError(RuntimeError):
    """Work lost with what was doing it (worker processes that died twice, a Dask scheduler gone):
    reported in one line, never waited for."""


class LostWorkerWarning(UserWarning):
    """A worker process died in the middle of a batch; its unfinished tasks were done again."""


def _map(
    function: Callable[[T], R], items: Sequence[T], jobs: int, progress: Callable[[], None] | None
) -> list[R]:
    if jobs == 1 or len(items) <= 1:
        results: list[R] = []
        for item in items:
            results.append(function(item))
            if progress:
                progress()
        return results
    # Chunks small enough that no worker waits long for the last one, large enough to cost nothing.
    chunk = max(1, min(_MAX_CHUNK, len(items) // (jobs * 8)))
    starts = range(0, len(items), chunk)
    done: dict[int, list[R]] = {}
    deaths: list[str] = []
    for attempt in range(_ATTEMPTS):
        left = [start for start in starts if start not in done]
        death = _in_pool(function, items, left, chunk, min(jobs, len(left)), done, progress)
        if death is None:
            return [result for start in starts for result in done[start]]
        deaths.append(death)
        missing = len(items) - sum(map(len, done.values()))
        if attempt + 1 < _ATTEMPTS:
            warnings.warn(
                LostWorkerWarning(
                    f"{death}: its unfinished tasks ({missing} of {len(items)}) are done again "
                    "in new worker processes"
                ),
                stacklevel=3,
            )
    raise LostWorkError(
        f"worker processes died twice ({'; then '.join(deaths)}): "
        f"{missing} of {len(items)} tasks were not done"
    )


_MAX_CHUNK = 32
"""Items a worker process is handed at once, at most."""

_ATTEMPTS = 2
"""Pools a batch is given: one that loses a worker is replaced once, for the tasks left."""


def _chunk(function: Callable[[T], R], items: Sequence[T]) -> list[R]:
    """In a worker: `function` over a chunk of items."""
    return [function(item) for item in items]


def _in_pool(
    function: Callable[[T], R],
    items: Sequence[T],
    starts: Sequence[int],
    chunk: int,
    workers: int,
    done: dict[int, list[R]],
    progress: Callable[[], None] | None,
) -> str | None:
    """Return the chunks of `items` beginning at `starts`, in a new pool of `workers` forked processes, each
    into `done` (by its start) as it finishes: None, or how the pool broke (a worker died)."""
    pool = ProcessPoolExecutor(
        workers,
        mp_context=multiprocessing.get_context("fork"),  # the workers share the parent's kernels
        initializer=_worker_setup,
        initargs=(os.getpid(),),
    )
    processes: list[multiprocessing.process.BaseProcess] = []
    ended = False
    try:
        futures: dict[Future[list[R]], int] = {
            pool.submit(_chunk, function, items[start : start + chunk]): start for start in starts
        }
        # Forked all at the first submit (a fork context does not spawn them later), and kept to be
        # ended here: the executor terminates no running worker itself (before Python 3.14).
        processes = list(pool._processes.values())
        for future in as_completed(futures):
            try:
                results = future.result()
            except BrokenProcessPool:
                pool.shutdown(wait=True, cancel_futures=True)  # the others ended and every one reaped
                ended = True
                return _how_it_died(processes)
            done[futures[future]] = results
            if progress:
                for _ in results:
                    progress()
        pool.shutdown(wait=True)
        ended = True
        return None
    finally:
        if not ended:  # an error, Ctrl-C or SIGTERM: the workers are ended now, not after their tasks
            for process in processes:
                process.terminate()
            pool.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.join()


def _how_it_died(processes: Sequence[multiprocessing.process.BaseProcess]) -> str:
    """Return the dead worker, in words (the executor ends the others with SIGTERM once one has died)."""
    codes = [p.exitcode for p in processes if p.exitcode not in (None, 0, -signal.SIGTERM)]
    if not codes:
        return "a worker process died"
    code = codes[0]
    assert code is not None
    if code < 0:
        name = signal.Signals(-code).name
        cause = " (what the out-of-memory killer sends)" if -code == signal.SIGKILL else ""
        return f"a worker process was killed by {name}{cause}"
    return f"a worker process exited with status {code}"


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def die_with_parent(parent: int) -> None:
    """In a child forked by process `parent`: the kernel kills it (SIGKILL) when that parent dies, on
    Linux (``PR_SET_PDEATHSIG``; elsewhere nothing); it ends at once if the parent already has.

    The request is the forking thread's: call it in a child forked by a thread that outlives it.
    """
    if sys.platform == "linux":
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _worker_setup(parent: int) -> None:
    """Worker set-up: signals are the parent's business, the worker ends when the parent does, and
    it collects its garbage (forked from a parent that paused it, `gc_paused`)."""
    gc.enable()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(parent)
