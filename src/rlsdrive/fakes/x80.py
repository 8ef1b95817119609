"""A fake X80Pro on a UDP socket: parses the real protocol, moves its wheels, streams sensors.

For tests and `rlsdrive bench --fake`: it answers whoever talks to it, keeps
every received frame with its arrival time, integrates the encoder positions
from the last velocity command, and streams motor-sensor packets at `rate`
Hz. Faults: `silent` stops its answers (a robot that stopped answering).
"""

from __future__ import annotations

import socket
import struct
import threading
import time
from collections.abc import Callable

from rlsdrive.hw import x80_protocol as x80

__all__ = ["FakeX80"]


class FakeX80:
    """A PMS5005 that speaks UDP on 127.0.0.1.

    Attributes
    ----------
    received : list of (float, Frame)
        Every valid frame received, with its arrival time (time.monotonic).
    velocity : (int, int)
        The last commanded (left, right) velocity, counts/s.
    positions : (float, float)
        Encoder positions (left, right), counts (not wrapped).
    silent : bool
        Set to stop sending anything (fault injection).
    """

    def __init__(
        self,
        rate: float = 20.0,
        wheels: Callable[[], tuple[tuple[float, float], tuple[float, float]]] | None = None,
    ) -> None:
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.bind(("127.0.0.1", 0))
        self._sock.settimeout(0.005)
        self.port = self._sock.getsockname()[1]
        self._rate = rate
        self._parser = x80.FrameParser()
        self._client: tuple[str, int] | None = None
        self._lock = threading.Lock()
        self._running = False
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self.received: list[tuple[float, x80.Frame]] = []
        self.velocity = (0, 0)
        self.positions = (0.0, 0.0)
        self.silent = False
        # ((left, right) positions in counts, (left, right) speeds in counts/s) of a real
        # plant, when one moves the wheels; otherwise the last command is integrated.
        self._wheels = wheels

    def start(self) -> FakeX80:
        """Start serving in a background thread."""
        self._running = True
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop serving and close the socket."""
        self._running = False
        self._thread.join(timeout=1.0)
        self._sock.close()

    def __enter__(self) -> FakeX80:
        return self.start()

    def __exit__(self, *_: object) -> None:
        self.close()

    def frames(self, did: int) -> list[tuple[float, x80.Frame]]:
        """Received frames of one DID."""
        with self._lock:
            return [(t, f) for t, f in self.received if f.did == did]

    def _serve(self) -> None:
        last = time.monotonic()
        next_packet = last
        while self._running:
            try:
                datagram, address = self._sock.recvfrom(2048)
                now = time.monotonic()
                with self._lock:
                    self._client = address
                    for frame in self._parser.feed(datagram):
                        self.received.append((now, frame))
                        self._apply(frame)
            except TimeoutError:
                pass
            now = time.monotonic()
            left, right = self.velocity
            with self._lock:
                self.positions = (
                    self.positions[0] + left * (now - last),
                    self.positions[1] + right * (now - last),
                )
            last = now
            if now >= next_packet and self._client is not None and not self.silent:
                self._sock.sendto(self._motor_packet(), self._client)
                next_packet = now + 1.0 / self._rate

    def _apply(self, frame: x80.Frame) -> None:
        if frame.did == x80.DID_VELOCITY_ALL and len(frame.data) >= 4:
            left, right = struct.unpack_from("<2h", frame.data, 0)
            self.velocity = (left, right)
        elif frame.did == x80.DID_ENABLE and frame.data[:1] == b"\x00":
            self.velocity = (0, 0)

    def _motor_packet(self) -> bytes:
        if self._wheels is not None:
            (pos_left, pos_right), (speed_left, speed_right) = self._wheels()
            self.positions = (pos_left, pos_right)
            left, right = round(speed_left), round(speed_right)
        else:
            left, right = self.velocity
        positions = [int(p) % x80.ENCODER_RANGE for p in self.positions]
        direction = (1 if left >= 0 else 0) | (2 if right >= 0 else 0)
        data = bytes(24) + struct.pack("<4H", positions[0], abs(left), positions[1], abs(right))
        return x80.encode_frame(x80.DID_MOTOR_SENSORS, data + bytes((direction,)), rid=x80.RID_HOST)
