"""Where the robot is, from its sensors: one reading, a rest window averaged, or a Kalman filter."""

from rlsdrive.localization.ekf import PoseEKF
from rlsdrive.localization.ekf_settings import EkfSettings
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
