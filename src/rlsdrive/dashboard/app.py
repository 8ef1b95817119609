"""The dashboard's web layer: a Starlette app, served by uvicorn, that carries messages to the operator.

Every request needs the access token (docs/dashboard.md, "Safety"): in the
query (``?token=``) or in the cookie the first page sets; WebSocket
handshakes must also come from the page's own origin. The page's events
travel on one WebSocket per page; the page sends its commands and a
heartbeat on the same socket.

The server holds at most `MAX_CONNECTIONS` connections: a connection that has
not sent a whole request within `REQUEST_TIMEOUT` s is closed, and one over
the limit closes the oldest such idle connection, or is itself closed when
none is idle — so idle or half-open sockets from any local process cannot
use up the file descriptors and keep the page from being served.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import itertools
import json
import secrets
import socket
import threading
import time
from collections.abc import AsyncIterator, Awaitable, Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar

import uvicorn
from starlette.applications import Starlette
from starlette.requests import HTTPConnection, Request
from starlette.responses import FileResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.types import ASGIApp, Receive, Scope, Send
from starlette.websockets import WebSocket, WebSocketDisconnect, WebSocketState
from uvicorn.protocols.http.h11_impl import H11Protocol

from rlsdrive.dashboard.operator import HEARTBEAT_TIMEOUT, Operator
from rlsdrive.dashboard.settings import RefusedError
from rlsdrive.dashboard.targets import Target
from rlsdrive.paths import MAX_PATH_FILE_BYTES

__all__ = [
    "COOKIE",
    "MAX_CONNECTIONS",
    "MAX_MESSAGE_BYTES",
    "REQUEST_TIMEOUT",
    "Dashboard",
    "Server",
    "new_token",
]

COOKIE = "rlsdrive_token"
MAX_MESSAGE_BYTES = 1 << 16
"""A page's WebSocket message is a small JSON object; longer ones close the socket."""

MAX_CONNECTIONS = 64
"""Connections open at once (pages, downloads, uploads): a few tabs need a handful."""

REQUEST_TIMEOUT = 10.0
"""s a new connection has to send a whole request head before it is closed."""

_QUEUE = 1024
"""Events buffered per page; a page that falls this far behind loses live poses, never run events."""

_STATIC = resources.files("rlsdrive.dashboard") / "static"


def new_token() -> str:
    """Make a fresh random access token (as Jupyter prints one)."""
    return secrets.token_urlsafe(24)


class _TokenGate:
    """ASGI middleware: refuses (HTTP 403, or a WebSocket closed before it opens) any request
    without the token, and any WebSocket whose Origin is not the page's own."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app = app
        self.token = token

    def _has_token(self, scope: Scope) -> bool:
        connection = HTTPConnection(scope)
        given = connection.query_params.get("token") or connection.cookies.get(COOKIE) or ""
        return hmac.compare_digest(given.encode(), self.token.encode())

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        if not self._has_token(scope):
            await self._refuse(scope, receive, send, "missing or wrong access token")
            return
        if scope["type"] == "websocket":
            headers = dict(scope["headers"])
            origin, host = headers.get(b"origin", b"").decode(), headers.get(b"host", b"").decode()
            if origin not in (f"http://{host}", f"https://{host}"):
                await self._refuse(
                    scope, receive, send, f"cross-origin WebSocket refused (origin {origin!r})"
                )
                return
        await self.app(scope, receive, send)

    @staticmethod
    async def _refuse(scope: Scope, receive: Receive, send: Send, reason: str) -> None:
        if scope["type"] == "websocket":
            await WebSocket(scope, receive, send).close(code=1008, reason=reason)
        else:
            await PlainTextResponse(reason, status_code=403)(scope, receive, send)


class _GuardedH11(H11Protocol):
    """uvicorn's HTTP/1.1 protocol, with the connection limit and the request timeout (module docstring)."""

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self.opened = time.monotonic()
        if len(self.connections) > MAX_CONNECTIONS:
            idle = [c for c in self.connections if isinstance(c, _GuardedH11) and c is not self and c.idle]
            victim = min(idle, key=lambda c: c.opened) if idle else self
            victim.transport.abort()
        if not transport.is_closing():
            asyncio.get_running_loop().call_later(REQUEST_TIMEOUT, self._close_if_idle)

    @property
    def idle(self) -> bool:
        """No request head has arrived on this connection yet."""
        return self.scope is None and not self.transport.is_closing()

    def _close_if_idle(self) -> None:
        if self.idle and self in self.connections:
            self.transport.abort()


