"""The dashboard's server on loopback without a browser: access, refusals, uploads, the heartbeat."""

from __future__ import annotations

import json
import re
import signal
import socket as py_socket
import struct
import subprocess
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import ClientConnection, connect

from rlsdrive.cli import main
from rlsdrive.dashboard import app
from rlsdrive.dashboard.app import MAX_CONNECTIONS, Server
from rlsdrive.dashboard.operator import HEARTBEAT_TIMEOUT
from tests.cli.test_malformed_input import BAD_PATHS, CORPUS
from tests.dashboard.browser import served, simulator
from tests.processes import interruptible
from tests.waiting import wait_for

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


def _refused_upload(server: Server, name: str, data: bytes) -> str:
    """The error of an upload of `data` as `name`, which must be refused with HTTP 400."""
    request = urllib.request.Request(
        f"{_base(server)}/api/path?name={urllib.parse.quote(name)}",
        data=data,
        headers={"Cookie": f"rlsdrive_token={TOKEN}"},
        method="POST",
    )
    with pytest.raises(urllib.error.HTTPError) as refused:
        urllib.request.urlopen(request, timeout=30)
    assert refused.value.code == 400
    return str(json.loads(refused.value.read())["error"])


@pytest.mark.parametrize("name", BAD_PATHS)
def test_a_malformed_path_upload_is_refused_with_the_clis_message(
    server: Server, name: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    message = _refused_upload(server, name, (CORPUS / name).read_bytes())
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


def test_a_silent_page_loses_its_run_once_the_window_has_passed_since_its_last_beat(server: Server) -> None:
    """A page that starts a run, beats, then falls silent (a lost network): the robot is halted for the
    heartbeat, latched, and never before the window has passed since the last beat sent — the beats
    moved the deadline (without them it would have come a window after the start). How soon after is
    the load benchmark's figure (benchmarks/under_load.py), not a test's."""
    operator = server.dashboard.operator
    target = operator.target
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(json.dumps(_GOOD))
        _next(socket, "header")
        started = time.monotonic()
        for _ in range(8):
            time.sleep(0.2)
            last_beat = time.monotonic()  # before the send: the server hears it no earlier
            socket.send(json.dumps({"type": "heartbeat"}))
        end = _next(socket, "end", timeout=60)
    assert "HaltedError" in end["reason"] and "no heartbeat" in str(target.halted)
    assert operator.deadman.expired_at is not None
    assert operator.deadman.expired_at - last_beat >= HEARTBEAT_TIMEOUT
    assert operator.deadman.expired_at - started >= HEARTBEAT_TIMEOUT + 1.4  # the beats counted
    assert target.stopped_at() is not None
    assert target.halted is not None  # latched after the run's end, until Re-arm


@pytest.mark.parametrize("how", ["close", "abort"])
def test_the_page_that_started_the_run_going_away_halts_the_robot(server: Server, how: str) -> None:
    """A clean WebSocket close (the tab closed) or a dropped connection (the TCP reset of a killed
    browser): the robot is halted for it, not for the heartbeat's silence, and latched."""
    target = server.dashboard.operator.target
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(json.dumps(_GOOD))
        _next(socket, "header")
        if how == "close":
            socket.close()
        else:
            raw = socket.socket
            raw.setsockopt(py_socket.SOL_SOCKET, py_socket.SO_LINGER, struct.pack("ii", 1, 0))
            raw.close()  # RST, no close frame
        wait_for(lambda: target.halted is not None, "the halt")
    assert target.halted == "the operator's page closed"
    wait_for(lambda: not server.dashboard.operator.running, "the run's end", timeout=60)
    assert target.halted == "the operator's page closed"
    assert server.dashboard.operator.deadman.expired_at is None  # the close, not the silence


def test_another_page_going_away_does_not_halt_the_run(server: Server) -> None:
    """The control of the test above: only the page that pressed Start is the dead-man's."""
    target = server.dashboard.operator.target
    with _socket(server) as owner:
        _next(owner, "state")
        owner.send(json.dumps(_GOOD))
        _next(owner, "header")
        with _socket(server) as watcher:
            _next(watcher, "state")
        owner.send(json.dumps({"type": "stop"}))
        _next(owner, "end", timeout=60)
    assert target.halted == "operator stop"


_ABUSE = {
    "type a list": '{"type": ["stop"]}',
    "type an object": '{"type": {"stop": 1}}',
    "nested 30,000 deep": "[" * 30_000 + "]" * 30_000,
    "an integer of 5000 digits": '{"type": "start", "seed": ' + "7" * 5000 + "}",
    "type a number": '{"type": 1e999}',
}


@pytest.mark.parametrize("text", list(_ABUSE.values()), ids=list(_ABUSE))
def test_a_hostile_message_is_refused_and_the_socket_lives_on(
    server: Server, text: str, capfd: pytest.CaptureFixture[str]
) -> None:
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(text)
        assert _next(socket, "refused")["reason"].startswith("not a command")
        socket.send(json.dumps({"type": "stop"}))  # still served: the stop is carried out
        assert _next(socket, "state")["halted"] == "operator stop"
    assert "Traceback" not in capfd.readouterr().err


def test_a_binary_frame_is_refused_and_the_socket_lives_on(
    server: Server, capfd: pytest.CaptureFixture[str]
) -> None:
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(b'{"type": "stop"}')
        assert "binary" in _next(socket, "refused")["reason"]
        assert server.dashboard.operator.target.halted is None  # a binary stop is no stop
        socket.send(json.dumps({"type": "stop"}))
        assert _next(socket, "state")["halted"] == "operator stop"
    assert "Traceback" not in capfd.readouterr().err


def _open_idle(server: Server, count: int) -> list[py_socket.socket]:
    return [py_socket.create_connection(("127.0.0.1", server.port), timeout=10) for _ in range(count)]


def test_idle_connections_cannot_keep_the_page_from_being_served(
    server: Server, capfd: pytest.CaptureFixture[str]
) -> None:
    """Four times the connection limit of idle sockets (from any local process, before any token):
    the page is still served, the server never holds more than its limit, and nothing is logged."""
    idle = _open_idle(server, 4 * MAX_CONNECTIONS)
    try:
        for _ in range(3):
            assert _get(server.url)[0] == 200
        open_now = len(server.connections)
        assert open_now <= MAX_CONNECTIONS
        closed = sum(1 for s in idle if _closed_by_server(s))
        assert closed >= len(idle) - MAX_CONNECTIONS  # the oldest idle ones made room
    finally:
        for s in idle:
            s.close()
    assert "Traceback" not in capfd.readouterr().err


def _closed_by_server(sock: py_socket.socket, timeout: float = 0.0) -> bool:
    sock.settimeout(timeout or None)
    try:
        if timeout == 0.0:
            sock.setblocking(False)
        return sock.recv(1) == b""
    except (BlockingIOError, TimeoutError):
        return False
    except ConnectionResetError:
        return True


def test_a_connection_that_sends_no_request_is_closed_after_the_request_timeout(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Half-open or silent sockets are reaped; one that has sent its request is not (the control)."""
    monkeypatch.setattr(app, "REQUEST_TIMEOUT", 0.3)
    with served(simulator(speed=1.0), tmp_path, TOKEN) as server:
        silent = _open_idle(server, 3)
        partial = _open_idle(server, 1)[0]
        partial.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")  # a head never finished
        with _socket(server) as page:
            _next(page, "state")
            for s in [*silent, partial]:
                assert _closed_by_server(s, timeout=30.0)
            page.send(json.dumps({"type": "heartbeat"}))
            page.send(json.dumps({"type": "launch"}))
            assert _next(page, "refused")["reason"].startswith("not a command")  # the page lives on
        for s in [*silent, partial]:
            s.close()


def test_a_run_never_writes_into_a_folder_another_dashboard_made(server: Server, tmp_path: Path) -> None:
    """Two dashboards with one --out: a ``run-1`` already there is left alone; this run is run-2."""
    (tmp_path / "run-1").mkdir()
    (tmp_path / "run-1" / "record.jsonl").write_text("the other dashboard's\n")
    with _socket(server) as socket:
        _next(socket, "state")
        socket.send(json.dumps(_GOOD))
        assert _next(socket, "state")["run"] == 2
        socket.send(json.dumps({"type": "stop"}))
        end = _next(socket, "end", timeout=60)
    assert end["run"] == 2 and (tmp_path / "run-2" / "record.jsonl").exists()
    assert (tmp_path / "run-1" / "record.jsonl").read_text() == "the other dashboard's\n"


def test_the_command_prints_its_address_with_a_token_and_ends_on_ctrl_c(tmp_path: Path) -> None:
    """`rlsdrive dashboard` as a user starts it: the printed address works, the bare one is refused;
    Ctrl-C ends it with status 130; a second one on the same port says so in one line, status 1."""
    command = [sys.executable, "-m", "rlsdrive.cli", "dashboard", "--port", "0", "--out", str(tmp_path)]
    with interruptible():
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
            [*command[:4], "--port", port, "--out", str(tmp_path / "second")],
            capture_output=True,
            text=True,
            timeout=30,
        )
        assert taken.returncode == 1 and taken.stderr.count("\n") == 1, taken.stderr
        assert "cannot serve the dashboard" in taken.stderr
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(15) == 130


_HOSTILE_UPLOADS = {
    "a 5000-digit number.toml": ("waypoints = [[0, 0], [" + "1" * 5000 + ", 0]]\n").encode(),
    "a 400-digit number.csv": ("0,0\n" + "1" * 400 + ",0\n").encode(),
    "nested deep.toml": ("x = " + "[" * 5000 + "]" * 5000 + "\n").encode(),
    "a long field.csv": b"0,0\n" + b"1" * 140_000 + b",0\n",
    "a NUL.csv": b"0,0\n1\x00,0\n",
}


@pytest.mark.parametrize("name", list(_HOSTILE_UPLOADS))
def test_a_hostile_upload_is_refused_in_one_line(
    server: Server, name: str, capfd: pytest.CaptureFixture[str]
) -> None:
    message = _refused_upload(server, name, _HOSTILE_UPLOADS[name])
    assert message and "\n" not in message
    assert "Traceback" not in capfd.readouterr().err
