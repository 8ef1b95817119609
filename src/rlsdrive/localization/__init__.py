"""Where the robot is at a stop, from its sensors: one reading, or the readings of a rest window averaged."""

from rlsdrive.localization.localizers import LOCALIZERS, Localization, RawReading, RestAverage, localizer

__all__ = ["LOCALIZERS", "Localization", "RawReading", "RestAverage", "localizer"]