@dataclass
class _Page:
    """One connected page: its id and the queue of events waiting to be sent to it."""

    name: str
    queue: asyncio.Queue[dict[str, Any]] = field(default_factory=lambda: asyncio.Queue(_QUEUE))

    def put(self, event: dict[str, Any]) -> None:
        """Queue `event`; when the page is this far behind, a live pose is dropped, else the oldest."""
        if self.queue.full():
            if event["type"] == "pose":
                return
            self.queue.get_nowait()
        self.queue.put_nowait(event)


class Dashboard:
    """The app around one `Operator`: `app` is the ASGI application.

    Parameters
    ----------
    target : Target
        What to drive.
    out : Path
        The runs' folder.
    token : str
        The access token.
    heartbeat_timeout : float
        The dead-man window, in s (`rlsdrive.dashboard.operator.HEARTBEAT_TIMEOUT`).
    """

    def __init__(
        self, target: Target, out: Path, token: str, heartbeat_timeout: float = HEARTBEAT_TIMEOUT
    ) -> None:
        self.token = token
        self.operator = Operator(target, out, self._publish, heartbeat_timeout)
        self._pages: dict[str, _Page] = {}
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ids = itertools.count(1)
        routes = [
            Route("/", self._index),
            Route("/api/state", self._state),
            Route("/api/path", self._upload, methods=["POST"]),
            Route("/runs/{run:int}/{name}", self._download),
            WebSocketRoute("/ws", self._socket),
            Mount("/static", StaticFiles(directory=str(_STATIC)), name="static"),
        ]
        app = Starlette(routes=routes, lifespan=self._lifespan)
        self.app: ASGIApp = _TokenGate(app, token)

    @contextlib.asynccontextmanager
    async def _lifespan(self, app: Starlette) -> AsyncIterator[None]:
        self._loop = asyncio.get_running_loop()
        yield
        self.operator.stop("the dashboard is shutting down")
        await asyncio.to_thread(self.operator.wait, 10.0)

    # -- events to the pages (from any thread) --------------------------------------------------

    def _publish(self, event: dict[str, Any]) -> None:
        loop = self._loop
        if loop is not None and not loop.is_closed():
            loop.call_soon_threadsafe(self._deliver, event)

    def _deliver(self, event: dict[str, Any]) -> None:
        for page in list(self._pages.values()):
            page.put(event)

    # -- HTTP ----------------------------------------------------------------------------------------

    async def _index(self, request: Request) -> Response:
        response = FileResponse(str(_STATIC / "index.html"), headers={"Cache-Control": "no-store"})
        response.set_cookie(COOKIE, self.token, httponly=True, samesite="strict")
        return response

    async def _state(self, request: Request) -> Response:
        return JSONResponse(self.operator.state())

    async def _upload(self, request: Request) -> Response:
        name = request.query_params.get("name", "")
        body = bytearray()
        async for chunk in request.stream():
            body += chunk
            if len(body) > MAX_PATH_FILE_BYTES:
                break  # read no further: `parse_path` refuses it, in its words
        try:
            key, path = self.operator.uploads.add(name, bytes(body))
        except RefusedError as error:
            return JSONResponse({"error": str(error)}, 400)
        return JSONResponse({"key": key, "name": name, "waypoints": len(path.waypoints)})

    async def _download(self, request: Request) -> Response:
        files = self.operator.runs.get(request.path_params["run"])
        name = request.path_params["name"]
        if files is None or name not in files.names:
            return PlainTextResponse("no such file", status_code=404)
        return FileResponse(str(files.folder / name), filename=name)

    # -- the WebSocket ---------------------------------------------------------------------------

    async def _socket(self, socket: WebSocket) -> None:
        await socket.accept()
        page = _Page(f"page-{next(self._ids)}")
        self._pages[page.name] = page
        page.put(self.operator.state() | {"page": page.name})
        sender = asyncio.create_task(self._send(socket, page))
        try:
            while True:
                message = await socket.receive()
                if message["type"] == "websocket.disconnect":
                    break
                text = message.get("text")
                reply = await self._command(text, page.name) if isinstance(text, str) else _NOT_TEXT
                if reply is not None:
                    page.put(reply)
        except (WebSocketDisconnect, RuntimeError):
            pass  # the socket is gone (closed, or broken while sending)
        finally:
            sender.cancel()
            del self._pages[page.name]
            self.operator.disconnected(page.name)

    @staticmethod
    async def _send(socket: WebSocket, page: _Page) -> None:
        with contextlib.suppress(WebSocketDisconnect, RuntimeError):
            while socket.application_state is WebSocketState.CONNECTED:
                await socket.send_text(json.dumps(await page.queue.get()))

    async def _command(self, text: str, page: str) -> dict[str, Any] | None:
        """Carry out one message of the page; a refusal to show it, or None."""
        try:
            message = json.loads(text) if len(text) <= MAX_MESSAGE_BYTES else None
        except (ValueError, RecursionError):  # not JSON, a number past int's digits, or nested too deep
            message = None
        if not isinstance(message, dict):
            return _NOT_COMMAND
        kind = message.get("type")
        if not isinstance(kind, str) or kind not in self._COMMANDS:  # a list or an object is no name
            return _NOT_COMMAND
        try:
            await self._COMMANDS[kind](self, message, page)
        except RefusedError as error:
            return {"type": "refused", "reason": str(error)}
        return None

    async def _heartbeat(self, message: dict[str, Any], page: str) -> None:
        self.operator.heartbeat(page)

    async def _start(self, message: dict[str, Any], page: str) -> None:
        await asyncio.to_thread(self.operator.start, message, page)

    async def _stop(self, message: dict[str, Any], page: str) -> None:
        self.operator.stop()

    async def _rearm(self, message: dict[str, Any], page: str) -> None:
        await asyncio.to_thread(self.operator.rearm)

    _COMMANDS: ClassVar[dict[str, Callable[[Dashboard, dict[str, Any], str], Awaitable[None]]]] = {
        "heartbeat": _heartbeat,
        "start": _start,
        "stop": _stop,
        "rearm": _rearm,
    }


