"""Test doubles: a robot that obeys the improved kinematic model exactly.

It *is* the estimator's model, so it proves nothing about the method on real
floors; it is for testing the runner, the estimator's algebra and the metrics.
Physical realism is `rlsdrive.sim`'s job.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rlsdrive.datatypes import X80PRO, DriveCommand, KinematicParams, Pose, RobotGeometry, WheelSpeeds
from rlsdrive.kinematics import body_velocity, integrate_pose
from rlsdrive.ports import APPLIED


@dataclass
class KinematicRobot:
    """Drive base + pose sensor + truth in one; optional Gaussian measurement noise."""

    params: KinematicParams = field(default_factory=KinematicParams.nominal)
    geometry: RobotGeometry = X80PRO
    pose: Pose = field(default_factory=lambda: Pose(0.0, 0.0, 0.0))
    position_noise: float = 0.0
    heading_noise: float = 0.0
    seed: int = 0
    time: float = 0.0
    commands: list[DriveCommand] = field(default_factory=list)
    stops: int = 0
    streamed: WheelSpeeds | None = None

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)

    def drive(self, command: DriveCommand) -> None:
        self.commands.append(command)
        velocity = body_velocity(command.wheels, self.geometry, self.params)
        self.pose = integrate_pose(self.pose, velocity, command.duration)
        self.time += command.duration

    def stop(self) -> None:
        self.stops += 1
        self.streamed = None

    # ports.VelocityDrive: speeds held while the clock sleeps.
    def set_wheels(self, wheels: WheelSpeeds) -> None:
        self.streamed = wheels

    # ports.SteeredDrive: the same motion, without a stop between slices.
    def hold(self, command: DriveCommand) -> None:
        self.drive(command)

    def come_to_rest(self) -> None:
        self.stop()

    def read_pose(self) -> Pose:
        nx, ny = self._rng.normal(0.0, self.position_noise, 2) if self.position_noise else (0.0, 0.0)
        nt = self._rng.normal(0.0, self.heading_noise) if self.heading_noise else 0.0
        return Pose(self.pose.x + nx, self.pose.y + ny, self.pose.theta + nt)

    def true_pose(self) -> Pose:
        return self.pose

    def true_params(self) -> KinematicParams:
        return self.params

    def now(self) -> float:
        return self.time

    def sleep(self, duration: float) -> None:
        if self.streamed is not None:
            self.drive(DriveCommand(self.streamed, duration))
        else:
            self.time += duration


class FrozenEstimator:
    """Negative control for "adaptation helps" claims: an estimator that never moves from `params`."""

    last_outcome = APPLIED

    def __init__(self, params: KinematicParams | None = None) -> None:
        self.params = params or KinematicParams.nominal()

    def update(self, sample: object) -> KinematicParams:
        return self.params
