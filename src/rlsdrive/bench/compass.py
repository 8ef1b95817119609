"""`rlsdrive compass calibrate`: a full turn on the spot, and the hard-iron offsets from it.

The robot turns slowly on the spot (through the drive base, with the
watchdog armed) while the compass's raw samples are recorded; the offsets
are the centre of the samples' X-Y ellipse and the scales its axes' ratio
(`hmc5883l.hard_iron_calibration`). The compass must send raw samples: an
I2C compass or a bridge sending ``M`` lines.
"""

from __future__ import annotations

import math
import threading
import time

from rlsdrive.bench.session import BenchSession
from rlsdrive.datatypes import BodyVelocity, DriveCommand
from rlsdrive.hw import hmc5883l
from rlsdrive.kinematics import wheel_speeds

__all__ = ["calibrate_compass", "calibration_toml"]


def calibrate_compass(
    session: BenchSession, turns: float = 1.25, rate: float = math.radians(30.0)
) -> tuple[hmc5883l.CompassCalibration, int]:
    """Turn `turns` times at `rate` rad/s and fit the hard-iron calibration.

    Returns
    -------
    (CompassCalibration, int)
        The calibration (declination left at 0) and the number of samples.

    Raises
    ------
    ValueError
        Too few raw samples (a bridge sending only headings), or no turn seen.
    """
    compass = session.sensor.compass
    samples: list[hmc5883l.MagneticSample] = []
    done = threading.Event()

    def record() -> None:
        last = None
        while not done.is_set():
            sample = compass.last_sample  # the watchdog polls the compass every 20 ms
            if sample is not None and sample is not last:
                samples.append(sample)
                last = sample
            time.sleep(0.01)

    recorder = threading.Thread(target=record, daemon=True)
    recorder.start()
    try:
        wheels = wheel_speeds(BodyVelocity(0.0, rate), session.geometry)
        session.drive.drive(DriveCommand(wheels, turns * 2.0 * math.pi / rate))
    finally:
        done.set()
        recorder.join(timeout=1.0)
    return hmc5883l.hard_iron_calibration(samples), len(samples)


def calibration_toml(calibration: hmc5883l.CompassCalibration) -> str:
    """Return the ``[compass]`` keys to put in the bench file."""
    return (
        "[compass]\n"
        f"offset_x = {calibration.offset_x:.6f}\n"
        f"offset_y = {calibration.offset_y:.6f}\n"
        f"scale_x = {calibration.scale_x:.6f}\n"
        f"scale_y = {calibration.scale_y:.6f}\n"
    )
