"""Waiting for events in tests: a condition polled until it holds, never a bare sleep.

A test that sleeps "long enough" for something to happen fails on a loaded
machine; one that waits for the thing itself (a frame received, a file
written, a process gone) with a generous limit fails only when it never
happens. The limit is a hang guard, not a bound the code must meet.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.x80 import X80DriveBase

PATIENCE = 30.0
"""s to wait for an event before the test fails: long past any honest delay on a loaded machine."""


def wait_for(condition: Callable[[], object], what: str, timeout: float = PATIENCE) -> None:
    """Return once `condition()` is true; fail naming `what` after `timeout` s without it."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout:g} s waiting for {what}"
        time.sleep(0.01)


MARKER = x80.sensor_usage(x80.LEFT, 2)
"""A frame the drive base sends only at `open`: sent again, it marks the end of what came before."""


def flush(base: X80DriveBase, fake: FakeX80) -> None:
    """Return once `fake` has taken in every datagram `base` sent before this call.

    One socket to one socket on loopback keeps its order: a marker frame sent
    now arrives after all of them.
    """
    seen = len(fake.frames(x80.DID_PARAMETER))
    base._send(MARKER)
    wait_for(lambda: len(fake.frames(x80.DID_PARAMETER)) > seen, "the marker frame at the fake X80Pro")
