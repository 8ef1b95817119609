"""Forward and inverse kinematics of a differential-drive robot, and pose integration.

The improved model of the thesis (SPEC §3, eq. 3.5-3.8), written with separate
wheel radii so unequal wheels can be described::

    V        = (alpha * r_R * phi_R + beta * r_L * phi_L) / 2
    thetadot = (gamma * r_R * phi_R - psi  * r_L * phi_L) / b

alpha = beta = gamma = psi = 1 is the classic model (eq. 3.1-3.4).
"""

from __future__ import annotations

import math

from rlsdrive.angles import wrap_angle
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose, RobotGeometry, WheelSpeeds

__all__ = [
    "SingularKinematicsError",
    "arc_displacement",
    "arc_from_heading",
    "body_velocity",
    "integrate_pose",
    "inverse",
    "inverse_unchecked",
    "rim_speeds",
    "saturate",
    "singular",
    "wheel_speeds",
]

# Relative size below which alpha*psi + beta*gamma counts as zero.
SINGULAR_TOLERANCE = 1e-9

# Below this |thetadot * duration| (rad) the arc is integrated with its Taylor expansion.
_SMALL_TURN = 1e-9


class SingularKinematicsError(ValueError):
    """The inverse kinematics has no unique solution (alpha*psi + beta*gamma ~ 0)."""


def rim_speeds(wheels: WheelSpeeds, geometry: RobotGeometry) -> tuple[float, float]:
    """Nominal rim speeds (r_R phi_R, r_L phi_L) of the two wheels, in m/s."""
    return geometry.wheel_radius_right * wheels.right, geometry.wheel_radius_left * wheels.left


def body_velocity(
    wheels: WheelSpeeds,
    geometry: RobotGeometry,
    params: KinematicParams | None = None,
) -> BodyVelocity:
    """Forward kinematics: body velocity produced by wheel speeds.

    Parameters
    ----------
    wheels : WheelSpeeds
        Wheel angular speeds phi_R, phi_L, in rad/s.
    geometry : RobotGeometry
        Nominal radii r_R, r_L (m) and wheel separation b (m).
    params : KinematicParams, optional
        {alpha, beta, gamma, psi}; the classic model when omitted.

    Returns
    -------
    BodyVelocity
        V in m/s and thetadot in rad/s.
    """
    p = params or KinematicParams.nominal()
    right, left = rim_speeds(wheels, geometry)
    # V = r/2 (alpha phi_R + beta phi_L)  (eq. 3.5)
    linear = 0.5 * (p.alpha * right + p.beta * left)
    # thetadot = r/b (gamma phi_R - psi phi_L)  (eq. 3.6)
    angular = (p.gamma * right - p.psi * left) / geometry.wheel_separation
    return BodyVelocity(linear, angular)


def wheel_speeds(
    velocity: BodyVelocity,
    geometry: RobotGeometry,
    params: KinematicParams | None = None,
) -> WheelSpeeds:
    """Inverse kinematics: the wheel speeds that give a wanted body velocity.

    No saturation is applied here; see `saturate`.

    Parameters
    ----------
    velocity : BodyVelocity
        Wanted V (m/s) and thetadot (rad/s).
    geometry : RobotGeometry
        Nominal radii r_R, r_L (m) and wheel separation b (m).
    params : KinematicParams, optional
        {alpha, beta, gamma, psi}; the classic model when omitted.

    Returns
    -------
    WheelSpeeds
        phi_R, phi_L in rad/s.

    Raises
    ------
    SingularKinematicsError
        If D = alpha*psi + beta*gamma is zero relative to its terms.
    """
    p = params or KinematicParams.nominal()
    right, left = inverse(
        velocity.linear,
        velocity.angular,
        p.alpha,
        p.beta,
        p.gamma,
        p.psi,
        geometry.wheel_radius_right,
        geometry.wheel_radius_left,
        geometry.wheel_separation,
    )
    return WheelSpeeds(right, left)


def inverse(
    v: float,
    w: float,
    alpha: float,
    beta: float,
    gamma: float,
    psi: float,
    r_right: float,
    r_left: float,
    b: float,
) -> tuple[float, float]:
    """`wheel_speeds` in plain floats: (phi_R, phi_L) in rad/s for V (m/s) and thetadot (rad/s).

    The one place eq. 3.27-3.28 are written (the fast estimator step calls it
    without building records). Raises `SingularKinematicsError` as `wheel_speeds` does.
    """
    if singular(alpha, beta, gamma, psi):
        raise SingularKinematicsError(
            "inverse kinematics is singular: alpha*psi + beta*gamma = "
            f"{alpha * psi + beta * gamma:.3g} for (alpha, beta, gamma, psi) = {(alpha, beta, gamma, psi)}"
        )
    return inverse_unchecked(v, w, alpha, beta, gamma, psi, r_right, r_left, b)


