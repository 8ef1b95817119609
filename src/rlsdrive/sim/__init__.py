"""The simulated X80Pro and its floors: a physical plant that stands in for the lab."""

from rlsdrive.sim.models import (
    SENSORS,
    X80_PHYSICS,
    RobotPhysics,
    SensorModel,
    Surface,
    get_surface,
    surface_names,
    surfaces,
)
from rlsdrive.sim.robot import SimulatedRobot

__all__ = [
    "SENSORS",
    "X80_PHYSICS",
    "RobotPhysics",
    "SensorModel",
    "SimulatedRobot",
    "Surface",
    "get_surface",
    "surface_names",
    "surfaces",
]
