"""The safety timings, quiet and with busy processes beside them, side by side in one call.

    .venv/bin/python benchmarks/under_load.py [--hogs 2] [--trials 50] [--stream-seconds 20]

Each measure runs twice: on a quiet machine, then with `--hogs` CPU-bound
processes (``while True: pass``) that this script starts and ends itself, by
their process ids. The dashboard is served in this process (as `rlsdrive
dashboard` serves it) on the simulated robot at real time; its page is a
WebSocket client in a thread of this process, so every time is on one clock
(time.monotonic).

dead-man
    the page starts a run, beats every 0.2 s for 0.3 to 0.6 s, then falls
    silent; from its last beat (stamped before it is sent) to the simulated
    drive base's stop (`SimulatorTarget.stopped_at`: the slice that zeroes
    the wheels), and to the dead-man's judgement (`DeadMan.expired_at`).
    Goal: the stop within the window + 0.1 s in every trial.
close
    the page that started the run closes its WebSocket cleanly; from the
    close to the stop.
Stop
    the page sends ``{"type": "stop"}`` 0.3 to 0.6 s into a run; from the
    send to the stop (a browser's click adds its own dispatch:
    benchmarks/dashboard_stop.py).
re-send
    the fake bench's X80Pro driver streams one wheel speed (`set_wheels`) for
    `--stream-seconds`, while simulated runs go in another thread of this
    process (their Python contends for the GIL): paced to the wall clock as
    the dashboard's, then flat out (the harder case); the period between two
    velocity datagrams received by the fake X80Pro. Goal: p99 <= 60 ms at 20 Hz.
watchdog
    the fake bench's watchdog (max age and link timeout 0.3 s) while the
    robot drives: the positioning system falls silent, or the robot stops
    answering; from the injection to the trip.

Prints median, 99th percentile and worst of each, in ms, and whether each goal
was met.
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import random
import statistics
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

from websockets.sync.client import ClientConnection, connect

from rlsdrive.bench.session import fake_bench
from rlsdrive.dashboard.app import Dashboard, Server
from rlsdrive.dashboard.operator import HEARTBEAT_TIMEOUT
from rlsdrive.dashboard.targets import RunRequest, SimulatorTarget
from rlsdrive.datatypes import DriveCommand, WheelSpeeds
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import HaltedError, LinkLostError
from rlsdrive.paths import builtin_paths
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.sensor_models import SENSOR_MODELS
from rlsdrive.studies.single_run import simulated_run

TOKEN = "under-load"
START = {"type": "start", "method": "rls", "floor": "carpet", "path": "thesis"}


@contextmanager
def hogs(count: int) -> Iterator[list[int]]:
    """`count` busy processes, ended (by their ids) whatever happens."""
    processes = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(count)]
    try:
        yield [p.pid for p in processes]
    finally:
        for process in processes:
            process.kill()
            process.wait()


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def _wait(condition: Callable[[], object], timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise RuntimeError("timed out")
        time.sleep(0.002)


class _Page:
    """A page on the dashboard's WebSocket: it reads every event in a thread of its own."""

    def __init__(self, server: Server) -> None:
        base = f"127.0.0.1:{server.port}"
        self.socket: ClientConnection = connect(
            f"ws://{base}/ws",
            additional_headers={"Origin": f"http://{base}", "Cookie": f"rlsdrive_token={TOKEN}"},
        )
        self.events: list[dict[str, Any]] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        try:
            for message in self.socket:
                self.events.append(json.loads(message))
        except Exception:
            return

    def send(self, message: dict[str, Any]) -> None:
        self.socket.send(json.dumps(message))

    def has(self, kind: str) -> bool:
        return any(e["type"] == kind for e in self.events)


