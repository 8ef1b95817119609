"""Controllers that turn a path and a pose into drive commands (they implement `ports.Controller`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.control.turn_and_go import TurnAndGoNavigator as TurnAndGoNavigator

__all__, __getattr__, __dir__ = exports(__name__, __file__)
