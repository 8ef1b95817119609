"""Stress scenarios for kinematic estimators: long missions, outliers, a change of floor.

Two sources of samples. `scenario_samples`: synthetic, from the improved
kinematic model with Gaussian noise (standard deviations of speeds measured
over 1 s segments), for the remedies' ablation (`benchmarks/ablation_robust.py`).
`simulated_mission`: turn-and-go on the physical simulator, measured by its
positioning system and compass with their noise scaled at will and with
multipath jumps, so that an estimator is judged against the plant's true
parameters on data it does not model.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from rlsdrive.angles import wrap_angle
from rlsdrive.datatypes import (
    PLAUSIBLE_PARAMS,
    X80PRO,
    BodyVelocity,
    DriveCommand,
    KinematicParams,
    MotionSample,
    Pose,
    WheelSpeeds,
)
from rlsdrive.estimation.measurement import SpeedMeasure, measure_velocity
from rlsdrive.kinematics import body_velocity, saturate, wheel_speeds
from rlsdrive.ports import Estimator
from rlsdrive.sim.robot import SimulatedRobot
from rlsdrive.sim.sensor_models import SENSORS
from rlsdrive.sim.surface import Floor

__all__ = [
    "SCENARIOS",
    "TRUE_PARAMS",
    "Mission",
    "health_violations",
    "recovery_updates",
    "scenario_samples",
    "simulated_mission",
]

SCENARIOS = ("standstill", "straight", "random", "outliers")
TRUE_PARAMS = KinematicParams(1.03, 0.99, 0.95, 0.96)
SIGMA_LINEAR = math.sqrt(2) * 0.015  # m/s: 1.5 cm positions differenced over 1 s
SIGMA_ANGULAR = math.sqrt(2) * math.radians(1.5)  # rad/s


class _Estimator(Protocol):
    @property
    def params(self) -> KinematicParams: ...
    @property
    def covariances(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def update(self, sample: MotionSample) -> KinematicParams: ...


def scenario_samples(kind: str, updates: int = 72_000, seed: int = 0) -> Iterator[MotionSample]:
    """Generate the samples of one scenario.

    ``standstill``: wheels at rest, only noise. ``straight``: straight driving
    only. ``random``: random wheel speeds. ``outliers``: turn-and-go with
    bursts of three wild measurements (a beacon losing line of sight), 0.2 %
    of the time.
    """
    if kind not in SCENARIOS:
        raise ValueError(f"unknown scenario {kind!r}; choose from {', '.join(SCENARIOS)}")
    rng = np.random.default_rng(seed)
    noise = rng.normal(size=(updates, 2)) * [SIGMA_LINEAR, SIGMA_ANGULAR]
    wheels_random = rng.uniform(-8.0, 8.0, size=(updates, 2))
    burst = rng.random(updates) < 0.002
    for k in range(updates):
        if kind == "standstill":
            wheels = WheelSpeeds(0.0, 0.0)
        elif kind == "straight":
            wheels = WheelSpeeds(6.0, 6.0)
        elif kind == "random":
            wheels = WheelSpeeds(float(wheels_random[k, 0]), float(wheels_random[k, 1]))
        else:
            wheels = WheelSpeeds(6.0, 6.0) if k % 2 == 0 else WheelSpeeds(5.3, -5.3)
        v = body_velocity(wheels, X80PRO, TRUE_PARAMS)
        linear, angular = v.linear + noise[k, 0], v.angular + noise[k, 1]
        if kind == "outliers" and (burst[k] or burst[k - 1] or burst[k - 2]):
            linear += float(rng.choice([-1, 1]) * rng.uniform(1.0, 5.0))
            angular += float(rng.choice([-1, 1]) * rng.uniform(2.0, 10.0))
        yield MotionSample(wheels, 1.0, BodyVelocity(linear, angular))


def health_violations(
    estimator: _Estimator,
    kind: str,
    updates: int = 72_000,
    bounds: tuple[float, float] = PLAUSIBLE_PARAMS,
    check_every: int = 500,
) -> list[str]:
    """Run a scenario; the first way the estimator's state went wrong, if any.

    Checked: parameters finite and within `bounds` after every update; every
    `check_every` updates, each covariance P finite, symmetric to 1e-12,
    with trace at most ten times its initial trace and condition number at
    most 1e10.
    """
    low, high = bounds
    trace_bound = [10 * float(np.trace(P)) for P in estimator.covariances]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the plain RLS overflows
        for k, sample in enumerate(scenario_samples(kind, updates)):
            estimator.update(sample)
            p = estimator.params.as_tuple()
            if not all(math.isfinite(v) and low <= v <= high for v in p):
                return [f"parameters {tuple(round(v, 4) for v in p)} left the plausible set at update {k}"]
            if k % check_every and k != updates - 1:
                continue
            for P, bound in zip(estimator.covariances, trace_bound, strict=True):
                if not np.all(np.isfinite(P)):
                    return [f"P not finite at update {k}"]
                if np.max(np.abs(P - P.T)) > 1e-12 * max(1.0, float(np.max(np.abs(P)))):
                    return [f"P not symmetric at update {k}"]
                if np.trace(P) > bound or np.linalg.cond(P) > 1e10:
                    return [f"P unbounded at update {k}: trace {np.trace(P):.3g}"]
    return []


def recovery_updates(estimator: _Estimator, seed: int = 1, limit: int = 2000) -> int:
    """Count the updates until alpha and gamma are within 5 % after the right radius drops by 20 %.

    400 turn-and-go updates on the old floor first; returns `limit` + 1 if
    never recovered.
    """
    rng = np.random.default_rng(seed)
    t = TRUE_PARAMS
    after = KinematicParams(t.alpha * 0.8, t.beta, t.gamma * 0.8, t.psi)
    for k in range(-400, limit):
        params = t if k < 0 else after
        wheels = WheelSpeeds(6.0, 6.0) if k % 2 == 0 else WheelSpeeds(5.3, -5.3)
        v = body_velocity(wheels, X80PRO, params)
        measured = BodyVelocity(
            v.linear + rng.normal(0, SIGMA_LINEAR), v.angular + rng.normal(0, SIGMA_ANGULAR)
        )
        estimator.update(MotionSample(wheels, 1.0, measured))
        p = estimator.params
        if k >= 0 and abs(p.alpha / after.alpha - 1) < 0.05 and abs(p.gamma / after.gamma - 1) < 0.05:
            return k + 1
    return limit + 1


@dataclass(frozen=True, slots=True)
class Mission:
    """Measured segments of a simulated mission and the robot's true parameters along it.

    ``samples[k]`` was measured while the robot's true parameters were
    ``truth[k]`` (after the segment); ``jumps`` counts the readings a multipath
    jump corrupted.
    """

    samples: tuple[MotionSample, ...]
    truth: tuple[KinematicParams, ...]
    jumps: int

    def final_error(self, estimator: Estimator, gate: float = 0.0) -> float:
        """Feed `estimator` the samples of at least `gate` s; its largest |estimate - truth| at the end."""
        for sample in self.samples:
            if sample.duration >= gate:
                estimator.update(sample)
        truth = np.array(self.truth[-1].as_tuple())
        return float(np.max(np.abs(np.array(estimator.params.as_tuple()) - truth)))


def simulated_mission(
    floor: Floor,
    seed: int,
    legs: int = 300,
    noise_scale: float = 1.0,
    jump_rate: float = 0.0,
    area: float = 3.0,
) -> Mission:
    """Turn-and-go legs between random points of a `area` x `area` m square, on the simulator.

    Each leg turns on the spot at pi/2 rad/s towards a random point, then
    drives to it at 0.4 m/s, with the nominal model's wheel speeds; every stop
    is measured by the simulated positioning system and compass, their noise
    and biases multiplied by `noise_scale`. With probability `jump_rate` a stop's
    position reading is thrown 0.3 to 1 m in a random direction (multipath),
    which corrupts the segments on both sides of it.
    """
    if not (noise_scale >= 0.0 and math.isfinite(noise_scale)):
        raise ValueError(f"noise_scale must be finite and >= 0, got {noise_scale!r}")
    if not 0.0 <= jump_rate <= 1.0:
        raise ValueError(f"jump_rate must be in [0, 1], got {jump_rate!r}")
    sensors = SENSORS.scaled(noise_scale)
    robot = SimulatedRobot(floor, seed, sensors=sensors)
    geometry = robot.physics.geometry
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    jumps = 0

    def reading() -> Pose:
        nonlocal jumps
        pose = robot.read_pose()
        if rng.random() >= jump_rate:
            return pose
        jumps += 1
        distance, direction = rng.uniform(0.3, 1.0), rng.uniform(-math.pi, math.pi)
        return Pose(
            pose.x + distance * math.cos(direction), pose.y + distance * math.sin(direction), pose.theta
        )

    samples: list[MotionSample] = []
    truth: list[KinematicParams] = []
    before = reading()
    for _ in range(legs):
        target = rng.uniform(-area / 2, area / 2, size=2)
        here = robot.true_pose()  # where the leg starts; the estimator sees only the readings
        dx, dy = float(target[0] - here.x), float(target[1] - here.y)
        turn = wrap_angle(math.atan2(dy, dx) - here.theta)
        for velocity, duration in (
            (BodyVelocity(0.0, math.copysign(math.pi / 2, turn)), abs(turn) / (math.pi / 2)),
            (BodyVelocity(0.4, 0.0), math.hypot(dx, dy) / 0.4),
        ):
            if duration < 0.05:
                continue
            wheels = saturate(wheel_speeds(velocity, geometry), geometry.max_wheel_speed)
            robot.drive(DriveCommand(wheels, duration))
            after = reading()
            measured = measure_velocity(before, after, duration, SpeedMeasure.SIGNED)
            samples.append(MotionSample(wheels, duration, measured, before, after))
            truth.append(robot.true_params())
            before = after
    return Mission(tuple(samples), tuple(truth), jumps)
