"""On ice and sand, where slip is large, every method either finishes or stops itself with a named
error: no runaway command, no estimate that is not a number, the robot's speed within what it can do."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from rlsdrive.datatypes import X80PRO
from rlsdrive.run.methods import PRESETS, Method
from rlsdrive.run.record import RunRecord
from rlsdrive.run.runner import SegmentTooLongError
from rlsdrive.run.tracking import TrackingTimeoutError
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.sensor_models import SENSORS
from rlsdrive.studies.single_run import simulated_run

CHEAP = [m for m in PRESETS.values() if not m.calibrated and not m.tracks] + [
    Method.UMBMARK,
    Method.PURSUIT,  # the trackers: the nominal one and the joint filter's (the two ends of the model)
    Method.PURSUIT_EKF_JOINT,
]


def _check_commands(record: RunRecord) -> None:
    top = X80PRO.max_wheel_speed * (1 + 1e-9)
    for segment in record.segments:
        wheels = segment.command.wheels
        assert abs(wheels.right) <= top and abs(wheels.left) <= top
        assert math.isfinite(segment.measured_velocity.linear)
        assert math.isfinite(segment.measured_velocity.angular)
        if segment.estimate is not None:
            assert all(math.isfinite(v) for v in segment.estimate.as_tuple())


@pytest.mark.parametrize("surface", ["ice", "sand"])
@pytest.mark.parametrize("method", CHEAP, ids=str)
def test_large_slip_gives_no_runaway(surface: str, method: Method, tmp_path: Path) -> None:
    """Finished or stopped by name (the guard's refusal; a tracker stalled, which on sand most runs
    do: the wheels spin in place where a soft patch and the turn's scrub ask more than the sand
    gives), the commands stayed within the wheels' limit and every number is finite."""
    checked = 0
    for seed in (0, 1):
        journal = tmp_path / f"{seed}.jsonl"
        try:
            record, robot = simulated_run(
                method, surface, seed, None, ExperimentConfig(), SENSORS, journal=journal
            )
        except (SegmentTooLongError, TrackingTimeoutError):
            stopped = RunRecord.load(journal)  # the journal holds the run up to its named end
            assert stopped.end is not None and stopped.end.startswith(
                ("SegmentTooLongError", "TrackingTimeout")
            )
            _check_commands(stopped)
            checked += bool(stopped.segments)
            continue
        assert record.end == "completed"
        checked += 1
        _check_commands(record)
        times, xs, ys = robot.plant.times, robot.plant.xs, robot.plant.ys
        fastest = max(
            math.hypot(x1 - x0, y1 - y0) / (t1 - t0)
            for t0, t1, x0, x1, y0, y1 in zip(times, times[1:], xs, xs[1:], ys, ys[1:], strict=False)
            if t1 > t0
        )
        assert fastest <= X80PRO.max_wheel_speed * 0.0855 * 1.05  # never faster than its rims can drive it
    assert checked >= 1, "no run was checked"
