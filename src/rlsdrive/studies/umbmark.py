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
from collections.abc import Callable
from dataclasses import dataclass, replace

from rlsdrive.calibration import (
    DIRECTIONS,
    Correction,
    SquareRun,
    UmbmarkRecord,
    UmbmarkSettings,
    leg_lengths,
    umbmark_correction,
    umbmark_exact,
)
from rlsdrive.clock import WALL_CLOCK
from rlsdrive.control.turn_and_go import drive_command
from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, Point, Pose, RobotGeometry
from rlsdrive.paths import SegmentKind, SpeedCommand, WaypointPath
from rlsdrive.ports import Clock, DriveBase, PoseSensor
from rlsdrive.run.methods import Method
from rlsdrive.run.options import RobotSetup
from rlsdrive.run.runner import as_pose, run_experiment
from rlsdrive.run.simulate import RobotOptions
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.surface import Floor

__all__ = [
    "TRANSFER_RATIO",
    "UMBMARK_SEED",
    "TransferCheck",
    "UmbmarkRecord",
    "UmbmarkSettings",
    "check_transfer",
    "drive_squares",
    "simulate_umbmark",
    "square_path",
    "umbmark_calibration",
]


def square_path(direction: str, side: float) -> WaypointPath:
    """Return the square from the origin along +x, turning right (``cw``) or left (``ccw``)."""
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    turn = -1.0 if direction == "cw" else 1.0
    corners = [(0.0, 0.0), (side, 0.0), (side, turn * side), (0.0, turn * side), (0.0, 0.0)]
    return WaypointPath(f"umbmark-{direction}", tuple(Point(x, y) for x, y in corners), 0.0)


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
    clock: Clock = WALL_CLOCK,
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
        Nominal geometry (its wheel separation enters the formulas).
    params : KinematicParams, optional
        Parameters the squares are driven with: nominal by default; pass a
        correction to check it ("after").
    settings : UmbmarkSettings, optional
        Side, runs per direction and speeds.
    clock : Clock
        The runner's clock (the simulator itself in simulation; the wall clock by default).
    progress : callable, optional
        Called after every square.
    """
    settings = settings or UmbmarkSettings()
    params = params or KinematicParams.nominal()
    config = ExperimentConfig.of(linear_speed=settings.linear_speed, angular_speed=settings.angular_speed)
    runs: list[SquareRun] = []
    for direction in DIRECTIONS:
        path = square_path(direction, settings.side)
        for index in range(settings.runs):
            reset(direction, index)
            record = run_experiment(
                Method.OPEN_LOOP,
                drive,
                sensor,
                path,
                config=config,
                params=params,
                robot=RobotSetup(geometry=geometry, clock=clock),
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
    first_order = umbmark_correction(cw, ccw, settings.side, geometry.wheel_separation)
    result = first_order
    if settings.correction is Correction.EXACT:
        measured = [leg for r in runs for leg in r.legs]
        result = umbmark_exact(
            cw,
            ccw,
            settings.side,
            geometry.wheel_separation,
            leg_length=sum(measured) / len(measured),
            driven_with=params,
        )
    return UmbmarkRecord(settings, params, tuple(runs), result, first_order)


def simulate_umbmark(
    surface: str | Floor,
    seed: int,
    *,
    params: KinematicParams | None = None,
    settings: UmbmarkSettings | None = None,
    robot_options: RobotOptions | None = None,
    progress: Callable[[], None] | None = None,
) -> UmbmarkRecord:
    """UMBmark on a simulated floor: one robot, placed back at the start before every run."""
    robot = (robot_options or RobotOptions()).robot(surface, seed)
    start = Pose(0.0, 0.0, 0.0)

    def reset(direction: str, index: int) -> None:
        robot.place(start)

    record = drive_squares(
        robot,
        robot,
        reset,
        geometry=robot.physics.geometry,
        params=params,
        settings=settings,
        clock=robot,
        progress=progress,
    )
    return replace(record, seed=seed)


UMBMARK_SEED = 2_000_000
"""UMBmark calibrations in `compare` use simulator seed UMBMARK_SEED + seed."""


def umbmark_calibration(
    floor: Floor, seed: int, correction: Correction = Correction.EXACT, plant: PlantKind = PlantKind.COMPILED
) -> UmbmarkRecord:
    """Return the UMBmark calibration a method that needs one drives with, for run seeds from `seed`.

    On the simulated robot (its plant integrated by `plant`), with its own seed ``UMBMARK_SEED + seed``
    (disjoint from the runs').
    """
    return simulate_umbmark(
        floor,
        UMBMARK_SEED + seed,
        settings=UmbmarkSettings(correction=correction),
        robot_options=RobotOptions(plant=PlantKind(plant)),
    )


TRANSFER_RATIO = 1.5
"""A correction transfers when, at the navigation's speeds, it leaves at most this times what it
leaves at the speeds it was found at."""


@dataclass(frozen=True, slots=True)
class TransferCheck:
    """Does a UMBmark correction hold at the speeds the robot will navigate at?

    The squares are driven again at the navigation's leg and turning speeds,
    with the correction (`at_navigation`), and a correction is also done at
    those speeds (`renewed`) and driven there (`renewed_check`). The error the
    correction leaves at its own speeds is `at_calibration`.
    """

    calibration: UmbmarkRecord
    at_calibration: UmbmarkRecord
    at_navigation: UmbmarkRecord
    renewed: UmbmarkRecord
    renewed_check: UmbmarkRecord

    @property
    def ratio(self) -> float:
        """E_max,syst left at the navigation's speeds over that left at the calibration's."""
        return self.at_navigation.result.e_max_syst / self.at_calibration.result.e_max_syst

    @property
    def transfers(self) -> bool:
        """Whether the correction holds at the navigation's speeds (`TRANSFER_RATIO`)."""
        return self.ratio <= TRANSFER_RATIO

    @property
    def speed_dependent(self) -> bool:
        """It does not transfer, and a correction found at those speeds does no better: what is left is
        slip that changes with speed, which no constant E_d, E_b and scale hold."""
        limit = TRANSFER_RATIO * self.at_calibration.result.e_max_syst
        return not self.transfers and self.renewed_check.result.e_max_syst > limit


def check_transfer(
    surface: str | Floor,
    seed: int,
    linear_speed: float,
    angular_speed: float,
    settings: UmbmarkSettings | None = None,
) -> TransferCheck:
    """`TransferCheck` of the simulated robot's UMBmark correction on a floor, for these speeds."""
    slow = settings or UmbmarkSettings()
    fast = replace(slow, linear_speed=linear_speed, angular_speed=angular_speed)
    calibration = simulate_umbmark(surface, seed, settings=slow)
    renewed = simulate_umbmark(surface, seed, settings=fast)
    return TransferCheck(
        calibration,
        simulate_umbmark(surface, seed, params=calibration.scaled_params, settings=slow),
        simulate_umbmark(surface, seed, params=calibration.scaled_params, settings=fast),
        renewed,
        simulate_umbmark(surface, seed, params=renewed.scaled_params, settings=fast),
    )
