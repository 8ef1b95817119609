"""Nav2's rotate-to-heading step: turning on the spot towards a heading, shared by both trackers.

From the rate commanded last, w_0, towards an angle error e (rad), with the
turn's rate limit w_max and acceleration limit a_max, one control period dt::

    w = clamp(sign(e) w_max, w_0 - a_max dt, w_0 + a_max dt)          (R.1)
    |w| <= sqrt(2 a_max |e|)                                          (R.2)

(R.2) is the rate from which a_max stops the turn within e: the turn slows
down on its way to the heading and does not overshoot it. It is applied
after (R.1), as Nav2's regulated pure pursuit and rotation shim do, so it
may brake harder than a_max on the last period.
"""

from __future__ import annotations

import math

__all__ = ["rotate_rate"]


def rotate_rate(
    previous: float, error: float, rate: float, accel: float, dt: float, direction: float | None = None
) -> float:
    """Return the turn-on-the-spot rate in rad/s after `previous` towards an `error` rad off (R.1-R.2).

    Parameters
    ----------
    previous : float
        The rate commanded last, rad/s.
    error : float
        How far the wanted heading is, rad (positive: counter-clockwise).
    rate, accel : float
        The turn's rate limit w_max (rad/s) and acceleration limit a_max (rad/s^2).
    dt : float
        The control period, s.
    direction : float, optional
        The sign to turn with, where it is not `error`'s (a target straight behind keeps the turn's
        direction).
    """
    sign = math.copysign(1.0, error if direction is None else direction)
    step = accel * dt
    wanted = max(previous - step, min(previous + step, sign * rate))  # (R.1)
    stop = math.sqrt(2.0 * accel * abs(error))
    return sign * stop if abs(wanted) > stop else wanted  # (R.2)
