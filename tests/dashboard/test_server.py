"""The dashboard's server on loopback without a browser: access, refusals, uploads, the heartbeat."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import ClientConnection, connect

from rlsdrive.cli import main
from rlsdrive.dashboard.app import Server
from rlsdrive.dashboard.operator import HEARTBEAT_TIMEOUT
from tests.cli.test_malformed_input import BAD_PATHS, CORPUS
from tests.dashboard.browser import served, simulator

TOKEN = "test-token"


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    with served(simulator(speed=1.0), tmp_path, TOKEN) as server:
        yield server


def _base(server: Server) -> str:
    return f"http://127.0.0.1:{server.port}"


def _get(url: str, cookie: str | None = None) -> tuple[int, bytes]:
    request = urllib.request.Request(url, headers={"Cookie": cookie} if cookie else {})
    try:
        with urllib.request.urlopen(request, timeout=5) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def _socket(server: Server, origin: str | None = None, token: str = TOKEN) -> ClientConnection:
    origin = origin or _base(server)
    return connect(
        f"ws://127.0.0.1:{server.port}/ws",
        additional_headers={"Origin": origin, "Cookie": f"rlsdrive_token={token}"},
        open_timeout=5,
    )


def _next(socket: ClientConnection, kind: str, timeout: float = 10.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while True:
        event = json.loads(socket.recv(timeout=max(deadline - time.monotonic(), 0.01)))
        if event["type"] == kind:
            return dict(event)


@pytest.mark.parametrize("route", ["/", "/api/state", "/static/app.js", "/runs/1/record.jsonl"])
def test_a_request_without_the_token_is_refused(server: Server, route: str) -> None:
    assert _get(_base(server) + route)[0] == 403
    assert _get(_base(server) + route + "?token=wrong")[0] == 403
    assert _get(_base(server) + route, cookie="rlsdrive_token=wrong")[0] == 403
    status, _ = _get(_base(server) + route, cookie=f"rlsdrive_token={TOKEN}")
    assert status == (404 if route.startswith("/runs") else 200)  # with it: served (no run 1 yet)


def test_the_page_with_the_token_sets_the_cookie(server: Server) -> None:
    with urllib.request.urlopen(server.url, timeout=5) as response:
        assert response.status == 200
        assert f"rlsdrive_token={TOKEN}" in response.headers["set-cookie"]
        assert "samesite=strict" in response.headers["set-cookie"].lower()


def test_a_websocket_without_the_token_or_from_another_origin_is_refused(server: Server) -> None:
    with pytest.raises(InvalidStatus):
        _socket(server, token="wrong")
    with pytest.raises(InvalidStatus):
        _socket(server, origin="http://evil.example")
    with _socket(server) as socket:  # the control: the page's own origin with the token
        assert _next(socket, "state")["running"] is False


def _cli_message(name: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> str:
    monkeypatch.chdir(CORPUS)
    assert main(["paths", "show", name]) == 2
    err = capsys.readouterr().err.strip()
    return err.removeprefix("rlsdrive: error: argument path: ")


@pytest.mark.parametrize("name", BAD_PATHS)
def test_a_malformed_path_upload_is_refused_with_the_clis_message(
    server: Server, name: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    request = urllib.request.Request(
        f"{_base(server)}/api/path?name={name}",
        data=(CORPUS / name).read_bytes(),
        headers={"Cookie": f"rlsdrive_token={TOKEN}"},
        method="POST",
    )
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=5)
    assert refused.value.code == 400
    message = json.loads(refused.value.read())["error"]
    assert "\n" not in message
    assert message == _cli_message(name, monkeypatch, capsys)


def test_a_good_upload_is_offered(server: Server) -> None:
    request = urllib.request.Request(
        f"{_base(server)}/api/path?name=ok.csv",
        data=(CORPUS / "ok.csv").read_bytes(),
        headers={"Cookie": f"rlsdrive_token={TOKEN}"},
        method="POST",
    )
    with urllib.request.urlopen(request, timeout=5) as response:
        answer = json.loads(response.read())
    assert answer["key"].endswith(":ok.csv") and answer["waypoints"] >= 2


_GOOD = {"type": "start", "method": "rls", "floor": "carpet", "path": "thesis", "seed": 0}
_BAD_STARTS = [
    {"method": "teleport"},
    {"method": 3},
    {"floor": "mud"},
    {"floor": None},
    {"path": "nowhere"},
    {"path": "upload-99:x.csv"},
    {"seed": -1},
    {"seed": 2**63},
    {"seed": 1.5},
    {"seed": "7"},
    {"seed": True},
]


@pytest.mark.parametrize("change", _BAD_STARTS, ids=[json.dumps(c) for c in _BAD_STARTS])
def test_nothing_out_of_range_starts_a_run(server: Server, change: dict[str, Any], tmp_path: Path) -> None:
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(json.dumps(_GOOD | change))
        reason = _next(socket, "refused")["reason"]
        field = next(iter(change))
        assert reason.startswith(f"{field}:"), reason
        assert not server.dashboard.operator.running and not list(tmp_path.glob("run-*"))


@pytest.mark.parametrize("text", ["not json", "[1, 2]", '{"type": "launch"}', '{"kind": "start"}', "{" * 100])
def test_a_message_that_is_no_command_is_refused(server: Server, text: str) -> None:
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(text)
        assert _next(socket, "refused")["reason"].startswith("not a command")


def test_a_silent_page_loses_its_run_within_the_heartbeat_window(server: Server) -> None:
    """A page that starts a run then never beats (a lost network): the robot is halted within the
    window. The control: a page that keeps beating keeps its run going past the window."""
    target = server.dashboard.operator.target
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(json.dumps(_GOOD))
        for _ in range(int(3 * HEARTBEAT_TIMEOUT / 0.2)):
            time.sleep(0.2)
            socket.send(json.dumps({"type": "heartbeat"}))
        assert server.dashboard.operator.running and target.halted is None
        started = time.monotonic()
        state = _next(socket, "end", timeout=3 * HEARTBEAT_TIMEOUT)
        waited = time.monotonic() - started
    assert "HaltedError" in state["reason"] and "heartbeat" in str(target.halted)
    assert waited < HEARTBEAT_TIMEOUT + 0.5


def test_the_command_prints_its_address_with_a_token_and_ends_on_ctrl_c(tmp_path: Path) -> None:
    """`rlsdrive dashboard` as a user starts it: the printed address works, the bare one is refused;
    Ctrl-C ends it with status 130; a second one on the same port says so in one line, status 1."""
    command = [sys.executable, "-m", "rlsdrive.cli", "dashboard", "--port", "0", "--out", str(tmp_path)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert process.stdout is not None
        lines = [process.stdout.readline() for _ in range(2)]
        url = lines[1].removeprefix("open ").strip()
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/\?token=[\w-]{20,}", url), lines
        assert _get(url)[0] == 200
        assert _get(url.split("?")[0])[0] == 403
        port = url.split(":")[2].split("/")[0]
        taken = subprocess.run(
            [*command[:4], "--port", port, "--out", str(tmp_path)], capture_output=True, text=True, timeout=30
        )
        assert taken.returncode == 1 and taken.stderr.count("\n") == 1, taken.stderr
        assert "cannot serve the dashboard" in taken.stderr
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(15) == 130
