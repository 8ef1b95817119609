"""What the X80Pro driver sends and when, pure: the wheel-command plans and the fixed-rate schedule.

A plan is a function of the time since a drive began (s) returning the packet
to send then (`x80_protocol`): a dithered velocity (`velocity_ticks`) or a
position-timed target one horizon ahead on a plan that slows to rest at the
end (`position_ticks`). `next_beat` keeps the re-sends on their beats.
"""

from __future__ import annotations

from collections.abc import Callable

from rlsdrive.dither import CountDither
from rlsdrive.hw import x80_protocol as x80

__all__ = ["next_beat", "position_ticks", "velocity_ticks"]


def next_beat(beat: float, period: float, now: float) -> tuple[float, bool]:
    """Return the beat after `beat` on a fixed-rate schedule of `period` s, and whether it was missed: one
    that `now` has already passed is due at once (`now`), never made up in a burst of sends."""
    beat += period
    return (beat, False) if beat > now else (now, True)


def velocity_ticks(right: float, left: float) -> Callable[[float], bytes]:
    """All-channel velocities of `right` and `left` counts/s, dithered between whole counts/s."""
    dither_right, dither_left = CountDither(right), CountDither(left)
    return lambda elapsed: x80.velocity_all(dither_left.next(1), dither_right.next(1))


def position_ticks(
    base: tuple[int, int],
    right: float,
    left: float,
    duration: float,
    horizon: float,
    ramp: float,
) -> Callable[[float], bytes]:
    """Position-timed targets for `right` and `left` counts/s over `duration` s from the encoder
    positions `base` (left, right), each `horizon` s ahead; the wheels slow to rest over the last
    `ramp` s (at most half the drive), the same distance covered."""
    base_left, base_right = base
    # The plan: the wanted speed, a little faster, then down to rest over the last `ramp`
    # seconds, with the same distance (speed x duration) as asked; the wheels stop at the end
    # instead of overshooting it.
    ramp = min(ramp, 0.5 * duration)
    peak = duration / (duration - 0.5 * ramp) if duration > 0.0 else 1.0

    def share(t: float) -> float:
        """Distance planned by time t, in units of (speed x 1 s)."""
        cruise = duration - ramp
        if t <= cruise or ramp == 0.0:
            return peak * min(t, duration)
        s = min(t, duration) - cruise
        return peak * (cruise + s - s * s / (2.0 * ramp))

    def tick(elapsed: float) -> bytes:
        ahead = min(elapsed + horizon, duration)
        # Where each wheel must be `ahead` s into the drive, reached over (ahead - elapsed) but
        # never less than 0.4 horizon: the last targets are approached, not lunged at.
        planned = share(ahead)
        target_left = round(base_left + left * planned) % x80.ENCODER_RANGE
        target_right = round(base_right + right * planned) % x80.ENCODER_RANGE
        reach = max(0.4 * horizon, ahead - elapsed)
        return x80.position_all(target_left, target_right, round(reach * 1000))

    return tick