def _dashboard_trials(server: Server, trials: int, how: str) -> list[tuple[float, float]]:
    """(delay to the stop, delay to the judgement) in s of `trials` runs ended by `how`."""
    operator = server.dashboard.operator
    target = operator.target
    rng = random.Random(0)
    delays = []
    for k in range(trials):
        page = _Page(server)
        _wait(lambda page=page: page.has("state"))  # type: ignore[misc]
        page.send(START | {"seed": k})
        _wait(lambda page=page: page.has("header"))  # type: ignore[misc]
        until = time.monotonic() + rng.uniform(0.3, 0.6)
        while time.monotonic() < until:
            time.sleep(0.2)
            page.send({"type": "heartbeat"})
        moment = time.monotonic()  # before the page's last act: the server hears it no earlier
        if how == "dead-man":
            page.send({"type": "heartbeat"})
        elif how == "Stop":
            page.send({"type": "stop"})
        else:
            page.socket.close()
        _wait(lambda: target.stopped_at() is not None)
        stopped = target.stopped_at()
        assert stopped is not None
        judged = operator.deadman.expired_at if how == "dead-man" else stopped
        if how == "dead-man" and judged is None:
            raise RuntimeError(f"trial {k}: halted for {target.halted!r}, not the dead-man")
        delays.append((stopped - moment, (judged or stopped) - moment))
        _wait(lambda: not operator.running)
        page.socket.close()
        target.rearm()
    return delays


class _Unheard:
    """A run listener that keeps nothing."""

    def header(self, header: object) -> None: ...

    def waypoint(self, waypoint: object) -> None: ...

    def segment(self, segment: object) -> None: ...

    def close(self, reason: str) -> None: ...


def _stream_periods(seconds: float, flat_out: bool) -> tuple[list[float], list[float]]:
    """Periods (s) between the stream's velocity datagrams: as its thread sends them (stamped just before
    the send) and as the fake X80Pro receives them (its thread, in this process, stamps them), while
    simulated runs go in this process: paced to the wall clock as the dashboard's, or `flat_out`."""
    busy = threading.Event()
    path = builtin_paths()["thesis"]
    config, sensors = ExperimentConfig(), SENSOR_MODELS["thesis"]
    target = SimulatorTarget(1.0, config, sensors)

    def runs() -> None:  # a simulated run's Python, contending for the GIL
        seed = 0
        with TemporaryDirectory() as out:
            while not busy.is_set():
                if flat_out:
                    simulated_run("pursuit-rls-robust", "carpet", seed, path, config, sensors)
                else:
                    request = RunRequest(Method("pursuit-rls-robust"), "carpet", path, seed)
                    with contextlib.suppress(HaltedError):
                        target.run(request, Path(out) / f"{seed}.jsonl", _Unheard(), lambda sample: None)
                    target.rearm()
                seed += 1

    with fake_bench("cement", 0, signals=False) as session:
        assert session.fake is not None
        fake, drive = session.fake.x80, session.drive
        sent: list[float] = []
        send = drive._send

        def stamped(packet: bytes) -> None:
            if threading.current_thread().name == "x80-stream":
                sent.append(time.monotonic())
            send(packet)

        drive._send = stamped  # type: ignore[method-assign]
        runner = threading.Thread(target=runs, daemon=True)
        runner.start()
        since = time.monotonic()
        drive.set_wheels(WheelSpeeds(1.0, 1.0))
        time.sleep(seconds)
        drive.stop()
        busy.set()
        target.halt("the measure is over")
        runner.join()
        drive._send = send  # type: ignore[method-assign]
        received = [
            t
            for t, f in fake.frames(x80.DID_VELOCITY_ALL)
            if t >= since and struct.unpack_from("<2h", f.data) != (0, 0)
        ]
        if not drive.stream_realtime:
            print("  (the stream's thread did not get real-time priority)", file=sys.stderr)
    return [b - a for a, b in itertools.pairwise(sent)], [b - a for a, b in itertools.pairwise(received)]


def _watchdog_trials(trials: int, fault: str) -> list[float]:
    """Delays (s) from the fault's injection to the watchdog's trip (or the driver's own link check)."""
    delays = []
    with fake_bench("cement", 0, signals=False) as session:
        fake = session.fake
        assert fake is not None
        for k in range(trials):
            session.to_start(fault, k)
            session.rearm()
            injected: list[float] = []

            def inject(fake=fake, injected=injected) -> None:  # type: ignore[no-untyped-def]
                injected.append(time.monotonic())
                if fault == "position silent":
                    fake.position_fault = "silent"
                else:
                    fake.x80.silent = True

            trips = len(session.watchdog.trips)
            threading.Timer(0.4, inject).start()
            try:
                session.drive.drive(DriveCommand(WheelSpeeds(2.0, 2.0), 3.0))
                raise RuntimeError(f"{fault}: the drive was not stopped")
            except LinkLostError:
                detected = session.drive.link_lost_at
            except (HaltedError, StaleSensorError):
                detected = session.watchdog.trips[trips][0]
            assert detected is not None and injected
            delays.append(detected - injected[0])
            fake.position_fault = None
            fake.x80.silent = False
            time.sleep(0.4)  # the sensors and the link come back before the next trial
    return delays


