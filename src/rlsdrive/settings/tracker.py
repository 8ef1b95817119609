"""Settings of continuous tracking: the control rate, the estimation window, regulated pure pursuit."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.settings.declare import nested, setting, validate
from rlsdrive.values import Frozen

__all__ = ["MAX_CONTROL_RATE", "MAX_UPDATE_WINDOW", "PursuitSettings", "TrackerSettings"]

MAX_CONTROL_RATE = 200.0
"""Hz: the fastest control rate of continuous tracking (the simulated driver re-sends at 20 Hz; a real
link carries a few hundred datagrams a second at most)."""

MAX_UPDATE_WINDOW = 5.0
"""s: the longest estimation window of continuous tracking (longer windows average the curvature away)."""


@dataclass(frozen=True, slots=True)
class PursuitSettings(Frozen):
    """Regulated pure pursuit's parameters, named and defaulted as Nav2 names them.

    `max_robot_pose_search_dist`: Nav2 derives it from its local costmap; here
    1.5 m, shorter than any loop of the built-in paths, so a path crossing
    itself is followed in order.
    """

    desired_linear_vel: float = setting(0.5, "the linear speed wanted on a straight", "m/s", positive=True)
    lookahead_dist: float = setting(0.6, "the lookahead L when it is not scaled by speed", "m", positive=True)
    min_lookahead_dist: float = setting(0.3, "L's lower bound when scaled by speed", "m", positive=True)
    max_lookahead_dist: float = setting(0.9, "L's upper bound when scaled by speed", "m", positive=True)
    lookahead_time: float = setting(1.5, "L = |v| lookahead_time when scaled by speed", "s", positive=True)
    use_velocity_scaled_lookahead_dist: bool = setting(False, "scale the lookahead with the speed")
    min_approach_linear_velocity: float = setting(0.05, "the approach's lowest speed", "m/s", positive=True)
    approach_velocity_scaling_dist: float = setting(
        0.6, "remaining path length below which the robot slows for the goal", "m", positive=True
    )
    use_regulated_linear_velocity_scaling: bool = setting(True, "slow down on tight curvature")
    regulated_linear_scaling_min_radius: float = setting(
        0.9, "turning radius below which the speed is scaled down", "m", positive=True
    )
    regulated_linear_scaling_min_speed: float = setting(
        0.25, "the curvature regulation's lowest speed", "m/s", positive=True
    )
    use_rotate_to_heading: bool = setting(True, "turn on the spot when the carrot is far off the heading")
    rotate_to_heading_min_angle: float = setting(
        0.785,
        "how far off the heading the carrot must be to turn on the spot",
        "rad",
        low=0.0,
        high=math.pi,
        low_open=True,
        high_open=True,
    )
    rotate_to_heading_angular_vel: float = setting(1.8, "the turn on the spot's rate", "rad/s", positive=True)
    max_angular_accel: float = setting(3.2, "the turn's acceleration limit", "rad/s^2", positive=True)
    max_robot_pose_search_dist: float = setting(
        1.5, "how far along the path the progress point is searched", "m", positive=True
    )
    goal_tolerance: float = setting(
        0.03, "distance to the path's end at which the tracking is done", "m", positive=True
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.min_lookahead_dist > self.max_lookahead_dist:
            raise ValueError(
                f"PursuitSettings.min_lookahead_dist ({self.min_lookahead_dist} m) must not exceed "
                f"max_lookahead_dist ({self.max_lookahead_dist} m)"
            )


@dataclass(frozen=True, slots=True)
class TrackerSettings(Frozen):
    """How continuous tracking runs: its control rate, its estimation window, its pursuit."""

    control_rate: float = setting(
        20.0, "control ticks per second", "Hz", low=0.0, high=MAX_CONTROL_RATE, low_open=True
    )
    update_window: float = setting(
        0.5,
        "the estimator is updated once per window this long, from the positions and encoders at its ends",
        "s",
        low=0.0,
        high=MAX_UPDATE_WINDOW,
        low_open=True,
    )
    pursuit: PursuitSettings = nested(PursuitSettings, "regulated pure pursuit's parameters (Nav2's names)")

    def __post_init__(self) -> None:
        validate(self)
        if self.update_window * self.control_rate < 1.0 - 1e-9:
            raise ValueError(
                f"TrackerSettings.update_window ({self.update_window} s) must hold at least one "
                f"control tick (1 / control_rate = {1.0 / self.control_rate:g} s)"
            )
