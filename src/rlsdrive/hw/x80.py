"""UDP drive base for the Dr Robot X80Pro (implements `rlsdrive.ports.DriveBase`).

A thin transport around `x80_protocol`: it is handed (or opens) one UDP
socket, says hello with the ACK packet, asks for the motor-sensor stream,
ACKs every motor-sensor packet as the vendor driver does, re-sends the
velocity command at `command_rate` (dithering between whole counts/s), and
stops on any error: zero velocity sent `stop_repeats` times, `stop_spacing`
apart, in `finally`. Facts marked [L] in the hardware notes (wheel signs) are
settings.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType

from rlsdrive.datatypes import DriveCommand
from rlsdrive.dither import CountDither
from rlsdrive.hw import x80_protocol as x80

__all__ = ["HaltedError", "LinkLostError", "X80DriveBase", "X80Settings"]


class LinkLostError(RuntimeError):
    """The robot stopped answering (no datagram within the link timeout)."""


class HaltedError(RuntimeError):
    """The drive base was halted (by a watchdog, a signal, an operator) and is latched."""


@dataclass(frozen=True, slots=True)
class X80Settings:
    """Where the robot is and how its wheels are wired.

    Attributes
    ----------
    host, port : str, int
        The robot's WiFi module (factory default 192.168.0.201:10001).
    counts_per_rev : int
        Encoder counts per wheel revolution.
    invert_left, invert_right : bool
        Negate a wheel's command: the motors are mounted mirror-image, which
        one needs it must be checked on the robot.
    command_rate : float
        Velocity commands per second while driving, in Hz (<= 20).
    link_timeout : float
        No datagram from the robot for this long (s) means the link is lost.
    stop_repeats, stop_spacing : int, float
        A stop is zero velocity sent this many times, this far apart (s).
    settle_timeout : float
        After a drive, wait at most this long (s) for both encoders to report
        zero speed, so the pose is measured on a stopped robot, as the seed did.
    dwell : float
        Then stand still this long (s), for the sensors' latency.
    """

    host: str = "192.168.0.201"
    port: int = 10001
    counts_per_rev: int = 756
    invert_left: bool = False
    invert_right: bool = True
    command_rate: float = 20.0
    link_timeout: float = 1.0
    stop_repeats: int = 3
    stop_spacing: float = 0.02
    settle_timeout: float = 1.0
    dwell: float = 0.15

    def __post_init__(self) -> None:
        if not 0.0 < self.command_rate <= 50.0:
            raise ValueError(f"command_rate must be in (0, 50] Hz, got {self.command_rate!r}")
        if self.stop_repeats < 1 or not 0.0 <= self.stop_spacing <= 0.05:
            raise ValueError("stop_repeats must be >= 1 and stop_spacing within [0, 0.05] s")


class X80DriveBase:
    """Drive the X80Pro's wheels over UDP.

    Parameters
    ----------
    settings : X80Settings
        Address, signs, rates.
    sock : socket.socket, optional
        A UDP socket to use (tests pass one); by default one is opened and
        bound to an ephemeral local port.
    clock, sleep : callables
        Time source and sleep, injectable.
    """

    def __init__(
        self,
        settings: X80Settings | None = None,
        sock: socket.socket | None = None,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.settings = settings or X80Settings()
        self._sock = sock or socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._own_socket = sock is None
        self._clock = clock
        self._sleep = sleep
        self._parser = x80.FrameParser()
        self._remote = (self.settings.host, self.settings.port)
        self.last_sensors: x80.MotorSensors | None = None
        self.last_heard = -math.inf
        self.send_errors = 0
        self.halted: str | None = None
        self.link_lost_at: float | None = None
        self._lock = threading.Lock()

    def open(self) -> None:
        """Say hello, ask for the motor-sensor stream, and wait for the first packet."""
        if self._own_socket:
            self._sock.bind(("", 0))
        self._sock.setblocking(False)
        self._send(x80.ACK)
        self._send(x80.sensor_stream(x80.DID_MOTOR_SENSORS, 1))
        deadline = self._clock() + self.settings.link_timeout
        while self.last_sensors is None:
            self.poll()
            if self._clock() > deadline:
                raise LinkLostError(
                    f"no motor-sensor packet from {self._remote} within {self.settings.link_timeout} s"
                )
            self._sleep(0.005)
        self.stop()

    def poll(self) -> None:
        """Read what arrived; ACK motor-sensor and system packets."""
        while True:
            try:
                datagram = self._sock.recv(2048)
            except (BlockingIOError, InterruptedError):
                return
            self.last_heard = self._clock()
            for frame in self._parser.feed(datagram):
                if frame.did == x80.DID_MOTOR_SENSORS:
                    self.last_sensors = x80.decode_motor_sensors(frame.data)
                    self._send(x80.ACK)
                elif frame.did == x80.DID_SYSTEM and frame.data[:1] in (b"\x01", b"\x02", b"\x03"):
                    self._send(x80.ACK)

    def counts(self, right: float, left: float) -> tuple[float, float]:
        """Wheel speeds (rad/s) as signed counts/s (right, left) for the board."""
        scale = self.settings.counts_per_rev / (2.0 * math.pi)
        return (
            (-1.0 if self.settings.invert_right else 1.0) * right * scale,
            (-1.0 if self.settings.invert_left else 1.0) * left * scale,
        )

    def drive(self, command: DriveCommand) -> None:
        """Hold the wheel speeds for the duration, then stop; stops on any error."""
        right, left = self.counts(command.wheels.right, command.wheels.left)
        dither_right, dither_left = CountDither(right), CountDither(left)
        period = 1.0 / self.settings.command_rate
        start = self._clock()
        try:
            while True:
                now = self._clock()
                if now - start >= command.duration:
                    break
                self.poll()
                if now - self.last_heard > self.settings.link_timeout:
                    self.link_lost_at = now
                    raise LinkLostError(f"no datagram from {self._remote} for {now - self.last_heard:.2f} s")
                with self._lock:
                    # Checked under the lock: once halted, no motion command can follow the stops.
                    if self.halted is not None:
                        raise HaltedError(f"halted: {self.halted}")
                    self._send(x80.velocity_all(dither_left.next(1), dither_right.next(1)))
                self._sleep(max(0.0, min(period, start + command.duration - self._clock())))
        finally:
            self.stop()
        self._settle()

    def _settle(self) -> None:
        deadline = self._clock() + self.settings.settle_timeout
        while self._clock() < deadline:
            self.poll()
            if self.last_sensors is not None and self.last_sensors.speeds == (0, 0):
                break
            self._sleep(0.01)
        self._sleep(self.settings.dwell)

    def halt(self, reason: str) -> None:
        """Stop now and latch: every later `drive` raises `HaltedError` until `rearm`."""
        with self._lock:
            self.halted = self.halted or reason
            self.stop()

    def rearm(self) -> None:
        """Clear the latch (an explicit operator decision)."""
        with self._lock:
            self.halted = None

    def stop(self) -> None:
        """Zero velocity on both wheels, sent `stop_repeats` times `stop_spacing` apart."""
        for k in range(self.settings.stop_repeats):
            if k:
                self._sleep(self.settings.stop_spacing)
            self._send(x80.velocity_all(0, 0))

    def close(self) -> None:
        """Stop, suspend both drive channels, close the socket (if ours)."""
        try:
            self.stop()
            self._send(x80.enable_channel(x80.LEFT, False))
            self._send(x80.enable_channel(x80.RIGHT, False))
        finally:
            if self._own_socket:
                self._sock.close()

    def __enter__(self) -> X80DriveBase:
        self.open()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, trace: TracebackType | None
    ) -> None:
        self.close()

    def _send(self, packet: bytes) -> None:
        try:
            self._sock.sendto(packet, self._remote)
        except OSError:
            # A send that fails must not keep us from sending the next stop: count it.
            self.send_errors += 1
