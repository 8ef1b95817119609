"""Measured body velocity over a segment, from the poses before and after it (SPEC §5)."""

from __future__ import annotations

import math

from rlsdrive.angles import angle_diff
from rlsdrive.datatypes import BodyVelocity, Pose
from rlsdrive.settings.choices import SpeedMeasure

__all__ = ["SpeedMeasure", "measure_velocity"]


def measure_velocity(
    before: Pose,
    after: Pose,
    duration: float,
    measure: SpeedMeasure = SpeedMeasure.SIGNED,
) -> BodyVelocity:
    """V_m and thetadot_m over a segment (thesis 3.6.1).

    Parameters
    ----------
    before, after : Pose
        Measured poses at the start and at the end of the segment.
    duration : float
        The segment's duration, in s (> 0).
    measure : SpeedMeasure
        ``signed`` (default): the displacement projected on the mean heading,
        which is unbiased when the robot barely moves (rotations) and negative
        when it backs up. ``unsigned``: the thesis's norm, whose noise floor is
        positive, so a rotation in place reads as a small forward speed.
        ``arc``: ``signed`` over sinc(turn / 2), the arc's length rather than
        its chord's (exact on a constant-curvature arc).

    Returns
    -------
    BodyVelocity
        V_m in m/s, thetadot_m in rad/s.
    """
    if not (duration > 0.0 and math.isfinite(duration)):
        raise ValueError(f"duration must be > 0, got {duration!r} s")
    dx = after.x - before.x
    dy = after.y - before.y
    turn = angle_diff(after.theta, before.theta)
    if measure is SpeedMeasure.UNSIGNED:
        distance = math.hypot(dx, dy)
    else:
        mean_heading = before.theta + 0.5 * turn
        distance = dx * math.cos(mean_heading) + dy * math.sin(mean_heading)
        if measure is SpeedMeasure.ARC and turn != 0.0:
            # chord = arc sinc(turn / 2) on an arc of constant curvature
            distance /= math.sin(0.5 * turn) / (0.5 * turn)
    # V_m = distance / dt,  thetadot_m = heading change / dt
    return BodyVelocity(distance / duration, turn / duration)
