"""The thesis's bench on loopback: a fake X80Pro, Marvelmind and compass bridge around one simulated robot.

The fake X80Pro (UDP on 127.0.0.1) turns the velocity commands it receives
into the wheel commands of a simulated plant (`rlsdrive.sim`), which a thread
integrates in real time; a fake Marvelmind writes 0x0011 position packets and
a fake compass bridge writes ``H <heading_deg>`` lines to pseudo-terminals,
from the same plant. The real drivers (`X80DriveBase`, `MarvelmindSensor`,
`CompassBridge`) talk to them as to the lab's devices.

Each device's thread asks for real-time priority (`rlsdrive.realtime`), as a
device with a processor of its own is not made late by the host's load.
The sensors add Gaussian noise to the true pose. Faults, settable while it
runs: on the X80Pro, those of `FakeX80`; on each sensor (`position_fault`,
`compass_fault`), ``"silent"`` (nothing more is written), ``"frozen"`` (the
last message over and over: the same time stamp for the Marvelmind),
``"corrupt"`` (one byte flipped in a share `corrupt_rate` of the messages,
and line noise after them) and ``"jump"`` (positions 5 m off, headings 90 degrees off: an
implausible reading).
"""

from __future__ import annotations

import math
import os
import random
import struct
import threading
import time
from collections.abc import Callable

from rlsdrive.datatypes import KinematicParams, Pose, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import marvelmind_protocol as mm
from rlsdrive.realtime import raise_priority
from rlsdrive.sim.robot import SimulatedRobot

__all__ = ["FakeBench"]


def _as_device(loop: Callable[[], None]) -> Callable[[], None]:
    """`loop`, run with real-time priority where the OS grants it (`rlsdrive.realtime`): a fake stands in
    for a device with a processor of its own, which the host's load does not make late."""

    def device() -> None:
        raise_priority()
        loop()

    return device


