"""Localizers: the rest average shrinks independent errors by the square root of the readings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlsdrive.datatypes import Pose
from rlsdrive.localization import Localization, LocalizerInputs, RawReading, RestAverage, localizer
from rlsdrive.sim import SimulatedRobot
from rlsdrive.sim.sensor_models import SENSOR_MODELS


class _Sensor:
    """A 16 Hz positioning system with white errors of `sigma` m, and its clock."""

    def __init__(self, sigma: float, heading: float = 0.0, seed: int = 0) -> None:
        self.time, self.sigma, self.heading = 0.0, sigma, heading
        self._rng = np.random.default_rng(seed)
        self._sample: tuple[int, Pose] | None = None

    def read(self) -> Pose:
        tick = int(self.time * 16)
        if self._sample is None or self._sample[0] != tick:
            x, y = self._rng.normal(0.0, self.sigma, 2)
            theta = self.heading + self._rng.normal(0.0, 0.05)
            self._sample = (tick, Pose(float(x), float(y), theta))
        return self._sample[1]

    def wait(self, seconds: float) -> None:
        self.time += seconds

    def now(self) -> float:
        return self.time

    def sleep(self, seconds: float) -> None:
        self.time += seconds


def _spread(sensor: _Sensor, make: object, repeats: int = 300) -> float:
    xs = []
    for _ in range(repeats):
        sensor.wait(1.0)  # the next stop, with fresh readings
        xs.append(make().locate().x)  # type: ignore[operator]
    return float(np.std(xs))


def test_a_one_second_window_shrinks_white_errors_four_times() -> None:
    sensor = _Sensor(0.02)
    raw = _spread(sensor, lambda: RawReading(sensor.read))
    averaged = _spread(sensor, lambda: RestAverage(sensor.read, sensor, window=1.0))
    assert raw == pytest.approx(0.02, rel=0.15)
    assert averaged == pytest.approx(0.02 / math.sqrt(16), rel=0.2)  # 16 distinct readings a second
    # Negative control: a window shorter than the sensor's period averages one reading: no gain.
    short = _spread(sensor, lambda: RestAverage(sensor.read, sensor, window=0.01))
    assert short == pytest.approx(0.02, rel=0.2)


def test_headings_are_averaged_on_the_circle() -> None:
    sensor = _Sensor(0.0, heading=math.pi - 0.01)  # readings on both sides of +/-pi
    pose = RestAverage(sensor.read, sensor, window=2.0).locate()
    assert abs(abs(pose.theta) - (math.pi - 0.01)) < 0.02  # not near 0, as an arithmetic mean would be


def test_on_the_simulator_the_window_is_simulated_time() -> None:
    robot = SimulatedRobot("cement", 2, sensors=SENSOR_MODELS["white"])
    start = robot.now()
    located = localizer(Localization.REST_AVERAGE, LocalizerInputs(robot.read_pose, robot, 1.5))
    pose = located.locate()
    assert robot.now() - start == pytest.approx(1.5, abs=0.05)
    truth = robot.true_pose()
    assert math.hypot(pose.x - truth.x, pose.y - truth.y) < 0.03  # 2 cm readings, 24 of them
    with pytest.raises(ValueError, match=r"RestAverage\.window must be > 0"):
        RestAverage(robot.read_pose, robot, window=0.0)
