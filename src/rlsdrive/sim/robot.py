"""`SimulatedRobot`: a drive base, a pose sensor and a truth source in one object."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from rlsdrive.datatypes import DriveCommand, Pose
from rlsdrive.sim.floor import FloorField
from rlsdrive.sim.models import (
    SENSORS,
    X80_PHYSICS,
    RobotPhysics,
    SensorModel,
    Surface,
    get_surface,
)
from rlsdrive.sim.plant import Plant
from rlsdrive.sim.sensors import Compass, PositioningSystem

__all__ = ["SimulatedRobot"]


class SimulatedRobot:
    """An X80Pro on a simulated floor, with a positioning system and a compass.

    Implements `rlsdrive.ports.DriveBase`, `PoseSensor` and `TruthSource`.
    The same seed gives the same run, bit for bit.

    Parameters
    ----------
    surface : str or Surface
        A preset name (``carpet``, ``cement``, ``plywood``, ``ice``, ``sand``) or a `Surface`.
    seed : int
        Seeds the floor's irregularities, the compass bias and all sensor noise.
    physics : RobotPhysics
        The real robot (default: the simulated X80Pro).
    sensors : SensorModel
        Sensor characteristics (default: Marvelmind and HMC5883L).
    start : Pose
        True start pose.
    step : float
        Integration step, in s.
    dwell : float
        Time the robot stands still after each stop before it is measured, in s.
    ideal : bool
        Switch off the floor's irregularities and all sensor noise, bias and
        latency; systematic effects (radii, loads, slip, motors) stay.
    """

    def __init__(
        self,
        surface: str | Surface = "carpet",
        seed: int = 0,
        *,
        physics: RobotPhysics = X80_PHYSICS,
        sensors: SensorModel = SENSORS,
        start: Pose | None = None,
        step: float = 0.005,
        dwell: float = 0.15,
        ideal: bool = False,
    ) -> None:
        if not (dwell >= 0.0 and math.isfinite(dwell)):
            raise ValueError(f"dwell must be >= 0, got {dwell!r} s")
        self.surface = get_surface(surface)
        self.seed = seed
        self.physics = physics
        if ideal:
            sensors = replace(
                sensors,
                position_noise=0.0,
                position_bias=0.0,
                position_latency=0.0,
                heading_noise=0.0,
                heading_bias=0.0,
                heading_deviation=0.0,
            )
        self.sensors = sensors
        floor_rng, position_rng, heading_rng = (
            np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3)
        )
        floor = None if ideal else FloorField(self.surface.correlation_length, floor_rng)
        self.plant = Plant(physics, self.surface, floor, start or Pose(0.0, 0.0, 0.0), step)
        self._dwell = dwell
        self._position = PositioningSystem(self.plant, sensors, position_rng)
        self._compass = Compass(self.plant, sensors, heading_rng)

    def drive(self, command: DriveCommand) -> None:
        """Hold the wheel speeds for the duration, stop, and stand still for `dwell` s."""
        self.plant.hold(command.wheels, command.duration)
        self.stop()

    def stop(self) -> None:
        """Stop the wheels and wait until the robot is at rest."""
        if not self.plant.at_rest:
            self.plant.stop()
            self.plant.wait(self._dwell)

    def read_pose(self) -> Pose:
        """Measured pose: positioning-system position and compass heading."""
        x, y = self._position.read()
        return Pose(x, y, self._compass.read())

    def true_pose(self) -> Pose:
        """True pose now."""
        return self.plant.pose

    def clock(self) -> float:
        """Simulated time, in s."""
        return self.plant.time

    def place(self, pose: Pose) -> None:
        """Put the stopped robot at `pose` (an operator carrying it back)."""
        self.plant.place(pose)
        self.plant.wait(self._dwell)

    @property
    def trajectory(self) -> tuple[list[float], list[float], list[float], list[float]]:
        """The true trajectory so far: times (s), x (m), y (m), theta (rad)."""
        p = self.plant
        return p.times, p.xs, p.ys, p.thetas
