"""Navigators that turn a path and a pose into drive commands."""

from rlsdrive.control.turn_and_go import Method, PlannedSegment, TurnAndGoNavigator

__all__ = ["Method", "PlannedSegment", "TurnAndGoNavigator"]