def singular(alpha: float, beta: float, gamma: float, psi: float) -> bool:
    """Whether D = alpha psi + beta gamma is too close to 0 to invert (`SINGULAR_TOLERANCE`)."""
    determinant = alpha * psi + beta * gamma
    scale = abs(alpha * psi) + abs(beta * gamma)
    return scale == 0.0 or abs(determinant) <= SINGULAR_TOLERANCE * scale


def inverse_unchecked(
    v: float,
    w: float,
    alpha: float,
    beta: float,
    gamma: float,
    psi: float,
    r_right: float,
    r_left: float,
    b: float,
) -> tuple[float, float]:
    """`inverse` where `singular` is known false (the compiled estimator step checks it first)."""
    determinant = alpha * psi + beta * gamma
    # phi_R = (2 V psi + beta b thetadot) / (r D)  (eq. 3.27)
    # phi_L = (2 V gamma - alpha b thetadot) / (r D)  (eq. 3.28)
    return (
        (2.0 * v * psi + beta * b * w) / (r_right * determinant),
        (2.0 * v * gamma - alpha * b * w) / (r_left * determinant),
    )


def saturate(wheels: WheelSpeeds, max_wheel_speed: float) -> WheelSpeeds:
    """Scale both wheel speeds down together so neither exceeds the limit.

    Scaling both by the same factor keeps their ratio, hence the path's
    curvature V/thetadot.

    Parameters
    ----------
    wheels : WheelSpeeds
        Wanted wheel speeds, in rad/s.
    max_wheel_speed : float
        Limit on |phi_R| and |phi_L|, in rad/s (> 0).

    Returns
    -------
    WheelSpeeds
        `wheels` itself if within the limit, else the scaled speeds.
    """
    if not max_wheel_speed > 0.0:
        raise ValueError(f"max_wheel_speed must be > 0, got {max_wheel_speed!r} rad/s")
    largest = wheels.largest
    if largest <= max_wheel_speed:
        return wheels
    factor = max_wheel_speed / largest
    return WheelSpeeds(wheels.right * factor, wheels.left * factor)


def integrate_pose(pose: Pose, velocity: BodyVelocity, duration: float) -> Pose:
    """Move a pose along the exact arc of a constant body velocity.

    Parameters
    ----------
    pose : Pose
        Start pose (m, m, rad).
    velocity : BodyVelocity
        Constant V (m/s) and thetadot (rad/s) over the step.
    duration : float
        Step length, in s (>= 0).

    Returns
    -------
    Pose
        The pose after `duration` seconds.
    """
    if not (math.isfinite(duration) and duration >= 0.0):
        raise ValueError(f"duration must be finite and >= 0, got {duration!r} s")
    turn = velocity.angular * duration
    dx, dy = arc_displacement(pose.theta, velocity.linear, velocity.angular, duration)
    return Pose(pose.x + dx, pose.y + dy, wrap_angle(pose.theta + turn))


def arc_displacement(theta: float, linear: float, angular: float, duration: float) -> tuple[float, float]:
    """World-frame displacement (dx, dy), in m, along the exact arc of a constant body velocity.

    Parameters
    ----------
    theta : float
        Heading at the start, in rad.
    linear, angular : float
        Constant V (m/s) and thetadot (rad/s).
    duration : float
        Step length, in s.
    """
    return arc_from_heading(theta, math.sin(theta), math.cos(theta), linear, angular, duration)


def arc_from_heading(
    theta: float, sin_theta: float, cos_theta: float, linear: float, angular: float, duration: float
) -> tuple[float, float]:
    """`arc_displacement`, given the start heading's sine and cosine too (a caller that has them)."""
    turn = angular * duration
    if abs(turn) < _SMALL_TURN:
        # Chord of a vanishing arc: the midpoint-heading formula is exact to O(turn^2).
        heading = theta + 0.5 * turn
        distance = linear * duration
        return distance * math.cos(heading), distance * math.sin(heading)
    # Exact arc of radius V/thetadot.
    radius = linear / angular
    return radius * (math.sin(theta + turn) - sin_theta), -radius * (math.cos(theta + turn) - cos_theta)
