"""The simulated X80Pro and its floors: a physical plant that stands in for the lab."""

from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.robot_physics import X80_PHYSICS, RobotPhysics
from rlsdrive.sim.sensor_models import SENSORS, SensorModel
from rlsdrive.sim.surface import Surface
from rlsdrive.sim.surface_presets import get_surface, surface_names, surfaces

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
