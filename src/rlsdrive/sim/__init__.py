"""The simulated X80Pro and its floors: a physical plant that stands in for the lab."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.sim.robot import SimulatedRobot as SimulatedRobot
    from rlsdrive.sim.robot_physics import X80_PHYSICS as X80_PHYSICS
    from rlsdrive.sim.robot_physics import RobotPhysics as RobotPhysics
    from rlsdrive.sim.sensor_models import SENSORS as SENSORS
    from rlsdrive.sim.sensor_models import SensorModel as SensorModel
    from rlsdrive.sim.surface import Surface as Surface
    from rlsdrive.sim.surface_presets import get_surface as get_surface
    from rlsdrive.sim.surface_presets import surface_names as surface_names
    from rlsdrive.sim.surface_presets import surfaces as surfaces

__all__, __getattr__, __dir__ = exports(__name__, __file__)
