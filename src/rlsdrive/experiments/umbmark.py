"""The UMBmark procedure on any drive base and pose sensor.

The robot drives an L x L square (four legs, four turns on the spot) N times
clockwise and N times counter-clockwise, open loop, with the given (by default nominal) kinematic
parameters; before each run `reset(direction, index)` puts it back at the
start (the simulator places it; on a real robot an operator carries it and
confirms). Each run's end-position error is the measured displacement from
its measured start, in the start pose's frame (true minus believed: the
believed end point of a closed square is the start); the measured corners
give the legs' length.

The correction is solved exactly by default (`umbmark_exact`, with the
measured legs); ``correction="first-order"`` applies Borenstein's formulas
as published. Both are kept in the record.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rlsdrive.calibration import UmbmarkResult, leg_lengths, umbmark_correction, umbmark_exact
from rlsdrive.control.turn_and_go import drive_command
from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, Point, Pose, RobotGeometry
from rlsdrive.experiments.config import ExperimentConfig
from rlsdrive.experiments.runner import as_pose, run_experiment
from rlsdrive.paths import Path, SegmentKind, SpeedCommand
from rlsdrive.ports import DriveBase, PoseSensor
from rlsdrive.sim.models import Surface
from rlsdrive.sim.robot import SimulatedRobot

__all__ = [
    "CORRECTIONS",
    "DIRECTIONS",
    "SquareRun",
    "UmbmarkRecord",
    "UmbmarkSettings",
    "drive_squares",
    "simulate_umbmark",
    "square_path",
]

DIRECTIONS = ("cw", "ccw")
CORRECTIONS = ("exact", "first-order")


@dataclass(frozen=True, slots=True)
class UmbmarkSettings:
    """The procedure's settings (defaults: Borenstein & Feng's 4 m, 5 + 5 runs, slow).

    Attributes
    ----------
    side : float
        L, in m.
    runs : int
        Runs per direction.
    linear_speed : float
        Speed on the legs, in m/s.
    angular_speed : float
        Turning rate at the corners, in rad/s.
    correction : str
        ``"exact"`` (default): `umbmark_exact` with the measured legs;
        ``"first-order"``: Borenstein & Feng's formulas with the nominal side.
    """

    side: float = 4.0
    runs: int = 5
    linear_speed: float = 0.2
    angular_speed: float = math.pi / 4
    correction: str = "exact"

    def __post_init__(self) -> None:
        for name, unit in (("side", "m"), ("linear_speed", "m/s"), ("angular_speed", "rad/s")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"UmbmarkSettings.{name} must be > 0, got {value!r} {unit}")
        if self.runs < 1:
            raise ValueError(f"UmbmarkSettings.runs must be >= 1, got {self.runs!r}")
        if self.correction not in CORRECTIONS:
            raise ValueError(
                f"UmbmarkSettings.correction must be one of {', '.join(CORRECTIONS)}, got {self.correction!r}"
            )


def square_path(direction: str, side: float) -> Path:
    """The square from the origin along +x, turning right (``cw``) or left (``ccw``)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    turn = -1.0 if direction == "cw" else 1.0
    corners = [(0.0, 0.0), (side, 0.0), (side, turn * side), (0.0, turn * side), (0.0, 0.0)]
    return Path(f"umbmark-{direction}", tuple(Point(x, y) for x, y in corners), 0.0)


