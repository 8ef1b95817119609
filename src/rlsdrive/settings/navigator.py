"""Settings of turn-and-go navigation: speeds, dead band, guard, corrective moves, steered legs."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.paths.series import THESIS_ANGULAR_SPEED, THESIS_LINEAR_SPEED
from rlsdrive.settings.declare import setting, validate
from rlsdrive.values import Frozen

__all__ = [
    "ARRIVAL_HEADING_TOLERANCE",
    "MAX_ARRIVAL_TOLERANCE",
    "MAX_CORRECTIONS",
    "MAX_MOVE_DURATION",
    "NavigatorSettings",
]

MAX_MOVE_DURATION = 5.0
"""s: the longest minimum move duration (a short move stretched beyond it is a crawl)."""

MAX_ARRIVAL_TOLERANCE = 1.0
"""m: the largest arrival tolerance (a waypoint missed by more is a navigation failure, not a miss)."""

MAX_CORRECTIONS = 10
"""The most corrective moves per waypoint."""

ARRIVAL_HEADING_TOLERANCE = math.radians(0.3)
"""rad: with arrival correction, a waypoint reached but turned by more than this gets a rotation back."""


@dataclass(frozen=True, slots=True)
class NavigatorSettings(Frozen):
    """How turn-and-go drives its legs (defaults: the thesis's table 4.1, every addition off)."""

    linear_speed: float = setting(THESIS_LINEAR_SPEED, "V_ref, the translations' speed", "m/s", positive=True)
    angular_speed: float = setting(
        THESIS_ANGULAR_SPEED, "|thetadot_ref|, the rotations' rate", "rad/s", positive=True
    )
    min_rotation: float = setting(0.0, "rotations by less than this angle are not driven", "rad", low=0.0)
    max_segment_duration: float = setting(
        30.0,
        "a planned segment longer than this stops the run (the estimates diverged: the inverse "
        "kinematics asks for wheel speeds far beyond the limit)",
        "s",
        positive=True,
    )
    guard_kinematics: bool = setting(
        True,
        "plan with the last plausible parameters when the estimate leaves the plausible box or nears a "
        "singular inverse kinematics; off uses the estimates even when implausible, as the thesis did",
        flag="no-guard",
    )
    heading_hold: bool = setting(
        False, "steer every translation from the localizer, holding the heading it was aimed at"
    )
    heading_gain: float = setting(
        2.0, "heading hold's proportional gain (rad/s of turn per rad of error)", "1/s", positive=True
    )
    track_period: float = setting(
        0.05,
        "while a leg is steered or a filter follows the odometry, the wheel speeds are held for slices "
        "this long, the localizer polled between",
        "s",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    arrival_tolerance: float = setting(
        0.0,
        "a waypoint missed by more than this gets short corrective moves; 0: none",
        "m",
        low=0.0,
        high=MAX_ARRIVAL_TOLERANCE,
    )
    max_corrections: int = setting(2, "the most corrective moves per waypoint", low=0, high=MAX_CORRECTIONS)
    heading_tolerance: float = setting(
        ARRIVAL_HEADING_TOLERANCE,
        "with arrival correction, a waypoint reached but turned by more than this gets a rotation back",
        "rad",
        low=0.0,
        high=math.pi,
        low_open=True,
    )
    min_move_duration: float = setting(
        0.0,
        "moves shorter than this are driven slower to last this long (short re-aiming turns the motors "
        "cannot deliver); 0: as planned",
        "s",
        low=0.0,
        high=MAX_MOVE_DURATION,
    )

    def __post_init__(self) -> None:
        validate(self)