_NOT_COMMAND = {
    "type": "refused",
    "reason": f"not a command: a JSON object whose type is one of {', '.join(Dashboard._COMMANDS)}",
}
_NOT_TEXT = {"type": "refused", "reason": "not a command: commands are text messages, not binary ones"}


class Server:
    """`Dashboard` served by uvicorn in a thread (``with Server(...) as server:``).

    The socket is bound on entry (an `OSError` if the address is taken or
    not ours); port 0 takes a free port. `url` is the page's address with
    its token.
    """

    def __init__(self, dashboard: Dashboard, host: str = "127.0.0.1", port: int = 8765) -> None:
        self.dashboard = dashboard
        self.host = host
        self._port = port
        config = uvicorn.Config(
            dashboard.app,
            http=_GuardedH11,
            log_level="warning",
            ws_max_size=MAX_MESSAGE_BYTES,
            lifespan="on",
        )
        self._server = uvicorn.Server(config)
        self._socket: socket.socket | None = None
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        assert self._socket is not None, "the server is not started"
        port: int = self._socket.getsockname()[1]
        return port

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/?token={self.dashboard.token}"

    @property
    def connections(self) -> tuple[object, ...]:
        """The connections open now (HTTP and WebSocket), at most `MAX_CONNECTIONS` + 1 for a moment."""
        return tuple(self._server.server_state.connections)

    def __enter__(self) -> Server:
        family = socket.AF_INET6 if ":" in self.host else socket.AF_INET
        try:
            self._socket = socket.create_server((self.host, self._port), family=family)
        except OSError as error:
            raise OSError(error.strerror or str(error)) from None
        sockets = [self._socket]
        self._thread = threading.Thread(
            target=self._server.run, kwargs={"sockets": sockets}, name="dashboard-server", daemon=True
        )
        self._thread.start()
        while not self._server.started:
            if not self._thread.is_alive():
                raise OSError("the server did not start: see the message above")
            threading.Event().wait(0.01)
        return self

    def __exit__(self, *_: object) -> None:
        self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(15.0)
        if self._socket is not None:
            self._socket.close()