class FakeBench:
    """Start with ``with FakeBench(...) as bench:``; connect the drivers to
    ``bench.x80.port``, ``bench.marvelmind_device`` and ``bench.compass_device``.

    Parameters
    ----------
    surface : str
        Simulated floor.
    seed : int
        Seed of the simulated robot.
    start : Pose
        True start pose.
    counts_per_rev : int
        Encoder counts per wheel revolution (the fake's unit conversion).
    invert_right : bool
        The fake robot's right motor is mirrored (as the driver's default).
    position_rate, heading_rate : float
        Rates of the fake sensors, in Hz.
    position_noise, heading_noise : float
        Standard deviations of the sensors' noise, in m and rad.
    compass_lines : str
        ``"H"``: the bridge sends headings; ``"M"``: raw HMC5883L counts (gain 1)
        of a 0.25 gauss horizontal field shifted by `hard_iron` (gauss).
    """

    FAULTS = (None, "silent", "frozen", "corrupt", "jump")

    def __init__(
        self,
        surface: str = "cement",
        seed: int = 0,
        start: Pose | None = None,
        counts_per_rev: int = 756,
        invert_right: bool = True,
        position_rate: float = 16.0,
        heading_rate: float = 20.0,
        position_noise: float = 0.01,
        heading_noise: float = math.radians(0.5),
        compass_lines: str = "H",
        hard_iron: tuple[float, float] = (0.06, -0.04),
    ) -> None:
        if compass_lines not in ("H", "M"):
            raise ValueError(f"compass_lines must be 'H' or 'M', got {compass_lines!r}")
        self._compass_lines = compass_lines
        self.hard_iron = hard_iron
        self.surface = surface
        self.seed = seed
        self.robot = SimulatedRobot(surface, seed, start=start or Pose(0.0, 0.0, 0.0))
        self.x80 = FakeX80(wheels=self._wheels, seed=seed)
        self.position_fault: str | None = None
        self.compass_fault: str | None = None
        self._noise = (position_noise, heading_noise)
        self.corrupt_rate = 0.125
        self.corrupted = {"position": 0, "compass": 0}  # messages written corrupted
        # One generator per writer thread: what each writes does not depend on the other's timing.
        self._rngs = {"position": random.Random(seed), "compass": random.Random(seed + 1)}
        self._counts = [0.0, 0.0]  # left, right wheel angle in counts
        self._scale = 2.0 * math.pi / counts_per_rev
        self._right_sign = -1.0 if invert_right else 1.0
        self._rates = (position_rate, heading_rate)
        self._running = False
        self._lock = threading.Lock()
        self._threads: list[threading.Thread] = []
        self._ptys = [os.openpty(), os.openpty()]
        self.marvelmind_device = os.ttyname(self._ptys[0][1])
        self.compass_device = os.ttyname(self._ptys[1][1])

    def _wheels(self) -> tuple[tuple[float, float], tuple[float, float]]:
        with self._lock:
            w = self.robot.plant.wheel_speeds
            speeds = (w.left / self._scale, self._right_sign * w.right / self._scale)
            return (self._counts[0], self._counts[1]), speeds

    def pose(self) -> Pose:
        """Return the simulated robot's true pose."""
        with self._lock:
            return self.robot.true_pose()

    def true_pose(self) -> Pose:
        """Return the simulated robot's true pose (the `TruthSource` port)."""
        return self.pose()

    def true_params(self) -> KinematicParams:
        """Return the simulated robot's true kinematic parameters where it stands (the `TruthSource` port)."""
        with self._lock:
            return self.robot.true_params()

    def place(self, pose: Pose) -> None:
        """Carry the robot to `pose` (lifted, its wheels spin down; carried, they do not turn)."""
        with self._lock:
            plant = self.robot.plant
            for _ in range(400):
                if plant.at_rest:
                    break
                plant.step(WheelSpeeds(0.0, 0.0), 0.005)
            plant.place(pose)

    def _faulty(
        self, fault: str | None, message: bytes, last: bytes | None, rng: random.Random, stream: str
    ) -> bytes | None:
        """Return the message a sensor with `fault` writes instead of `message` (None: nothing)."""
        if fault not in self.FAULTS:
            raise ValueError(f"unknown sensor fault {fault!r}")
        if fault == "silent":
            return None
        if fault == "frozen":
            return last if last is not None else message
        if fault == "corrupt" and rng.random() < self.corrupt_rate:
            self.corrupted[stream] += 1
            i = rng.randrange(len(message))
            noise = bytes(rng.randrange(256) for _ in range(3))
            return message[:i] + bytes((message[i] ^ 0x10,)) + message[i + 1 :] + noise
        return message

    def __enter__(self) -> FakeBench:
        self._running = True
        self.x80.start()
        for target in (self._simulate, self._marvelmind, self._compass):
            thread = threading.Thread(target=_as_device(target), daemon=True)
            thread.start()
            self._threads.append(thread)
        return self

    def __exit__(self, *_: object) -> None:
        self._running = False
        for thread in self._threads:
            thread.join(timeout=1.0)
        self.x80.close()
        for master, slave in self._ptys:
            os.close(master)
            os.close(slave)

    def _simulate(self) -> None:
        last = time.monotonic()
        while self._running:
            time.sleep(0.005)
            now = time.monotonic()
            left, right = self.x80.commanded(now)
            wheels = WheelSpeeds(self._right_sign * right * self._scale, left * self._scale)
            with self._lock:
                self.robot.plant.step(wheels, now - last)
                w = self.robot.plant.wheel_speeds
                self._counts[0] += w.left / self._scale * (now - last)
                self._counts[1] += self._right_sign * w.right / self._scale * (now - last)
            last = now

    def _marvelmind(self) -> None:
        master = self._ptys[0][0]
        period = 1.0 / self._rates[0]
        stamp = 0
        last: bytes | None = None
        rng = self._rngs["position"]
        while self._running:
            pose = self.pose()
            offset = 5.0 if self.position_fault == "jump" else 0.0
            x = pose.x + offset + rng.gauss(0.0, self._noise[0])
            y = pose.y + rng.gauss(0.0, self._noise[0])
            stamp += round(period * 1000)
            payload = struct.pack("<I3iBBH2x", stamp, round(x * 1000), round(y * 1000), 0, 0x02, 1, 0)
            packet = mm.encode_packet(mm.CODE_POSITION_MM, payload)
            message = self._faulty(self.position_fault, packet, last, rng, "position")
            if message is not None:
                os.write(master, message)
                last = message if self.position_fault != "corrupt" else last
            time.sleep(period)

    def _compass(self) -> None:
        master = self._ptys[1][0]
        period = 1.0 / self._rates[1]
        last: bytes | None = None
        rng = self._rngs["compass"]
        while self._running:
            # Compass heading: clockwise from north; north is the world's +y here.
            theta = self.pose().theta + rng.gauss(0.0, self._noise[1])
            heading = math.degrees(math.pi / 2 - theta) % 360.0
            if self.compass_fault == "jump":
                heading = (heading + 90.0) % 360.0
            line = f"H {heading:.3f}"
            if self._compass_lines == "M":
                # heading = atan2(Y, X): the field seen by the part, plus the hard iron, in counts.
                lsb = 1090
                x = round((0.25 * math.cos(math.radians(heading)) + self.hard_iron[0]) * lsb)
                y = round((0.25 * math.sin(math.radians(heading)) + self.hard_iron[1]) * lsb)
                line = f"M {x} {-200} {y}"
            message = self._faulty(self.compass_fault, f"{line}\r\n".encode("ascii"), last, rng, "compass")
            if message is not None:
                os.write(master, message)
                last = message if self.compass_fault != "corrupt" else last
            time.sleep(period)
