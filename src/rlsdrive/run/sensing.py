"""Reading the pose sensor within a time limit, and the errors of a sensor that fails."""

from __future__ import annotations

import threading

from rlsdrive.datatypes import Pose
from rlsdrive.ports import PoseLike, PoseSensor

__all__ = [
    "DEFAULT_SENSOR_TIMEOUT",
    "SensorError",
    "SensorJumpError",
    "SensorReadingError",
    "SensorTimeoutError",
    "as_pose",
    "checked_pose",
    "read_within",
]

DEFAULT_SENSOR_TIMEOUT = 5.0
"""Seconds a pose sensor may take to answer before the run stops (`run_experiment`)."""


class SensorError(RuntimeError):
    """The pose sensor failed: it did not answer, answered no pose, or jumped; the robot was stopped."""


class SensorTimeoutError(SensorError):
    """The pose sensor did not answer within the run's `sensor_timeout`."""


class SensorReadingError(SensorError):
    """The pose sensor returned something that is not a pose with finite x, y (m) and theta (rad)."""


class SensorJumpError(SensorError):
    """The measured pose moved farther than the robot can drive in the segment: a sensor fault."""


def as_pose(reading: PoseLike) -> Pose:
    """Return a reading of any pose sensor as a `Pose` (wrapping its heading)."""
    return reading if isinstance(reading, Pose) else Pose(reading.x, reading.y, reading.theta)


def checked_pose(reading: object, source: object) -> Pose:
    """`as_pose`, with an error naming the sensor when the reading is no pose."""
    try:
        return as_pose(reading)  # type: ignore[arg-type]
    except (AttributeError, TypeError, ValueError) as error:
        raise SensorReadingError(
            f"pose sensor {type(source).__name__} returned {reading!r:.80}, not a pose with finite "
            f"x, y (m) and theta (rad): {error}"
        ) from None


def read_within(sensor: PoseSensor, timeout: float | None) -> object:
    """``sensor.read_pose()``, given up after `timeout` s (in a helper thread; None: no limit)."""
    if timeout is None:
        return sensor.read_pose()
    answer: list[tuple[bool, object]] = []
    done = threading.Event()

    def read() -> None:
        try:
            answer.append((True, sensor.read_pose()))
        except BaseException as error:  # handed to the caller
            answer.append((False, error))
        finally:
            done.set()

    threading.Thread(target=read, name="pose-sensor-read", daemon=True).start()
    if not done.wait(timeout):
        raise SensorTimeoutError(f"pose sensor {type(sensor).__name__} did not answer within {timeout:g} s")
    ok, value = answer[0]
    if not ok:
        raise value  # type: ignore[misc]
    return value
