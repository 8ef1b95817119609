"""The simulated positioning system's and compass's error models, and their presets.

The devices that draw these errors are in `rlsdrive.sim.sensors`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType
from typing import Any

from rlsdrive import checks

__all__ = ["DROPOUT_SENSORS", "SENSORS", "SENSOR_MODELS", "WHITE_SENSORS", "SensorModel"]


@dataclass(frozen=True, slots=True)
class SensorModel:
    """Indoor positioning system and compass.

    Attributes
    ----------
    position_noise : float
        Standard deviation of the white jitter of each position coordinate, in m.
    position_bias : float
        Standard deviation of each coordinate's smooth, position-dependent
        error (beacon geometry, speed of sound), in m.
    position_bias_length : float
        Length scale over which that error changes, in m.
    position_rate : float
        Update rate of the positioning system, in Hz.
    position_latency : float
        Age of a position sample when it becomes readable, in s.
    heading_noise : float
        Standard deviation of a compass reading, in rad.
    heading_bias : float
        Standard deviation of the compass's constant bias, drawn once per run, in rad.
    heading_deviation : float
        Amplitude of the compass's heading-dependent deviation (soft/hard-iron
        residual, one cycle per turn), in rad; its phase is drawn once per run.
    heading_rate : float
        Update rate of the compass, in Hz.
    dropouts : tuple of (x_min, y_min, x_max, y_max)
        Rectangles of the floor, in m, where the beacons cannot see the robot:
        no new position arrives while it is inside, the last one stays
        readable (stale), as a hedgehog behind a shelf.
    """

    position_noise: float
    position_bias: float
    position_bias_length: float
    position_rate: float
    position_latency: float
    heading_noise: float
    heading_bias: float
    heading_deviation: float
    heading_rate: float
    dropouts: tuple[tuple[float, float, float, float], ...] = ()

    def __post_init__(self) -> None:
        checks.number_fields(self, ("position_rate", "heading_rate", "position_bias_length"))
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, float | int):
                checks.non_negative("SensorModel", f.name, value)
        for zone in self.dropouts:
            if len(zone) != 4 or not (zone[0] < zone[2] and zone[1] < zone[3]):
                raise ValueError(
                    f"SensorModel.dropouts: a zone is (x_min, y_min, x_max, y_max), got {zone!r}"
                )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (the dropout zones as lists), as a run record's header keeps them."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        data["dropouts"] = [list(zone) for zone in self.dropouts]
        return data

    def scaled(self, scale: float) -> SensorModel:
        """Return these sensors with every error (jitter, smooth field, bias, deviation) times `scale`."""
        return replace(
            self,
            position_noise=self.position_noise * scale,
            position_bias=self.position_bias * scale,
            heading_noise=self.heading_noise * scale,
            heading_bias=self.heading_bias * scale,
            heading_deviation=self.heading_deviation * scale,
        )

    def sees(self, x: float, y: float) -> bool:
        """Whether the positioning system sees a robot at (x, y), in m (outside every dropout zone)."""
        return not any(x0 <= x <= x1 and y0 <= y <= y1 for x0, y0, x1, y1 in self.dropouts)


SENSORS = SensorModel(
    position_noise=0.003,
    position_bias=0.01,
    position_bias_length=1.0,
    position_rate=16.0,
    position_latency=0.1,
    heading_noise=math.radians(0.3),
    heading_bias=math.radians(0.7),
    heading_deviation=math.radians(1.0),
    heading_rate=75.0,
)
"""Marvelmind and HMC5883L.

Position: +/-2 cm (2 sigma) of smooth, position-dependent error plus 3 mm of
jitter, 16 Hz, 100 ms latency. Heading: +/-2 deg in all, mostly a constant
bias and a deviation curve (calibration residuals), plus 0.3 deg of noise.
"""

WHITE_SENSORS = replace(
    SENSORS,
    position_noise=0.02,
    position_bias=0.0,
    heading_noise=math.radians(2.0),
    heading_bias=0.0,
    heading_deviation=0.0,
)
"""The thesis's +/-2 cm and +/-2 deg read pessimistically, as one standard deviation of
independent (white) readings, at the same rates and latency: no bias, no smooth field."""

DROPOUT_SENSORS = replace(SENSORS, dropouts=((1.7, 0.4, 2.3, 2.6),))
"""The thesis sensors, blind over 2 m of the thesis path (x = 2 m, y from 0.5 to 2.5 m: waypoints 5 to 9)."""

SENSOR_MODELS: Mapping[str, SensorModel] = MappingProxyType(
    {"thesis": SENSORS, "white": WHITE_SENSORS, "dropouts": DROPOUT_SENSORS}
)
"""The simulated positioning system and compass, by name (`rlsdrive compare --sensors`)."""
