"""What a run is given besides its method, drive, sensor, path and settings, in three typed values."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rlsdrive.clock import WALL_CLOCK
from rlsdrive.datatypes import X80PRO, RobotGeometry
from rlsdrive.localization import Localization
from rlsdrive.ports import Clock, Controller, Estimator, Localizer, TruthSource, WheelOdometry
from rlsdrive.run.record import FloorResistance, RunListener
from rlsdrive.run.sensing import DEFAULT_SENSOR_TIMEOUT

__all__ = ["Parts", "RobotSetup", "RunLog"]


@dataclass(frozen=True, slots=True)
class RobotSetup:
    """The robot beyond its drive and sensor.

    Attributes
    ----------
    geometry : RobotGeometry
        Nominal geometry used by the controller and the estimator (X80Pro).
    clock : Clock
        The run's time and waits (the wall clock; the simulator passes itself,
        its time simulated). The localizer reads the sensor and waits through it.
    encoders : WheelOdometry or None
        The wheel encoders, for the filters; by default the drive base itself
        when it has them (``read_encoders``).
    truth : TruthSource or None
        Ground truth (simulation): true poses and parameters are recorded beside measured ones.
    sensor_timeout : float or None
        Seconds the sensor may take to answer; beyond, the robot is stopped
        and the run ends with `SensorTimeoutError`. None reads without a limit
        (and without a helper thread), for sensors that cannot block such as
        the simulator's.
    """

    geometry: RobotGeometry = X80PRO
    clock: Clock = WALL_CLOCK
    encoders: WheelOdometry | None = None
    truth: TruthSource | None = None
    sensor_timeout: float | None = DEFAULT_SENSOR_TIMEOUT

    def __post_init__(self) -> None:
        timeout = self.sensor_timeout
        if timeout is not None and not (timeout > 0.0 and math.isfinite(timeout)):
            raise ValueError(f"RobotSetup.sensor_timeout must be > 0 s or None, got {timeout!r}")

    @classmethod
    def simulated(cls, robot: Any) -> RobotSetup:
        """Describe a simulated robot: its geometry, its clock and its truth, read without a time limit."""
        return cls(geometry=robot.physics.geometry, clock=robot, truth=robot, sensor_timeout=None)


@dataclass(frozen=True, slots=True)
class Parts:
    """Parts of your own in place of the method's (each None: the method's own).

    Attributes
    ----------
    estimator : Estimator or None
        For the adaptive methods: the estimator to update. Ignored by the methods that do not adapt.
    controller : Controller or None
        The turn-and-go controller to follow the path with (not for the tracking methods).
    localizer : Localizer, Localization or str, or None
        A localization's name, or a localizer of your own; by default the
        config's localization. Not for a method that localizes with its own filter.
    """

    estimator: Estimator | None = None
    controller: Controller | None = None
    localizer: Localizer | Localization | str | None = None


@dataclass(frozen=True, slots=True)
class RunLog:
    """What the record holds beyond the run, and where else it goes as the run goes.

    Attributes
    ----------
    surface, seed : str and int, or None
        Stored in the record's header.
    floor_resistance : FloorResistance or None
        The floor's rolling resistance, stored in the header for the motor
        energy (none counted without it).
    metadata : dict
        Free JSON-serialisable information stored in the header.
    journal : path or None
        Also write the record to this file line by line (`RecordJournal`),
        ending with how it ended: readable even if the process is killed.
    listener : RunListener or None
        Told of the header, each waypoint and segment as they are recorded,
        and how the run ended (a dashboard's live view).
    """

    surface: str | None = None
    seed: int | None = None
    floor_resistance: FloorResistance | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    journal: str | Path | None = None
    listener: RunListener | None = None
