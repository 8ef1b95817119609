"""A fake X80Pro on a UDP socket: parses the real protocol, moves its wheels, streams sensors.

For tests and `rlsdrive bench --fake`: it answers whoever talks to it, keeps
every received frame with its arrival time, integrates the encoder positions
from the last velocity command, and streams motor-sensor packets at `rate`
Hz. Faults, settable while it runs: `silent` stops its answers (a robot that
stopped answering); `loss` drops datagrams both ways, `delay` holds back its
answers, `corrupt` flips a byte of an answer and `truncate` cuts one short,
each with the given probability (seeded).
"""

from __future__ import annotations

import heapq
import random
import socket
import struct
import threading
import time
from collections.abc import Callable

from rlsdrive.hw import x80_protocol as x80
from rlsdrive.realtime import raise_priority

__all__ = ["FakeX80"]


class FakeX80:
    """A PMS5005 that speaks UDP on 127.0.0.1.

    Attributes
    ----------
    received : list of (float, Frame)
        Every valid frame received, with its arrival time (time.monotonic).
    velocity : (int, int)
        The last commanded (left, right) velocity, counts/s (see `commanded`
        for what the wheels are told now, position targets included).
    positions : (float, float)
        Encoder positions (left, right), counts (not wrapped).
    silent : bool
        Set to stop sending anything (fault injection).
    loss, corrupt, truncate : float
        Probability that a datagram is dropped (either way), that one byte of an
        answer is flipped, that an answer is cut short.
    delay : float
        Answers leave this late, in s.
    """

    def __init__(
        self,
        rate: float = 20.0,
        wheels: Callable[[], tuple[tuple[float, float], tuple[float, float]]] | None = None,
        seed: int = 0,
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
        # A position-timed target: start time, duration, start positions, steps (counts, unwrapped).
        self._ramp: tuple[float, float, tuple[float, float], tuple[float, float]] | None = None
        self.silent = False
        self.loss = 0.0
        self.delay = 0.0
        self.corrupt = 0.0
        self.truncate = 0.0
        self.dropped = 0
        self._rng = random.Random(seed)
        self._outbox: list[tuple[float, int, bytes]] = []
        self._sent = 0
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
        raise_priority()  # a stand-in for the robot's own board, which the host's load does not make late
        last = time.monotonic()
        next_packet = last
        while self._running:
            try:
                datagram, address = self._sock.recvfrom(2048)
                now = time.monotonic()
                if self._rng.random() < self.loss:
                    self.dropped += 1
                    continue
                with self._lock:
                    self._client = address
                    for frame in self._parser.feed(datagram):
                        self.received.append((now, frame))
                        self._apply(frame)
            except TimeoutError:
                pass
            now = time.monotonic()
            left, right = self.commanded(now)
            with self._lock:
                self.positions = (
                    self.positions[0] + left * (now - last),
                    self.positions[1] + right * (now - last),
                )
            last = now
            if now >= next_packet and self._client is not None and not self.silent:
                self._queue(self._motor_packet(), now)
                next_packet = now + 1.0 / self._rate
            while self._outbox and self._outbox[0][0] <= now and self._client is not None:
                _, _, datagram = heapq.heappop(self._outbox)
                self._sock.sendto(datagram, self._client)

    def _queue(self, datagram: bytes, now: float) -> None:
        rng = self._rng
        if rng.random() < self.loss:
            self.dropped += 1
            return
        if rng.random() < self.corrupt:
            i = rng.randrange(len(datagram))
            datagram = datagram[:i] + bytes((datagram[i] ^ (1 << rng.randrange(8)),)) + datagram[i + 1 :]
        if rng.random() < self.truncate:
            datagram = datagram[: rng.randrange(1, len(datagram))]
        self._sent += 1
        heapq.heappush(self._outbox, (now + self.delay, self._sent, datagram))

    SERVO_GAIN = 10.0
    """Position loop gain of the fake board, in 1/s: wheel speed per count of position error
    (damping 0.7 with the simulated motors' 0.05 s lag)."""

    def _here(self) -> tuple[float, float]:
        if self._wheels is not None:
            self.positions = self._wheels()[0]
        return self.positions

    def commanded(self, now: float | None = None) -> tuple[float, float]:
        """Return what the wheels are told at `now`: the velocity, or the position servo's (counts/s).

        A position-timed target is followed as the board's trajectory planner
        and position PID would: the reference ramps linearly from where the
        wheel was to the target over the given time and then holds; the wheel
        speed is the ramp's plus `SERVO_GAIN` times the error.
        """
        ramp = self._ramp
        if ramp is None:
            return self.velocity
        t = now if now is not None else time.monotonic()
        start, duration, origin, steps = ramp
        share = min(1.0, (t - start) / duration)
        here = self._here()
        out = []
        for k in range(2):
            feed = steps[k] / duration if share < 1.0 else 0.0
            out.append(feed + self.SERVO_GAIN * (origin[k] + share * steps[k] - here[k]))
        return out[0], out[1]

    def _apply(self, frame: x80.Frame) -> None:
        if frame.did == x80.DID_VELOCITY_ALL and len(frame.data) >= 4:
            left, right = struct.unpack_from("<2h", frame.data, 0)
            self.velocity, self._ramp = (left, right), None
        elif frame.did == x80.DID_POSITION_ALL and len(frame.data) == 14:
            left, right = struct.unpack_from("<2h", frame.data, 0)
            (time_ms,) = struct.unpack_from("<H", frame.data, 12)
            here = self._here()
            steps = tuple(
                float(x80.encoder_delta(int(h) % x80.ENCODER_RANGE, t))
                for h, t in zip(here, (left, right), strict=True)
            )
            self.velocity = (0, 0)
            self._ramp = (time.monotonic(), time_ms / 1000.0, (here[0], here[1]), (steps[0], steps[1]))
        elif frame.did == x80.DID_ENABLE and frame.data[:1] == b"\x00":
            self.velocity, self._ramp = (0, 0), None

    def _motor_packet(self) -> bytes:
        if self._wheels is not None:
            (pos_left, pos_right), (speed_left, speed_right) = self._wheels()
            self.positions = (pos_left, pos_right)
            left, right = round(speed_left), round(speed_right)
        else:
            left, right = (round(v) for v in self.commanded())
        positions = [int(p) % x80.ENCODER_RANGE for p in self.positions]
        direction = (1 if left >= 0 else 0) | (2 if right >= 0 else 0)
        data = bytes(24) + struct.pack("<4H", positions[0], abs(left), positions[1], abs(right))
        return x80.encode_frame(x80.DID_MOTOR_SENSORS, data + bytes((direction,)), rid=x80.RID_HOST)
