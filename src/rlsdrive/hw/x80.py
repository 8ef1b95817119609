"""UDP drive base for the Dr Robot X80Pro (implements `rlsdrive.ports.DriveBase`).

A thin transport around `x80_protocol` (the codec) and `x80_plan` (what to
send when): it is handed (or opens) one UDP
socket, says hello with the ACK packet, asks for the motor-sensor stream,
ACKs every motor-sensor packet as the vendor driver does, re-sends the
wheel command at `command_rate`, and stops on any error: zero velocity sent
`stop_repeats` times at once and `stop_followups` times more, `stop_spacing`
apart, in `finally`. Facts marked [L] in
the hardware notes (wheel signs, how the board follows position targets) are
settings.

Two command modes (`X80Settings.command_mode`):

``"position"`` (default)
    Every tick sends an all-channel *position-timed* command: the encoder
    target where the wheel must be `position_horizon` seconds later, to be
    reached in that time (the board ramps to it and holds it). The motion
    bounds itself: if the host, the WiFi or this program dies, the robot
    stops within one horizon (0.25 s, 5 cm at 0.2 m/s). The targets follow
    one exact plan from the encoders at the drive's start, so whole counts
    never accumulate an error.
``"velocity"``
    Every tick re-sends the all-channel velocity, dithered between whole
    counts/s to the wanted mean (as Dr Robot's own ROS node drives it). A
    velocity target persists on the board: if the host dies, the robot
    drives on until its battery or an e-stop stops it.
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time
from collections.abc import Callable
from types import TracebackType

from rlsdrive.datatypes import DriveCommand, EncoderReading, WheelSpeeds
from rlsdrive.hw import x80_protocol as x80
from rlsdrive.hw.x80_plan import next_beat, position_ticks, velocity_ticks
from rlsdrive.hw.x80_settings import X80Settings
from rlsdrive.ports import HaltedError
from rlsdrive.realtime import raise_priority

__all__ = ["HaltedError", "LinkLostError", "X80DriveBase"]

_LOG = logging.getLogger(__name__)


class LinkLostError(RuntimeError):
    """The robot stopped answering (no datagram within the link timeout)."""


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
        self._counted = (0, 0)  # (left, right) encoder counts since the first packet, unwrapped
        self._counted_at = 0.0
        self.last_heard = -math.inf
        self.send_errors = 0
        self.stream_overruns = 0
        self.stream_realtime = False
        """Whether the OS gave the stream's thread real-time priority (`rlsdrive.realtime`)."""
        """Re-send beats of a stream missed by a whole period (each sent late, at once)."""
        self.packets = 0
        self.halted: str | None = None
        self.link_lost_at: float | None = None
        self._lock = threading.RLock()  # halt() stops under it
        self._stream: Callable[[float], bytes] | None = None  # set_wheels' dithered re-sends
        self._streamer: threading.Thread | None = None
        self._stream_error: str | None = None
        self._rx_lock = threading.Lock()  # the watchdog polls too, from its thread

    def open(self) -> None:
        """Say hello, ask for the motor-sensor stream, and wait for the first packet."""
        if self._own_socket:
            self._sock.bind(("", 0))
        self._sock.setblocking(False)
        self._send(x80.ACK)
        self._send(x80.sensor_stream(x80.DID_MOTOR_SENSORS, 1))
        if self.settings.command_mode == "position":
            for channel in (x80.LEFT, x80.RIGHT):
                self._send(x80.sensor_usage(channel, 2))  # quadrature encoder
                self._send(x80.control_mode(channel, 1))  # closed-loop position
                if self.settings.position_pid is not None:
                    self._send(x80.position_pid(channel, *self.settings.position_pid))
        deadline = self._clock() + self.settings.link_timeout
        while self.last_sensors is None:
            self.poll()
            if self._clock() > deadline:
                raise LinkLostError(
                    f"no motor-sensor packet from {self._remote} within {self.settings.link_timeout} s"
                )
            self._sleep(0.005)
        _LOG.debug(
            "X80 at %s: motor-sensor stream open (%s commands)", self._remote, self.settings.command_mode
        )
        self.stop()

    def poll(self) -> None:
        """Read what arrived; ACK motor-sensor and system packets (thread-safe)."""
        with self._rx_lock:
            while True:
                try:
                    datagram = self._sock.recv(2048)
                except (BlockingIOError, InterruptedError):
                    return
                except OSError:
                    return  # closed under us; the link check will tell
                self.last_heard = self._clock()
                for frame in self._parser.feed(datagram):
                    if frame.did == x80.DID_MOTOR_SENSORS:
                        self.packets += 1
                        sensors = x80.decode_motor_sensors(frame.data)
                        if self.last_sensors is not None:
                            old, new = self.last_sensors.positions, sensors.positions
                            self._counted = (
                                self._counted[0] + x80.encoder_delta(old[0], new[0]),
                                self._counted[1] + x80.encoder_delta(old[1], new[1]),
                            )
                        self.last_sensors, self._counted_at = sensors, self.last_heard
                        self._send(x80.ACK)
                    elif frame.did == x80.DID_SYSTEM and frame.data[:1] in (b"\x01", b"\x02", b"\x03"):
                        self._send(x80.ACK)

    def read_encoders(self) -> EncoderReading:
        """Return the wheels' rotation since the first motor-sensor packet, in rad (the `WheelOdometry` port).

        Counted from the packets' 15-bit positions across their wrap, signed as the wheels' own
        directions (`invert_left`, `invert_right`); timed at the packet's reception.
        """
        self.poll()
        if self.last_sensors is None:
            raise LinkLostError("no encoder positions yet: open() the drive base first")
        per_count = 2.0 * math.pi / self.settings.counts_per_rev
        left = (-1.0 if self.settings.invert_left else 1.0) * self._counted[0] * per_count
        right = (-1.0 if self.settings.invert_right else 1.0) * self._counted[1] * per_count
        return EncoderReading(right, left, self._counted_at)

    @property
    def rejected_bytes(self) -> int:
        """Bytes the frame parser threw away (corrupt or truncated frames, noise)."""
        return self._parser.rejected

    def counts(self, right: float, left: float) -> tuple[float, float]:
        """Wheel speeds (rad/s) as signed counts/s (right, left) for the board."""
        scale = self.settings.counts_per_rev / (2.0 * math.pi)
        return (
            (-1.0 if self.settings.invert_right else 1.0) * right * scale,
            (-1.0 if self.settings.invert_left else 1.0) * left * scale,
        )

    def _position_ticks(self, right: float, left: float, duration: float) -> Callable[[float], bytes]:
        self.poll()
        if self.last_sensors is None:
            raise LinkLostError("no encoder positions yet: open() the drive base first")
        s = self.settings
        return position_ticks(
            self.last_sensors.positions, right, left, duration, s.position_horizon, s.position_ramp
        )

    def drive(self, command: DriveCommand) -> None:
        """Drive the wheel speeds for the duration, then stop; stops on any error.

        In position mode a drive that ran its course ends on its final
        position target, which the board holds; any error ends it with the
        zero-velocity stops, in both modes.
        """
        self._play(command, self.settings.command_mode == "position", keep_going=False)
        self._settle()

    def hold(self, command: DriveCommand) -> None:
        """Send the wheel speeds for the duration and return with the wheels turning (`ports.SteeredDrive`).

        Velocity commands in either mode (a slice of a steered leg has no
        position target of its own); any error stops the wheels.
        """
        self._play(command, False, keep_going=True)

    def come_to_rest(self) -> None:
        """Stop, then wait until the encoders report the wheels still and the dwell has passed."""
        self.stop()
        self._settle()

    def _play(self, command: DriveCommand, position: bool, keep_going: bool) -> None:
        with self._lock:
            self._stream = None  # a timed command replaces a stream: one sender at a time
        right, left = self.counts(command.wheels.right, command.wheels.left)
        period = 1.0 / self.settings.command_rate
        start = self._clock()
        tick = (
            self._position_ticks(right, left, command.duration) if position else velocity_ticks(right, left)
        )
        completed = False
        beat = start  # the schedule's beats, 1 / command_rate apart from the start (as `_resend`'s)
        try:
            while True:
                now = self._clock()
                if now - start >= command.duration:
                    break
                self.poll()
                if now - self.last_heard > self.settings.link_timeout:
                    self.link_lost_at = now
                    _LOG.warning(
                        "X80 at %s: no datagram for %.2f s, link lost", self._remote, now - self.last_heard
                    )
                    raise LinkLostError(f"no datagram from {self._remote} for {now - self.last_heard:.2f} s")
                with self._lock:
                    # Checked under the lock: once halted, no motion command can follow the stops.
                    if self.halted is not None:
                        raise HaltedError(f"halted: {self.halted}")
                    self._send(tick(now - start))
                beat, _ = next_beat(beat, period, now)
                self._sleep(max(0.0, min(beat, start + command.duration) - self._clock()))
            completed = True
        finally:
            if not completed:
                self.stop()
            elif position:
                with self._lock:
                    if self.halted is None:
                        self._send(tick(command.duration))  # the end of the plan, held by the board
            elif not keep_going:
                self.stop()
            # else: the next slice follows at once; the board holds the last speeds meanwhile

    def _settle(self) -> None:
        deadline = self._clock() + self.settings.settle_timeout
        while self._clock() < deadline:
            self.poll()
            if (
                self.last_sensors is not None
                and max(map(abs, self.last_sensors.speeds)) <= self.settings.settle_speed
            ):
                break
            self._sleep(0.01)
        self._sleep(self.settings.dwell)

    def set_wheels(self, wheels: WheelSpeeds) -> None:
        """Stream `wheels` (rad/s): sent now, then re-sent by a thread every 1 / `command_rate` s,
        dithered in whole counts as `hold` does, until the next call or `stop` (`ports.VelocityDrive`).

        The thread stops the wheels itself when the link falls silent for `link_timeout` s; the
        next call then raises `LinkLostError`. Halted, it raises `HaltedError`.
        """
        right, left = self.counts(wheels.right, wheels.left)
        with self._lock:
            if self.halted is not None:
                raise HaltedError(f"halted: {self.halted}")
            if self._stream_error is not None:
                error, self._stream_error = self._stream_error, None
                raise LinkLostError(error)
            self._stream = velocity_ticks(right, left)
            self._send(self._stream(0.0))
            if self._streamer is None:  # the thread clears it, under this lock, as it ends
                self._streamer = threading.Thread(target=self._resend, name="x80-stream", daemon=True)
                self._streamer.start()

    def _resend(self) -> None:
        """Return the stream's thread: re-send the held speeds until `stop`, a halt, or a silent link.

        On a fixed-rate schedule (beat k at t0 + k / `command_rate`), as ros2_control's loop keeps
        one: a late wake-up shortens the next wait instead of pushing every later beat back, and a
        beat missed by a whole period is sent at once and counted in `stream_overruns`, never made
        up in a burst. The thread asks for real-time priority (`rlsdrive.realtime`).
        """
        self.stream_realtime = raise_priority()
        period = 1.0 / self.settings.command_rate
        deadline = self._clock() + period
        while True:
            delay = deadline - self._clock()
            if delay > 0.0:
                time.sleep(delay)
            self.poll()
            now = self._clock()
            with self._lock:
                if self._stream is None or self.halted is not None:
                    self._streamer = None
                    return
                if now - self.last_heard > self.settings.link_timeout:
                    self.link_lost_at = now
                    self._stream_error = f"no datagram from {self._remote} for {now - self.last_heard:.2f} s"
                    self.stop()
                    self._streamer = None
                    return
                self._send(self._stream(0.0))
            deadline, missed = next_beat(deadline, period, now)
            self.stream_overruns += missed

    def halt(self, reason: str) -> None:
        """Stop now and latch: every later `drive` raises `HaltedError` until `rearm`."""
        with self._lock:
            if self.halted is None:
                _LOG.warning("X80 at %s: halted (%s)", self._remote, reason)
            self.halted = self.halted or reason
            self.stop()

    def rearm(self) -> None:
        """Clear the latch (an explicit operator decision)."""
        with self._lock:
            self.halted = None

    def stop(self) -> None:
        """Zero velocity on both wheels: `stop_repeats` datagrams at once, then `stop_followups`
        more, `stop_spacing` apart (against a burst of losses)."""
        with self._lock:
            self._stream = None  # the stream's thread ends at its next beat, sending nothing more
        stop = x80.velocity_all(0, 0)
        for _ in range(self.settings.stop_repeats):
            self._send(stop)
        for _ in range(self.settings.stop_followups):
            self._sleep(self.settings.stop_spacing)
            self._send(stop)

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