def _measure(args: argparse.Namespace) -> dict[str, list[float]]:
    figures: dict[str, list[float]] = {}
    target = SimulatorTarget(1.0, ExperimentConfig(), SENSOR_MODELS["thesis"])
    with TemporaryDirectory() as out, Server(Dashboard(target, Path(out), TOKEN), port=0) as server:
        for how in ("dead-man", "close", "Stop"):
            delays = _dashboard_trials(server, args.trials, how)
            figures[f"{how}: to the stop"] = [d[0] for d in delays]
            if how == "dead-man":
                figures["dead-man: to the judgement"] = [d[1] for d in delays]
            print(f"  {how}: {len(delays)} trials", file=sys.stderr, flush=True)
    for flat_out, beside in ((False, "a paced run"), (True, "a flat-out run")):
        sent, received = _stream_periods(args.stream_seconds, flat_out)
        figures[f"re-send beside {beside}: period sent"] = sent
        figures[f"re-send beside {beside}: received"] = received
        print(f"  re-send beside {beside}: {len(sent)} periods", file=sys.stderr, flush=True)
    for fault in ("position silent", "robot silent"):
        figures[f"watchdog, {fault}: to the trip"] = _watchdog_trials(max(args.trials // 5, 3), fault)
        print(f"  watchdog, {fault}: done", file=sys.stderr, flush=True)
    return figures


def _cell(values: list[float]) -> str:
    ms = [1e3 * v for v in values]
    return f"{statistics.median(ms):7.1f} {_percentile(ms, 0.99):7.1f} {max(ms):7.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--hogs", type=int, default=2, help="busy processes beside the second pass (default 2)"
    )
    parser.add_argument("--trials", type=int, default=50, help="runs ended each way (default 50)")
    parser.add_argument(
        "--stream-seconds", type=float, default=20.0, help="s of streamed speeds (default 20)"
    )
    args = parser.parse_args()
    if args.hogs < 1 or args.trials < 1 or not args.stream_seconds > 0:
        parser.error("--hogs and --trials must be >= 1 and --stream-seconds > 0")
    print("quiet:", file=sys.stderr, flush=True)
    quiet = _measure(args)
    with hogs(args.hogs) as pids:
        print(
            f"with {args.hogs} busy processes (pids {', '.join(map(str, pids))}):",
            file=sys.stderr,
            flush=True,
        )
        loaded = _measure(args)
    print(f"ended the busy processes {', '.join(map(str, pids))}", file=sys.stderr)
    window = HEARTBEAT_TIMEOUT
    goals = {
        "dead-man: to the stop": (
            lambda v: max(v) <= window + 0.1,
            f"every one <= {1e3 * (window + 0.1):.0f}",
        ),
        "re-send beside a paced run: period sent": (lambda v: _percentile(v, 0.99) <= 0.060, "p99 <= 60"),
        "Stop: to the stop": (
            lambda v: _percentile(v, 0.99) <= 2 * _percentile(quiet["Stop: to the stop"], 0.99),
            "p99 <= 2x quiet p99",
        ),
    }
    loaded_label = f"{args.hogs} busy processes"
    header = f"{'quiet: median, p99, worst':>25s}   {loaded_label + ': median, p99, worst':>34s}"
    print(f"\n{'ms':44s} {header}   goal")
    for name, values in quiet.items():
        goal = goals.get(name)
        verdict = ""
        if goal is not None:
            met = goal[0](values) and goal[0](loaded[name])
            verdict = f"{goal[1]}: {'met' if met else 'NOT met'}"
        print(f"{name:44s} {_cell(values):>25s}   {_cell(loaded[name]):>34s}   {verdict}")
    counts = "; ".join(f"{name}: {len(values)} / {len(loaded[name])}" for name, values in quiet.items())
    print(f"(trials or periods, quiet / loaded: {counts})")


if __name__ == "__main__":
    main()
