"""Heading hold: steering a translation from the localizer while it runs.

A translation aimed at heading theta_a is driven in slices of dt; before
each, the localizer's heading theta_hat gives the error e = theta_a -
theta_hat and the correction, proportional and integral::

    omega = clip(k e + (k^2 / 4) sum(e dt), +/- omega_max)      (H1)
    (phi_R, phi_L) = inverse kinematics(V, omega; alpha..psi)   (H2, eq. 3.27-3.28)

The heading obeys theta' = omega + d, d a drift the model does not know (an
asymmetry of the wheels): the integral term cancels a constant d, which a
proportional hold would leave as a heading error d / k, and k^2 / 4 makes
the loop s^2 + k s + k^2 / 4 critically damped. V is the translation's own
speed and alpha..psi the parameters its command was computed with, so the
correction goes through the current kinematic model; the result is
saturated like every command (`kinematics.saturate`).
"""

from __future__ import annotations

from rlsdrive import checks
from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose, RobotGeometry, WheelSpeeds
from rlsdrive.kinematics import body_velocity, saturate, wheel_speeds

__all__ = ["MAX_CORRECTION", "HeadingHold"]

MAX_CORRECTION = 0.5
"""rad/s: the largest turn rate heading hold adds to a translation (omega_max of H1)."""


class HeadingHold:
    """The steering of one translation (H1-H2); one per leg, it keeps the integral of the error.

    Parameters
    ----------
    wheels : WheelSpeeds
        The translation's planned wheel speeds (rad/s).
    heading : float
        The heading it was aimed at, in rad.
    params : KinematicParams
        The parameters the planned command was computed with.
    geometry : RobotGeometry
        Nominal radii, wheel separation and wheel-speed limit.
    gain : float
        k of (H1), in 1/s.
    """

    def __init__(
        self,
        wheels: WheelSpeeds,
        heading: float,
        params: KinematicParams,
        geometry: RobotGeometry,
        gain: float,
    ) -> None:
        checks.positive("HeadingHold", "gain", gain, "1/s")
        self._linear = body_velocity(wheels, geometry, params).linear
        self._heading = heading
        self._params = params
        self._geometry = geometry
        self._gain = gain
        self._integral = 0.0

    def steer(self, estimate: Pose, dt: float) -> WheelSpeeds:
        """Return the wheel speeds for the next `dt` s, the localizer's pose being `estimate`."""
        error = angle_diff(self._heading, estimate.theta)
        self._integral += error * dt
        k = self._gain
        omega = k * error + 0.25 * k * k * self._integral  # (H1)
        omega = max(-MAX_CORRECTION, min(MAX_CORRECTION, omega))
        ideal = wheel_speeds(BodyVelocity(self._linear, omega), self._geometry, self._params)  # (H2)
        return saturate(ideal, self._geometry.max_wheel_speed)
