"""Heading hold: steering a translation from the localizer while it runs.

A translation aimed at heading theta_a is driven in slices; before each, the
localizer's pose theta_hat gives the correction::

    omega = clip(k (theta_a - theta_hat), +/- omega_max)        (H1)
    (phi_R, phi_L) = inverse kinematics(V, omega; alpha..psi)     (H2, eq. 3.27-3.28)

V is the translation's own speed and alpha..psi the parameters its command
was computed with, so the correction goes through the current kinematic
model; the result is saturated like every command (`kinematics.saturate`).
"""

from __future__ import annotations

from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose, RobotGeometry, WheelSpeeds
from rlsdrive.kinematics import body_velocity, saturate, wheel_speeds

__all__ = ["MAX_CORRECTION", "hold_heading"]

MAX_CORRECTION = 0.5
"""rad/s: the largest turn rate heading hold adds to a translation (omega_max of H1)."""


def hold_heading(
    wheels: WheelSpeeds,
    heading: float,
    estimate: Pose,
    params: KinematicParams,
    geometry: RobotGeometry,
    gain: float,
) -> WheelSpeeds:
    """The wheel speeds that keep the translation `wheels` at `heading` (rad), seen from `estimate`.

    Parameters
    ----------
    wheels : WheelSpeeds
        The translation's planned wheel speeds (rad/s).
    heading : float
        The heading it was aimed at, in rad.
    estimate : Pose
        The localizer's pose now (only its heading is used).
    params : KinematicParams
        The parameters the planned command was computed with.
    geometry : RobotGeometry
        Nominal radii, wheelbase and wheel-speed limit.
    gain : float
        k of (H1), in 1/s.
    """
    linear = body_velocity(wheels, geometry, params).linear
    omega = gain * angle_diff(heading, estimate.theta)  # (H1)
    omega = max(-MAX_CORRECTION, min(MAX_CORRECTION, omega))
    return saturate(
        wheel_speeds(BodyVelocity(linear, omega), geometry, params), geometry.max_wheel_speed
    )  # (H2)
