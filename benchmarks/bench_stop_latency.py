"""Time from a robot that stops answering to the third stop datagram, over loopback.

    .venv/bin/python benchmarks/bench_stop_latency.py [--trials 100] [--link-timeout 0.3]

A fake X80Pro goes silent while the UDP drive base is driving; the fake
records when each stop (zero velocity) datagram arrives. Prints the median
and worst delay from the fault to the third stop.
"""

from __future__ import annotations

import argparse
import statistics
import struct
import time

from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.fake_x80 import FakeX80
from rlsdrive.hw.x80 import LinkLostError, X80DriveBase, X80Settings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--link-timeout", type=float, default=0.3)
    args = parser.parse_args()
    delays = []
    with FakeX80() as fake:
        base = X80DriveBase(X80Settings(host="127.0.0.1", port=fake.port, link_timeout=args.link_timeout))
        base.open()
        for _ in range(args.trials):
            fake.silent = False
            time.sleep(0.08)
            base.poll()
            fault = None
            try:
                start = time.monotonic()
                while time.monotonic() - start < 0.1:
                    base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 0.02))
                fake.silent = True
                fault = time.monotonic()
                base.drive(DriveCommand(WheelSpeeds(5.0, 5.0), 10.0))
            except LinkLostError:
                time.sleep(0.05)
            assert fault is not None
            stops = [
                t
                for t, f in fake.frames(x80.DID_VELOCITY_ALL)
                if t >= fault and struct.unpack_from("<2h", f.data, 0) == (0, 0)
            ]
            delays.append(stops[2] - fault)
        base.close()
    print(
        f"fault -> third stop over {args.trials} trials (link timeout {args.link_timeout} s): "
        f"median {statistics.median(delays) * 1e3:.1f} ms, worst {max(delays) * 1e3:.1f} ms"
    )


if __name__ == "__main__":
    main()
