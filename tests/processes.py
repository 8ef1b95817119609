"""Processes in tests: seen through /proc (a process's children, whether one is still alive), and
started as from a terminal (`interruptible`)."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def interruptible() -> Iterator[None]:
    """Start child processes within this as a terminal would: with SIGINT not ignored.

    A suite run as a background job (``cmd &`` in a script) inherits SIGINT
    ignored, its children too, and a Python started so never turns Ctrl-C
    into KeyboardInterrupt: a test that ends a command with SIGINT would wait
    for ever. A handler set here is reset to the default in the child at exec.
    """
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)


def _stat(pid: int | str) -> list[str]:
    """The fields of /proc/<pid>/stat after the command's name (state first, then the parent's pid)."""
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def children(pid: int, zombies: bool = True) -> list[int]:
    """The processes whose parent is `pid` (without the dead-but-unreaped ones unless `zombies`)."""
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = _stat(entry)
            except OSError:
                continue
            if int(fields[1]) == pid and (zombies or fields[0] != "Z"):
                out.append(int(entry))
    return out


def alive(pid: int) -> bool:
    """Whether `pid` runs (a zombie does not)."""
    try:
        return _stat(pid)[0] != "Z"
    except OSError:
        return False
