"""Time from a fault to the third stop datagram, over loopback, for each fault.

    .venv/bin/python benchmarks/bench_stop_latency.py [--trials 100]

Faults: the robot stops answering (the drive base's link timeout, 0.3 s), a
sensor freezes (the watchdog, max age 0.3 s), SIGINT (the watchdog's
handler). A fake X80Pro records when each stop (zero velocity) datagram
arrives. Prints, per fault, the median and worst delay from the fault, and
from the moment the fault was detected, to the third stop.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import struct
import threading
import time

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.watchdog import Watchdog
from rlsdrive.hw.x80 import HaltedError, LinkLostError, X80DriveBase, X80Settings

MOVE = DriveCommand(WheelSpeeds(5.0, 5.0), 10.0)


class AgedSensor:
    max_age = 0.3

    def __init__(self) -> None:
        self.frozen_at: float | None = None

    def ages(self) -> tuple[float, float]:
        return (0.0 if self.frozen_at is None else time.monotonic() - self.frozen_at), 0.0


def third_stop(fake: FakeX80, since: float) -> float:
    time.sleep(0.06)
    zeros = [
        t
        for t, f in fake.frames(x80.DID_VELOCITY_ALL)
        if t >= since and struct.unpack_from("<2h", f.data) == (0, 0)
    ]
    return zeros[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    args = parser.parse_args()
    results: dict[str, list[tuple[float, float]]] = {"robot silent": [], "sensor frozen": [], "SIGINT": []}
    with FakeX80() as fake:
        base = X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=0.3))
        base.open()
        sensor = AgedSensor()
        with Watchdog(base, sensor, link_timeout=10.0) as watchdog:
            for _ in range(args.trials):
                for fault in results:
                    fake.silent, sensor.frozen_at = False, None
                    base.rearm()
                    time.sleep(0.06)
                    base.poll()
                    trips = len(watchdog.trips)
                    injected: list[float] = []

                    def inject(fault: str = fault, injected: list[float] = injected) -> None:
                        injected.append(time.monotonic())
                        if fault == "robot silent":
                            fake.silent = True
                        elif fault == "sensor frozen":
                            sensor.frozen_at = injected[0]
                        else:
                            os.kill(os.getpid(), signal.SIGINT)

                    threading.Timer(0.05, inject).start()
                    detected = None
                    try:
                        base.drive(MOVE)
                    except LinkLostError:
                        detected = base.link_lost_at
                    except HaltedError:
                        detected = watchdog.trips[trips][0]
                    assert detected is not None
                    stop = third_stop(fake, injected[0])
                    results[fault].append((stop - injected[0], stop - detected))
        base.close()
    for fault, delays in results.items():
        total = [d for d, _ in delays]
        after = [a for _, a in delays]
        print(
            f"{fault:13s} fault -> 3rd stop: median {statistics.median(total) * 1e3:6.1f} ms, "
            f"worst {max(total) * 1e3:6.1f} ms;  detection -> 3rd stop: median "
            f"{statistics.median(after) * 1e3:5.1f} ms, worst {max(after) * 1e3:5.1f} ms "
            f"({len(delays)} trials)"
        )


if __name__ == "__main__":
    main()
