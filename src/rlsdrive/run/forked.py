"""A task done in a forked child process while this one goes on: the comparison's workbook and records.

A bare fork, not `multiprocessing`: the child reads the parent's objects
without a copy being sent, only writes files, and leaves by ``os._exit``,
running none of the parent's exit handlers. It dies with its parent: on
Linux the kernel kills it when the parent dies (``PR_SET_PDEATHSIG``, a
SIGKILL included; `rlsdrive.run.pool.die_with_parent`) — chosen over a pipe
whose end-of-file the child watches, which would need a thread in a child
forked from a threaded parent, or polling between files, and would not reach
a child blocked in a write. It keeps none of the parent's signal handlers:
SIGTERM (how the parent ends it) kills it quietly, and SIGINT (Ctrl-C, sent
to the whole process group) is the parent's to handle.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import traceback
from collections.abc import Callable
from typing import Any

from rlsdrive.run.pool import die_with_parent

__all__ = ["Alongside"]


class Alongside:
    """``function(*arguments)`` (doing `what`) in a forked child process, while this one goes on (here
    and now, where the platform cannot fork); `wait` raises if it failed, `cancel` ends it.

    The child touches none of its standard streams but to print its traceback. Its cyclic garbage
    collector is off: it lives for one task, and a collection would walk (and so copy) the whole heap
    it shares with the parent.
    """

    def __init__(self, what: str, function: Callable[..., None], *arguments: Any) -> None:
        self._what = what
        self._child: int | None = None
        if not hasattr(os, "fork"):
            function(*arguments)
            return
        parent = os.getpid()
        child = os.fork()
        if child == 0:  # pragma: no cover - the child's coverage is not collected
            gc.disable()
            code = 1
            try:
                _own_signals()
                die_with_parent(parent)
                function(*arguments)
                code = 0
            except BaseException:
                traceback.print_exc()
                sys.stderr.flush()
            finally:
                os._exit(code)
        self._child = child

    def wait(self) -> None:
        """Until the child is done; raises if it failed."""
        if self._child is None:
            return
        _, status = os.waitpid(self._child, 0)
        self._child = None
        code = os.waitstatus_to_exitcode(status)
        if code != 0:
            raise RuntimeError(
                f"{self._what} failed in its own process (exit code {code}; its traceback is above)"
            )

    def cancel(self) -> None:
        """End the child (SIGTERM) and reap it, if it was not waited for."""
        if self._child is not None:
            os.kill(self._child, signal.SIGTERM)
            os.waitpid(self._child, 0)
            self._child = None


def _own_signals() -> None:
    """In the child: every handler the parent's Python set back to the default, SIGINT ignored."""
    for number in signal.valid_signals():
        try:
            if callable(signal.getsignal(number)):
                signal.signal(number, signal.SIG_DFL)
        except (OSError, ValueError):  # one that cannot be caught or set
            continue
    signal.signal(signal.SIGINT, signal.SIG_IGN)
