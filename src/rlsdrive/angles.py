"""Angle arithmetic: the only place in rlsdrive where angles are wrapped.

Headings are radians, counter-clockwise from +x (ROS REP-103), wrapped to the
half-open interval (-pi, pi].
"""

from __future__ import annotations

import math

__all__ = ["angle_diff", "wrap_angle", "wrap_finite"]

_TWO_PI = 2.0 * math.pi


def wrap_angle(angle: float) -> float:
    """Wrap an angle to (-pi, pi].

    Parameters
    ----------
    angle : float
        Angle in rad, any value.

    Returns
    -------
    float
        The equivalent angle in rad, in (-pi, pi].

    Raises
    ------
    ValueError
        If `angle` is not finite.
    """
    if not math.isfinite(angle):
        raise ValueError(f"angle must be finite, got {angle!r} rad")
    return wrap_finite(angle)


def wrap_finite(angle: float) -> float:
    """`wrap_angle` of a finite angle, unchecked (for the compiled plant)."""
    if -math.pi < angle <= math.pi:
        return angle  # what fmod and the two tests below leave unchanged, without the division
    wrapped = math.fmod(angle, _TWO_PI)
    if wrapped <= -math.pi:
        wrapped += _TWO_PI
    elif wrapped > math.pi:
        wrapped -= _TWO_PI
    return wrapped


def angle_diff(a: float, b: float) -> float:
    """Smallest signed rotation from heading `b` to heading `a`, i.e. wrap(a - b).

    Parameters
    ----------
    a, b : float
        Headings in rad.

    Returns
    -------
    float
        a - b wrapped to (-pi, pi], in rad.
    """
    return wrap_angle(a - b)
