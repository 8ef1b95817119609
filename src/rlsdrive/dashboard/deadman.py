"""The dead-man timer: a thread of its own that halts the robot when its page falls silent.

The page's heartbeats reach the server on the event loop, which a busy
machine (or the run's Python, holding the GIL) can delay; the judgement must
not wait for it. `DeadMan` keeps one deadline, pushed forward by each beat,
and a thread that sleeps until that deadline itself — not a poll, and not a
task on the loop — and, if no beat has moved it meanwhile, calls `expire`
once. A beat that arrives late is a beat missed: the halt errs on the safe
side. The thread asks for real-time priority (`rlsdrive.realtime`), so that
busy processes do not delay its waking.

With ``window`` = W, a beat at time b and none after it, the thread wakes at
b + W (the OS's wake-up latency later) and halts: docs/dashboard.md,
"Safety", gives the figures measured with busy processes beside it
(`benchmarks/under_load.py`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable

from rlsdrive.realtime import raise_priority

__all__ = ["DeadMan"]


class DeadMan:
    """Calls `expire(reason)` once, from its own thread, when `window` s pass without a `beat`.

    Parameters
    ----------
    window : float
        The longest silence allowed, in s (finite, > 0).
    expire : callable
        Called with the reason, at most once per `arm`.
    clock : callable
        Monotonic time, in s.
    wait : callable
        ``wait(condition, timeout)``: how the thread waits for a beat or the deadline
        (`threading.Condition.wait`; tests pass their own with their clock).
    """

    def __init__(
        self,
        window: float,
        expire: Callable[[str], None],
        clock: Callable[[], float] = time.monotonic,
        wait: Callable[[threading.Condition, float], object] = threading.Condition.wait,
    ) -> None:
        if not (math.isfinite(window) and window > 0.0):
            raise ValueError(f"window must be a finite number of s > 0, got {window!r}")
        self.window = window
        self._expire = expire
        self._clock = clock
        self._wait = wait
        self._condition = threading.Condition()
        self._deadline = math.inf
        self._generation = 0  # each `arm` starts a new one; a thread serves only its own
        self.realtime = False
        """Whether the OS gave the watching thread real-time priority (`rlsdrive.realtime`)."""
        self.expired_at: float | None = None
        """When (on `clock`) the silence was judged too long, for the last arming; None if it was not."""

    @property
    def armed(self) -> bool:
        with self._condition:
            return math.isfinite(self._deadline)

    def arm(self) -> None:
        """Start watching: the first beat is due within `window` s from now."""
        with self._condition:
            self._generation += 1
            self._deadline = self._clock() + self.window
            self.expired_at = None
            generation = self._generation
        threading.Thread(
            target=self._watch, args=(generation,), name="dashboard-deadman", daemon=True
        ).start()

    def beat(self) -> None:
        """Note that the page is alive: move the deadline to `window` s from now (no-op when disarmed)."""
        with self._condition:
            if math.isfinite(self._deadline):
                self._deadline = self._clock() + self.window

    def disarm(self) -> None:
        """Stop watching (the run ended); the thread ends without calling `expire`."""
        with self._condition:
            self._deadline = math.inf
            self._generation += 1
            self._condition.notify_all()

    def _watch(self, generation: int) -> None:
        self.realtime = raise_priority()
        with self._condition:
            while generation == self._generation:
                remaining = self._deadline - self._clock()
                if remaining <= 0.0:
                    self.expired_at = self._clock()
                    self._deadline = math.inf
                    break
                self._wait(self._condition, remaining)
            else:
                return
        self._expire(f"no heartbeat from the operator's page for {self.window:g} s")
