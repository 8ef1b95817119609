"""Where the robot is, from its sensors: one reading, a rest window averaged, or a Kalman filter."""

from rlsdrive.localization.ekf import PoseEKF
from rlsdrive.localization.joint_ekf import JointEKF
from rlsdrive.localization.localizers import (
    LOCALIZERS,
    Localization,
    LocalizerInputs,
    NoEncodersError,
    RawReading,
    RestAverage,
    joint_filter,
    localizer,
)
from rlsdrive.settings.localizer import EkfSettings

__all__ = [
    "LOCALIZERS",
    "EkfSettings",
    "JointEKF",
    "Localization",
    "LocalizerInputs",
    "NoEncodersError",
    "PoseEKF",
    "RawReading",
    "RestAverage",
    "joint_filter",
    "localizer",
]
