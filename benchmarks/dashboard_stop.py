"""Time from a click on the dashboard's Stop to the drive base's stop, in a real browser.

    .venv/bin/python benchmarks/dashboard_stop.py [--clicks 50] [--only simulator|fake-bench]
        [--screenshot docs/images/dashboard.png]

The dashboard is served in this process (as `rlsdrive dashboard` serves it)
and driven by Debian's Chromium through Playwright. Each click: Start a run
(thesis path, `rls`), wait a random 0.5 to 3 s into it, stamp the clock
(time.monotonic) and click Stop, wait for the run's end, re-arm. The stop is

simulator
    the moment the simulated robot commands its wheels to zero (the slice
    after the latch; real-time pace, so wall and simulated time agree);
fake-bench
    the first zero-velocity datagram the fake X80Pro receives after the
    click, through the real UDP driver (and the watchdog's trip, for the
    server's share).

Prints the median, 90th percentile and worst of each, and the page's size
(its static files, as served). With ``--screenshot``, also writes a
screenshot of a finished run (20x real time) there.
"""

from __future__ import annotations

import argparse
import random
import statistics
import struct
import sys
import time
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from tempfile import TemporaryDirectory

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' browser helpers

from playwright.sync_api import Browser, Page
from tests.dashboard.browser import choose, chromium, open_page, served, simulator

from rlsdrive.bench.session import fake_bench
from rlsdrive.dashboard.targets import BenchTarget, Target
from rlsdrive.hw import x80_protocol
from rlsdrive.settings import ExperimentConfig


def _wait_end(page: Page, run: int) -> None:
    page.wait_for_function(
        f"document.getElementById('message').textContent.startsWith('run {run} ended')", timeout=120_000
    )


def _clicks(
    browser: Browser, target: Target, floor: str, clicks: int, stopped: Callable[[float], float | None]
) -> list[float]:
    """Latencies (s) of `clicks` Stops; `stopped(click)` is when the stop happened after `click`."""
    rng = random.Random(0)
    delays = []
    with TemporaryDirectory() as out, served(target, Path(out)) as server:
        page = open_page(browser, server)
        for k in range(clicks):
            choose(page, "rls", floor, seed=k)
            page.click("#start")
            started = f"run of rls on {floor}, seed {k}"
            page.wait_for_function(f"document.getElementById('message').textContent.startsWith('{started}')")
            time.sleep(rng.uniform(0.5, 3.0))
            click = time.monotonic()
            page.click("#stop")
            _wait_end(page, k + 1)
            stop = stopped(click)
            if stop is None:
                raise RuntimeError(f"click {k}: the robot did not stop")
            delays.append(stop - click)
            page.click("#rearm")
            page.wait_for_function("document.getElementById('status').textContent === 'ready'")
            print(f"  click {k + 1}/{clicks}: {1e3 * delays[-1]:.1f} ms", file=sys.stderr)
    return delays


def _summary(name: str, delays: list[float]) -> str:
    ms = sorted(1e3 * d for d in delays)
    if not ms:
        return f"{name:34s} n=  0  (no clicks)"
    p90 = ms[min(len(ms) - 1, int(0.9 * len(ms)))]
    return (
        f"{name:34s} n={len(ms):3d}  median {statistics.median(ms):6.1f} ms  "
        f"p90 {p90:6.1f} ms  worst {ms[-1]:6.1f} ms  best {ms[0]:6.1f} ms"
    )


def _simulator(browser: Browser, clicks: int) -> list[str]:
    target = simulator(speed=1.0)

    def stopped(click: float) -> float | None:
        return target.stopped_at()

    return [
        _summary("simulator: click -> wheels zeroed", _clicks(browser, target, "carpet", clicks, stopped))
    ]


def _fake_bench(browser: Browser, clicks: int) -> list[str]:
    with fake_bench("cement", 0, signals=False) as session:
        target = BenchTarget(session, "cement", ExperimentConfig(), "fake bench")
        fake = session.fake
        assert fake is not None
        trips: list[float] = []

        def stopped(click: float) -> float | None:
            trips.append(session.watchdog.trips[-1][0] - click)
            zeros = [
                t
                for t, frame in fake.x80.frames(x80_protocol.DID_VELOCITY_ALL)
                if t >= click and struct.unpack_from("<2h", frame.data, 0) == (0, 0)
            ]
            return zeros[0] if zeros else None

        received = _clicks(browser, target, "cement", clicks, stopped)
    return [
        _summary("fake bench: click -> watchdog trip", trips),
        _summary("fake bench: click -> stop received", received),
    ]


def _screenshot(browser: Browser, file: Path) -> None:
    with TemporaryDirectory() as out, served(simulator(speed=20.0), Path(out)) as server:
        page = open_page(browser, server)
        choose(page, "rls-robust", "mixed", seed=4)
        page.click("#start")
        _wait_end(page, 1)
        file.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(file), full_page=True)
    print(f"wrote {file}")


SECTIONS = {"simulator": _simulator, "fake-bench": _fake_bench}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--clicks", type=int, default=50)
    parser.add_argument("--only", choices=list(SECTIONS), action="append")
    parser.add_argument("--screenshot", type=Path, default=None)
    args = parser.parse_args()
    static = resources.files("rlsdrive.dashboard") / "static"
    sizes = {f.name: len(f.read_bytes()) for f in static.iterdir() if f.is_file()}
    files = ", ".join(f"{name} {size}" for name, size in sizes.items())
    print(f"page: {sum(sizes.values())} bytes in {len(sizes)} files ({files})")
    with chromium() as browser:
        if args.screenshot:
            _screenshot(browser, args.screenshot)
        lines = []
        for name in args.only or list(SECTIONS):
            lines += SECTIONS[name](browser, args.clicks)
    command = f"python benchmarks/dashboard_stop.py --clicks {args.clicks}"
    print(f"Stop latency, {args.clicks} clicks each (`{command}`):")
    for line in lines:
        print(line)


if __name__ == "__main__":
    main()
