"""The choices a setting can name: how speeds are measured, how the robot is localized."""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Localization", "SpeedMeasure"]


class SpeedMeasure(StrEnum):
    """How the distance travelled over a segment is measured."""

    SIGNED = "signed"
    """Projection of the displacement on the segment's mean heading (default)."""
    UNSIGNED = "unsigned"
    """The thesis's Euclidean norm of the displacement, always >= 0."""
    ARC = "arc"
    """The signed projection over sinc(turn / 2): the speed along a constant-curvature arc, whose
    chord is shorter than the arc (continuous tracking's windows turn while they move)."""


class Localization(StrEnum):
    """How a run localizes the robot."""

    RAW = "raw"
    REST_AVERAGE = "rest-average"
    EKF = "ekf"