@dataclass(frozen=True, slots=True)
class SquareRun:
    """One square: measured start and end, end-position error (m, start frame), legs (m)."""

    direction: str
    index: int
    start: Pose
    end: Pose
    error: tuple[float, float]
    legs: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class UmbmarkRecord:
    """All squares of one procedure and the correction they give.

    ``result`` is the correction of ``settings.correction``; ``first_order``
    is Borenstein & Feng's, kept for reference (the same when that is the
    setting).
    """

    settings: UmbmarkSettings
    params: KinematicParams
    runs: tuple[SquareRun, ...]
    result: UmbmarkResult
    first_order: UmbmarkResult

    def errors(self, direction: str) -> list[tuple[float, float]]:
        """End-position errors of one direction."""
        return [r.error for r in self.runs if r.direction == direction]

    @property
    def leg_length(self) -> float | None:
        """Mean measured leg length, in m (None when no run measured its legs)."""
        legs = [leg for r in self.runs for leg in r.legs]
        return sum(legs) / len(legs) if legs else None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (see docs/calibration.md)."""
        r = self.result
        return {
            "settings": {
                "side_m": self.settings.side,
                "runs": self.settings.runs,
                "linear_speed_m_s": self.settings.linear_speed,
                "angular_speed_rad_s": self.settings.angular_speed,
                "correction": self.settings.correction,
            },
            "driven_with": _params_dict(self.params),
            "errors_m": {d: [list(e) for e in self.errors(d)] for d in DIRECTIONS},
            "leg_length_m": self.leg_length,
            "leg_scale": r.leg_scale,
            "alpha_rad": r.alpha,
            "beta_rad": r.beta,
            "radius_m": None if math.isinf(r.radius) else r.radius,
            "e_d": r.e_d,
            "e_b": r.e_b,
            "c_l": r.c_l,
            "c_r": r.c_r,
            "e_max_syst_m": r.e_max_syst,
            "cg_cw_m": list(r.cg_cw),
            "cg_ccw_m": list(r.cg_ccw),
            "params": _params_dict(r.params),
            "first_order": {
                "e_d": self.first_order.e_d,
                "e_b": self.first_order.e_b,
                "params": _params_dict(self.first_order.params),
            },
        }


def _params_dict(p: KinematicParams) -> dict[str, float]:
    return {"alpha": p.alpha, "beta": p.beta, "gamma": p.gamma, "psi": p.psi}


def _in_start_frame(start: Pose, end: Pose) -> tuple[float, float]:
    dx, dy = end.x - start.x, end.y - start.y
    c, s = math.cos(start.theta), math.sin(start.theta)
    return (c * dx + s * dy, -s * dx + c * dy)


def drive_squares(
    drive: DriveBase,
    sensor: PoseSensor,
    reset: Callable[[str, int], None],
    *,
    geometry: RobotGeometry = X80PRO,
    params: KinematicParams | None = None,
    settings: UmbmarkSettings | None = None,
    clock: Callable[[], float] | None = None,
    progress: Callable[[], None] | None = None,
) -> UmbmarkRecord:
    """Drive the UMBmark squares and compute the correction.

    Parameters
    ----------
    drive, sensor : DriveBase, PoseSensor
        The robot.
    reset : callable
        ``reset(direction, index)`` puts the robot back at the start before
        each run (and returns once it is there).
    geometry : RobotGeometry
        Nominal geometry (its wheelbase enters the formulas).
    params : KinematicParams, optional
        Parameters the squares are driven with: nominal by default; pass a
        correction to check it ("after").
    settings : UmbmarkSettings, optional
        Side, runs per direction and speeds.
    clock : callable, optional
        Time source for the runner (the simulator's clock in simulation).
    progress : callable, optional
        Called after every square.
    """
    settings = settings or UmbmarkSettings()
    params = params or KinematicParams.nominal()
    config = ExperimentConfig(linear_speed=settings.linear_speed, angular_speed=settings.angular_speed)
    runs: list[SquareRun] = []
    for direction in DIRECTIONS:
        path = square_path(direction, settings.side)
        for index in range(settings.runs):
            reset(direction, index)
            record = run_experiment(
                "open-loop",
                drive,
                sensor,
                path,
                geometry=geometry,
                config=config,
                params=params,
                clock=clock or time.monotonic,
            )
            # The fourth corner: turn back to the start heading, as the original procedure does.
            rate = -settings.angular_speed if direction == "cw" else settings.angular_speed
            quarter = SpeedCommand(
                SegmentKind.ROTATION, BodyVelocity(0.0, rate), 0.5 * math.pi / abs(rate), 0
            )
            last_turn = drive_command(quarter, geometry, params)
            assert last_turn is not None
            drive.drive(last_turn)
            end = as_pose(sensor.read_pose())
            corners = [w.measured for w in record.waypoints]
            start = corners[0]
            legs = tuple(leg_lengths(corners))
            runs.append(SquareRun(direction, index, start, end, _in_start_frame(start, end), legs))
            if progress:
                progress()
    cw = [r.error for r in runs if r.direction == "cw"]
    ccw = [r.error for r in runs if r.direction == "ccw"]
    first_order = umbmark_correction(cw, ccw, settings.side, geometry.wheelbase)
    result = first_order
    if settings.correction == "exact":
        measured = [leg for r in runs for leg in r.legs]
        result = umbmark_exact(
            cw,
            ccw,
            settings.side,
            geometry.wheelbase,
            leg_length=sum(measured) / len(measured),
            driven_with=params,
        )
    return UmbmarkRecord(settings, params, tuple(runs), result, first_order)


def simulate_umbmark(
    surface: str | Surface,
    seed: int,
    *,
    params: KinematicParams | None = None,
    settings: UmbmarkSettings | None = None,
    robot_options: dict[str, Any] | None = None,
    progress: Callable[[], None] | None = None,
) -> UmbmarkRecord:
    """UMBmark on a simulated floor: one robot, placed back at the start before every run."""
    robot = SimulatedRobot(surface, seed, **(robot_options or {}))
    start = Pose(0.0, 0.0, 0.0)

    def reset(direction: str, index: int) -> None:
        robot.place(start)

    return drive_squares(
        robot,
        robot,
        reset,
        geometry=robot.physics.geometry,
        params=params,
        settings=settings,
        clock=robot.clock,
        progress=progress,
    )
