"""`rlsdrive dashboard` killed or terminated while its robot drives: the robot is halted first when it
can be, and the run's record survives either way."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from websockets.sync.client import ClientConnection, connect

from rlsdrive.run.record import RunRecord


def _serve(out: Path) -> tuple[subprocess.Popen[str], str]:
    command = [sys.executable, "-m", "rlsdrive.cli", "dashboard", "--port", "0", "--out", str(out)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None
    lines = [process.stdout.readline() for _ in range(2)]
    url = lines[1].removeprefix("open ").strip()
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/\?token=[\w-]{20,}", url), lines
    return process, url


def _page(url: str) -> ClientConnection:
    base, token = url.removeprefix("http://").split("/?token=")
    return connect(
        f"ws://{base}/ws",
        additional_headers={"Origin": f"http://{base}", "Cookie": f"rlsdrive_token={token}"},
        open_timeout=30,
    )


def _next(socket: ClientConnection, kind: str) -> dict[str, Any]:
    while True:
        event = json.loads(socket.recv(timeout=60))
        if event["type"] == kind:
            return dict(event)


@pytest.mark.parametrize("how", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_dashboard_ended_mid_run_leaves_a_record_that_loads(tmp_path: Path, how: signal.Signals) -> None:
    process, url = _serve(tmp_path)
    try:
        with _page(url) as page:
            _next(page, "state")
            start = {"type": "start", "method": "rls", "floor": "carpet", "path": "thesis", "seed": 4}
            page.send(json.dumps(start))
            _next(page, "segment")  # the robot drives
            page.send(json.dumps({"type": "heartbeat"}))
            process.send_signal(how)
            status = process.wait(60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    _, err = process.communicate()
    record = RunRecord.load(tmp_path / "run-1" / "record.jsonl")
    assert record.header.seed == 4 and record.segments  # what was driven is there
    if how == signal.SIGTERM:
        assert status == 143 and err.strip().splitlines()[-1] == "rlsdrive: terminated (SIGTERM)"
        assert "Traceback" not in err
        assert record.end is not None and "HaltedError: halted" in record.end  # halted first, and said so
    else:
        assert status == -signal.SIGKILL  # no chance to halt: the journal keeps its whole lines
