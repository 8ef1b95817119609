"""Settings of continuous tracking: the control rate, the estimation window, regulated pure pursuit and
the model-predictive tracker."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.settings.declare import nested, setting, validate
from rlsdrive.values import Frozen

__all__ = ["MAX_CONTROL_RATE", "MAX_UPDATE_WINDOW", "MpcSettings", "PursuitSettings", "TrackerSettings"]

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
class MpcSettings(Frozen):
    """The model-predictive tracker's parameters (`rlsdrive.control.mpc`; docs/control.md).

    Nav2's MPPI names where it has them (`time_steps`, `model_dt`, `vx_max`,
    `wz_max`, `ax_max`, `az_max`); the weights are the costs' own. The motor
    lag's default is the X80Pro's wheel-speed loop (the simulator's
    `RobotPhysics.motor_time_constant`).
    """

    time_steps: int = setting(30, "steps of the prediction horizon", "1", low=2, high=200)
    model_dt: float = setting(0.05, "length of one prediction step", "s", positive=True)
    control_blocks: int = setting(
        10, "how many pieces the horizon's commands are held constant over (move blocking)", "1", low=1
    )
    iterations: int = setting(2, "Gauss-Newton iterations per control tick", "1", low=1, high=20)
    vx_max: float = setting(0.5, "the linear speed wanted on a straight, and its bound", "m/s", positive=True)
    wz_max: float = setting(1.9, "the yaw rate's bound", "rad/s", positive=True)
    ax_max: float = setting(3.0, "the linear acceleration's bound", "m/s^2", positive=True)
    az_max: float = setting(3.2, "the yaw acceleration's bound", "rad/s^2", positive=True)
    max_lateral_accel: float = setting(
        0.2, "the reference speed on a curve of curvature k is at most sqrt(this / k)", "m/s^2", positive=True
    )
    profile_accel: float = setting(
        1.0, "the reference speed's deceleration before corners and the goal", "m/s^2", positive=True
    )
    motor_time_constant: float = setting(0.05, "the wheels' first-order lag", "s", low=0.0)
    cross_track_weight: float = setting(400.0, "cost of the distance across the path", "1/m^2", low=0.0)
    along_track_weight: float = setting(
        20.0, "cost of falling behind or ahead of the reference", "1/m^2", low=0.0
    )
    heading_weight: float = setting(2.0, "cost of the heading's error to the path's", "1/rad^2", low=0.0)
    smoothness_weight: float = setting(
        0.5, "cost of a change of the commanded speeds from one block to the next", "s^2/m^2", low=0.0
    )
    corner_angle: float = setting(
        0.785,
        "a vertex turning more than this is a corner, turned on the spot",
        "rad",
        low=0.0,
        high=math.pi,
        low_open=True,
    )
    goal_tolerance: float = setting(
        0.03, "distance to the path's end at which the tracking is done", "m", positive=True
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.time_steps % self.control_blocks:
            raise ValueError(
                f"MpcSettings.time_steps ({self.time_steps}) must be a multiple of control_blocks "
                f"({self.control_blocks})"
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
    mpc: MpcSettings = nested(MpcSettings, "the model-predictive tracker's parameters")

    def __post_init__(self) -> None:
        validate(self)
        if self.update_window * self.control_rate < 1.0 - 1e-9:
            raise ValueError(
                f"TrackerSettings.update_window ({self.update_window} s) must hold at least one "
                f"control tick (1 / control_rate = {1.0 / self.control_rate:g} s)"
            )
