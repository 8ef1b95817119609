"""Controllers that turn a path and a pose into drive commands (they implement `ports.Controller`)."""

from rlsdrive.control.turn_and_go import TurnAndGoNavigator

__all__ = ["TurnAndGoNavigator"]
