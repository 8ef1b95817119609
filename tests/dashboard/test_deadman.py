"""The dead-man timer, on a clock the test moves: it expires once, a window after the last beat."""

from __future__ import annotations

import threading
import time

import pytest

from rlsdrive.dashboard.deadman import DeadMan


class ManualClock:
    """Time that moves only when the test says; the timer's waits return at once and are counted."""

    def __init__(self) -> None:
        self.now = 100.0
        self.waits: list[float] = []
        self.moved = threading.Event()

    def __call__(self) -> float:
        return self.now

    def wait(self, condition: threading.Condition, timeout: float) -> None:
        self.waits.append(timeout)
        condition.release()
        try:
            self.moved.wait(5.0)  # until the test moves the clock (or ends the wait)
            self.moved.clear()
        finally:
            condition.acquire()

    def advance(self, seconds: float) -> None:
        self.now += seconds
        self.moved.set()


def _timer(clock: ManualClock, window: float = 1.0) -> tuple[DeadMan, list[str], threading.Event]:
    reasons: list[str] = []
    fired = threading.Event()

    def expire(reason: str) -> None:
        reasons.append(reason)
        fired.set()

    return DeadMan(window, expire, clock, clock.wait), reasons, fired


def _settle(clock: ManualClock, waits: int) -> None:
    """Until the timer's thread has waited `waits` times in all (it has looked at the clock)."""
    for _ in range(5000):
        if len(clock.waits) >= waits:
            return
        threading.Event().wait(0.001)
    raise AssertionError("the timer's thread did not wait")


def test_beats_keep_it_and_silence_expires_it_once() -> None:
    clock = ManualClock()
    deadman, reasons, fired = _timer(clock)
    deadman.arm()
    _settle(clock, 1)
    assert clock.waits == [1.0]  # it sleeps to the deadline, it does not poll
    for k in range(5):  # beats every 0.9 s: never a window of silence
        clock.now += 0.9
        deadman.beat()
        clock.advance(0.0)
        _settle(clock, 2 + k)
        assert not reasons
    clock.advance(0.99)  # 0.99 s after the last beat: still within the window
    _settle(clock, 7)
    assert not reasons
    clock.advance(0.02)  # 1.01 s
    assert fired.wait(5.0)
    assert reasons == ["no heartbeat from the operator's page for 1 s"]
    assert deadman.expired_at == pytest.approx(100.0 + 5 * 0.9 + 1.01)
    assert not deadman.armed
    deadman.beat()  # a late beat revives nothing
    assert reasons == [reasons[0]] and not deadman.armed


def test_a_disarmed_timer_never_expires() -> None:
    clock = ManualClock()
    deadman, reasons, _ = _timer(clock)
    deadman.arm()
    _settle(clock, 1)
    deadman.disarm()
    clock.advance(10.0)
    threading.Event().wait(0.05)
    assert not reasons and deadman.expired_at is None


def test_a_new_arming_starts_a_new_window() -> None:
    clock = ManualClock()
    deadman, reasons, fired = _timer(clock, window=2.0)
    deadman.arm()
    _settle(clock, 1)
    deadman.disarm()
    clock.now += 5.0
    deadman.arm()  # the old thread ends; the new deadline is 2 s from now
    clock.advance(1.5)
    threading.Event().wait(0.05)
    assert not reasons
    clock.advance(0.6)
    assert fired.wait(5.0) and len(reasons) == 1


@pytest.mark.parametrize("window", [0.0, -1.0, float("nan"), float("inf")])
def test_a_window_that_is_no_duration_is_refused(window: float) -> None:
    with pytest.raises(ValueError, match="window must be a finite number of s > 0"):
        DeadMan(window, lambda reason: None)


def test_on_the_real_clock_it_expires_after_the_window() -> None:
    """The real thread and clock: expiry no earlier than the window (how much later is a benchmark's)."""
    fired = threading.Event()
    deadman = DeadMan(0.2, lambda reason: fired.set())
    before = time.monotonic()
    deadman.arm()
    assert fired.wait(30.0)
    assert deadman.expired_at is not None and deadman.expired_at - before >= 0.2
