"""Where the robot is, from its sensors: one reading, a rest window averaged, or a Kalman filter."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.localization.ekf import PoseEKF as PoseEKF
    from rlsdrive.localization.joint_ekf import JointEKF as JointEKF
    from rlsdrive.localization.localizers import LOCALIZERS as LOCALIZERS
    from rlsdrive.localization.localizers import Localization as Localization
    from rlsdrive.localization.localizers import LocalizerInputs as LocalizerInputs
    from rlsdrive.localization.localizers import NoEncodersError as NoEncodersError
    from rlsdrive.localization.localizers import RawReading as RawReading
    from rlsdrive.localization.localizers import RestAverage as RestAverage
    from rlsdrive.localization.localizers import joint_filter as joint_filter
    from rlsdrive.localization.localizers import localizer as localizer
    from rlsdrive.settings.localizer import EkfSettings as EkfSettings

__all__, __getattr__, __dir__ = exports(__name__, __file__)
