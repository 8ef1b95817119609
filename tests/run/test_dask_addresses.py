"""`--executor dask --scheduler ADDRESS`: every address that cannot serve refused in one line (exit 2),
every wait bounded, a scheduler or its workers lost mid-run reported in one line (exit 1). Loopback
only: real scheduler and worker processes, real servers that are not schedulers, a closed port."""

from __future__ import annotations

import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from rlsdrive.cli import main  # noqa: E402


def _refusal(address: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> str:
    argv = ["compare", "--methods", "rls", "--surfaces", "carpet", "--runs", "1", "--executor", "dask"]
    assert main([*argv, "--scheduler", address, "--dask-timeout", "3", "--out", str(tmp_path / "o")]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1, captured.err
    assert not (tmp_path / "o" / "results.json").exists()
    return captured.err.strip()


@pytest.mark.parametrize(
    ("address", "problem"),
    [
        (
            "tls://127.0.0.1:8786",
            "tls:// is not supported, only tcp://host:port (TLS needs certificates, UCX a UCX build)",
        ),
        (
            "ucx://127.0.0.1:8786",
            "ucx:// is not supported, only tcp://host:port (TLS needs certificates, UCX a UCX build)",
        ),
        (
            "inproc://127.0.0.1/1/2",
            "inproc:// is not supported, only tcp://host:port (TLS needs certificates, UCX a UCX build)",
        ),
        *[
            (a, "give the address as tcp://host:port, the port a whole number in [1, 65535]")
            for a in (
                "127.0.0.1",
                "tcp://127.0.0.1:0",
                "tcp://127.0.0.1:65536",
                "tcp://:8786",
                "tcp://h:٣",
                "tcp://h:" + "9" * 400,
            )
        ],
    ],
)
def test_an_address_that_is_not_tcp_host_port_is_refused_unused(
    address: str, problem: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _refusal(address, tmp_path, capsys) == f"rlsdrive: error: --scheduler {address}: {problem}"


def test_a_closed_port_is_refused_at_once(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as probe:  # a port just free: nothing listens there
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    line = _refusal(f"tcp://127.0.0.1:{port}", tmp_path, capsys)
    assert line == (
        f"rlsdrive: error: --scheduler tcp://127.0.0.1:{port}: cannot reach the Dask scheduler: "
        "Connection refused"
    )


@contextmanager
def _server(reply: bytes | None) -> Iterator[int]:
    """A TCP server on loopback that is not a scheduler: it sends `reply` to whoever connects (None:
    stays silent), then holds the connection."""
    listener = socket.create_server(("127.0.0.1", 0))
    held: list[socket.socket] = []

    def serve() -> None:
        while True:
            try:
                connection, _ = listener.accept()
            except OSError:
                return
            held.append(connection)
            if reply is not None:
                connection.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield listener.getsockname()[1]
    finally:
        listener.close()
        for connection in held:
            connection.close()


@pytest.mark.parametrize(
    ("reply", "problem"),
    [
        (None, "connected, but no answer within 3 s"),
        (
            b"\xff" * 64 + b"HTTP/1.1 200 OK\r\n\r\n" * 8,
            "what answers is not one (ValueError: ",
        ),  # an absurd frame length
        (b"SSH-2.0-OpenSSH_9.6\r\n" * 8, "what answers is not one ("),
    ],
)
def test_a_server_that_is_not_a_scheduler_is_refused(
    reply: bytes | None, problem: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with _server(reply) as port:
        line = _refusal(f"tcp://127.0.0.1:{port}", tmp_path, capsys)
    assert line.startswith(
        f"rlsdrive: error: --scheduler tcp://127.0.0.1:{port}: cannot reach the Dask scheduler: {problem}"
    )


def _lines_of(process: subprocess.Popen[str]) -> queue.Queue[str]:
    lines: queue.Queue[str] = queue.Queue()

    def read() -> None:
        assert process.stderr is not None
        for line in process.stderr:
            lines.put(line)

    threading.Thread(target=read, daemon=True).start()
    return lines


def _wait_line(lines: queue.Queue[str], text: str, timeout: float = 120.0) -> str:
    deadline = time.monotonic() + timeout
    while True:
        line = lines.get(timeout=max(0.01, deadline - time.monotonic()))
        if text in line:
            return line


@contextmanager
def _processes(*commands: list[str]) -> Iterator[list[subprocess.Popen[str]]]:
    started = [
        subprocess.Popen(c, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True) for c in commands
    ]
    try:
        yield started
    finally:
        for process in started:  # ended by their own ids
            if process.poll() is None:
                process.kill()
            process.wait(timeout=60)


@pytest.fixture
def scheduler() -> Iterator[tuple[subprocess.Popen[str], str]]:
    """A real scheduler process on loopback, with no worker."""
    command = [
        sys.executable,
        "-m",
        "distributed.cli.dask_scheduler",
        "--host",
        "127.0.0.1",
        "--port",
        "0",
        "--no-dashboard",
    ]
    with _processes(command) as (process,):
        line = _wait_line(_lines_of(process), "Scheduler at:")
        yield process, line.split("Scheduler at:")[1].strip()


def test_a_scheduler_without_workers_is_refused_within_the_timeout(
    scheduler: tuple[subprocess.Popen[str], str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, address = scheduler
    line = _refusal(address, tmp_path, capsys)
    assert line == f"rlsdrive: error: --scheduler {address}: the Dask scheduler has no worker (waited 3 s)"


def _long_path(folder: Path) -> Path:
    file = folder / "long.csv"
    file.write_text("".join(f"{k * 0.5},{(k % 2) * 0.5}\n" for k in range(400)))
    return file


@pytest.mark.parametrize("lost", ["scheduler", "worker"])
def test_a_scheduler_or_its_worker_lost_mid_run_is_reported_in_one_line(
    lost: str, scheduler: tuple[subprocess.Popen[str], str], tmp_path: Path
) -> None:
    process, address = scheduler
    worker = [
        sys.executable,
        "-m",
        "distributed.cli.dask_worker",
        address,
        "--nthreads",
        "1",
        "--no-nanny",
        "--no-dashboard",
    ]
    compare = [
        sys.executable,
        "-m",
        "rlsdrive.cli",
        "compare",
        "--methods",
        "rls",
        "--surfaces",
        "carpet",
        "--runs",
        "20",
        "--plant",
        "reference",
        "--path",
        str(_long_path(tmp_path)),
        "--no-records",
        "--executor",
        "dask",
        "--scheduler",
        address,
        "--dask-timeout",
        "3",
        "--out",
        str(tmp_path / "o"),
    ]
    with _processes(worker, compare) as (worker_process, comparison):
        with distributed.Client(address, timeout=60) as watcher:  # waits for a task to be running
            deadline = time.monotonic() + 120.0
            while not any(watcher.processing().values()):
                assert time.monotonic() < deadline, "no task began"
                time.sleep(0.05)
            os.kill((process if lost == "scheduler" else worker_process).pid, signal.SIGKILL)
        _, err = comparison.communicate(timeout=300)
    assert comparison.returncode == 1, err
    lines = err.strip().splitlines()
    assert "Traceback" not in err and len(lines) == 1, err
    if lost == "scheduler":
        assert (
            lines[0] == f"rlsdrive: lost the Dask scheduler at {address} mid-run (scheduler-connection-lost)"
        )
    else:
        assert lines[0].startswith(f"rlsdrive: no Dask worker left at {address} for 3 s: ")
        assert lines[0].endswith(" of 20 tasks not done")
