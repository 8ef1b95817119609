"""Time from an injected fault to the third stop datagram, through the fake bench.

    .venv/bin/python benchmarks/bench_stop_latency.py [--trials 100]

The whole bench on loopback (`rlsdrive.bench.session.fake_bench`): the real
X80Pro UDP driver, the real Marvelmind and compass-bridge drivers on
pseudo-terminals, the watchdog armed as `rlsdrive run --bench` arms it
(max age 0.3 s, link timeout 0.3 s). While the robot drives straight, one
fault is injected in the fakes (or the host); the driver's sends and the
fake X80Pro's receptions of zero-velocity datagrams are both stamped. Prints,
per fault, the median, 99th percentile and worst delay from the injection to
the third stop received, and from the fault's detection to the third stop
sent and received. The fake bench shares the driver's process (one GIL, a
200 Hz plant and three device threads), so the received figures include the
fake's own scheduling delays.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import struct
import threading
import time
from collections.abc import Callable

from rlsdrive.bench.session import BenchSession, fake_bench
from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import HaltedError, LinkLostError

MOVE = DriveCommand(WheelSpeeds(2.0, 2.0), 3.0)


class InjectedError(RuntimeError):
    """A host-side exception, raised inside the drive loop."""


def faults(
    session: BenchSession, raise_next: list[bool]
) -> dict[str, tuple[Callable[[], None], Callable[[], None]]]:
    fake = session.fake
    assert fake is not None

    def set_attr(target: object, name: str, value: object) -> Callable[[], None]:
        return lambda: setattr(target, name, value)

    def raise_in_loop() -> None:
        raise_next[0] = True

    return {
        "robot silent": (set_attr(fake.x80, "silent", True), set_attr(fake.x80, "silent", False)),
        "position silent": (
            set_attr(fake, "position_fault", "silent"),
            set_attr(fake, "position_fault", None),
        ),
        "position frozen": (
            set_attr(fake, "position_fault", "frozen"),
            set_attr(fake, "position_fault", None),
        ),
        "compass silent": (set_attr(fake, "compass_fault", "silent"), set_attr(fake, "compass_fault", None)),
        "position jump": (set_attr(fake, "position_fault", "jump"), set_attr(fake, "position_fault", None)),
        "SIGINT": (lambda: os.kill(os.getpid(), signal.SIGINT), lambda: None),
        "exception": (raise_in_loop, lambda: None),
    }


STOP = x80.velocity_all(0, 0)


def third_stop(session: BenchSession, since: float, sent: list[float]) -> tuple[float, float]:
    """(third stop sent by the driver, third stop received by the fake) after `since`."""
    assert session.fake is not None
    time.sleep(0.08)
    zeros = [
        t
        for t, f in session.fake.x80.frames(x80.DID_VELOCITY_ALL)
        if t >= since and struct.unpack_from("<2h", f.data) == (0, 0)
    ]
    return [t for t in sent if t >= since][2], zeros[2]


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    args = parser.parse_args()
    results: dict[str, list[tuple[float, float, float]]] = {}
    with fake_bench("cement", 0) as session:
        raise_next = [False]
        raised_at: list[float] = []
        sleep = session.drive._sleep

        def sleep_or_raise(seconds: float) -> None:
            if raise_next[0]:
                raise_next[0] = False
                raised_at.append(time.monotonic())
                raise InjectedError("injected host exception")
            sleep(seconds)

        session.drive._sleep = sleep_or_raise
        sent: list[float] = []
        send = session.drive._send

        def send_and_stamp(packet: bytes) -> None:
            send(packet)
            if packet == STOP:
                sent.append(time.monotonic())

        session.drive._send = send_and_stamp
        table = faults(session, raise_next)
        for trial in range(args.trials):
            for name, (inject, heal) in table.items():
                session.to_start(name, trial)
                session.rearm()
                trips = len(session.watchdog.trips)
                injected: list[float] = []

                def fire(inject: Callable[[], None] = inject, injected: list[float] = injected) -> None:
                    injected.append(time.monotonic())
                    inject()

                threading.Timer(0.3, fire).start()
                detected = None
                try:
                    session.drive.drive(MOVE)
                except LinkLostError:
                    detected = session.drive.link_lost_at
                except (HaltedError, StaleSensorError):
                    detected = session.watchdog.trips[trips][0]
                except InjectedError:
                    detected = raised_at[-1]
                assert detected is not None, f"{name}: the drive was not stopped"
                if not injected:
                    raise RuntimeError(f"{name}: stopped before the fault: {session.watchdog.trips[trips:]}")
                stop_sent, stop = third_stop(session, injected[0], sent)
                results.setdefault(name, []).append(
                    (stop - injected[0], stop_sent - detected, stop - detected)
                )
                heal()
                time.sleep(0.4)  # the sensors come back before the next trial
            if (trial + 1) % 10 == 0:
                print(f"{trial + 1} trials", flush=True)
    for name, delays in results.items():
        columns = []
        for k, label in (
            (0, "fault -> 3rd stop received"),
            (1, "detection -> sent"),
            (2, "detection -> received"),
        ):
            values = [d[k] * 1e3 for d in delays]
            columns.append(
                f"{label}: median {statistics.median(values):5.1f}, p99 {_percentile(values, 0.99):5.1f}, "
                f"worst {max(values):5.1f} ms"
            )
        print(f"{name:16s} " + ";  ".join(columns) + f" ({len(delays)} trials)")


if __name__ == "__main__":
    main()
