"""The seed's bench on loopback: a fake X80Pro, Marvelmind and compass bridge around one simulated robot.

The fake X80Pro (UDP on 127.0.0.1) turns the velocity commands it receives
into the wheel commands of a simulated plant (`rlsdrive.sim`), which a thread
integrates in real time; a fake Marvelmind writes 0x0011 position packets and
a fake compass bridge writes ``H <heading_deg>`` lines to pseudo-terminals,
from the same plant. The real drivers (`X80DriveBase`, `MarvelmindSensor`,
`CompassBridge`) talk to them as to the lab's devices.
"""

from __future__ import annotations

import math
import os
import struct
import threading
import time

from rlsdrive.datatypes import Pose, WheelSpeeds
from rlsdrive.fakes.x80 import FakeX80
from rlsdrive.hw import marvelmind_protocol as mm
from rlsdrive.sim.robot import SimulatedRobot

__all__ = ["FakeBench"]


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
    """

    def __init__(
        self,
        surface: str = "cement",
        seed: int = 0,
        start: Pose | None = None,
        counts_per_rev: int = 756,
        invert_right: bool = True,
        position_rate: float = 16.0,
        heading_rate: float = 20.0,
    ) -> None:
        self.robot = SimulatedRobot(surface, seed, start=start or Pose(0.0, 0.0, 0.0), ideal=True)
        self.x80 = FakeX80(wheels=self._wheels)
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
        """The simulated robot's true pose."""
        with self._lock:
            return self.robot.true_pose()

    def __enter__(self) -> FakeBench:
        self._running = True
        self.x80.start()
        for target in (self._simulate, self._marvelmind, self._compass):
            thread = threading.Thread(target=target, daemon=True)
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
            left, right = self.x80.velocity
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
        while self._running:
            pose = self.pose()
            stamp += round(period * 1000)
            payload = struct.pack(
                "<I3iBBH2x", stamp, round(pose.x * 1000), round(pose.y * 1000), 0, 0x02, 1, 0
            )
            os.write(master, mm.encode_packet(mm.CODE_POSITION_MM, payload))
            time.sleep(period)

    def _compass(self) -> None:
        master = self._ptys[1][0]
        period = 1.0 / self._rates[1]
        while self._running:
            # Compass heading: clockwise from north; north is the world's +y here.
            heading = math.degrees(math.pi / 2 - self.pose().theta) % 360.0
            os.write(master, f"H {heading:.3f}\r\n".encode("ascii"))
            time.sleep(period)
