"""The X80Pro driver's settings: the robot's address, its wheels' wiring, the command rates and stops."""

from __future__ import annotations

from dataclasses import dataclass

from rlsdrive import checks

__all__ = ["X80Settings"]


@dataclass(frozen=True, slots=True)
class X80Settings:
    """Where the robot is and how its wheels are wired.

    Attributes
    ----------
    host, port : str, int
        The robot's WiFi module (factory default 192.168.0.201:10001).
    counts_per_rev : int
        Encoder counts per wheel revolution.
    invert_left, invert_right : bool
        Negate a wheel's command: the motors are mounted mirror-image, which
        one needs it must be checked on the robot.
    command_mode : str
        ``"position"`` (position-timed targets one horizon ahead) or
        ``"velocity"`` (see `rlsdrive.hw.x80`).
    position_horizon : float
        How far ahead each position target is, in s (0.05 to 1).
    position_ramp : float
        In position mode the wheels slow down to rest over the last
        `position_ramp` s of a drive (at most half of it), the same distance
        covered, in s.
    position_pid : (int, int, int) or None
        (Kp, Kd, Ki x 100) sent for both drive channels in position mode;
        None keeps the board's (the hardware notes' [L]: tune on the robot).
    command_rate : float
        Wheel commands per second while driving, in Hz (<= 50).
    link_timeout : float
        No datagram from the robot for this long (s) means the link is lost.
    stop_repeats, stop_followups, stop_spacing : int, int, float
        A stop is zero velocity sent `stop_repeats` times back to back (so
        they are out at once, whatever the scheduling), then `stop_followups`
        more, `stop_spacing` s apart.
    settle_timeout, settle_speed : float, int
        After a drive, wait at most `settle_timeout` s for both encoders to
        report at most `settle_speed` counts/s, so the pose is measured on a
        stopped robot, as the thesis did.
    dwell : float
        Then stand still this long (s), for the sensors' latency.
    """

    host: str = "192.168.0.201"
    port: int = 10001
    counts_per_rev: int = 756
    invert_left: bool = False
    invert_right: bool = True
    command_mode: str = "position"
    position_horizon: float = 0.25
    position_ramp: float = 0.25
    position_pid: tuple[int, int, int] | None = None
    command_rate: float = 20.0
    link_timeout: float = 1.0
    stop_repeats: int = 3
    stop_followups: int = 2
    stop_spacing: float = 0.02
    settle_timeout: float = 1.0
    settle_speed: int = 2
    dwell: float = 0.15

    def __post_init__(self) -> None:
        owner = "X80Settings"
        if not self.host:
            raise ValueError("X80Settings.host must name the robot's address")
        checks.in_range(owner, "port", self.port, 1, 65535)
        checks.in_range(owner, "counts_per_rev", self.counts_per_rev, 1, 1_000_000)
        checks.in_range(owner, "command_rate", self.command_rate, 0.0, 50.0, "Hz", low_open=True)
        checks.in_range(owner, "link_timeout", self.link_timeout, 0.01, 60.0, "s")
        checks.in_range(owner, "stop_repeats", self.stop_repeats, 1, 10)
        checks.in_range(owner, "stop_followups", self.stop_followups, 0, 10)
        checks.in_range(owner, "stop_spacing", self.stop_spacing, 0.0, 0.05, "s")
        if self.command_mode not in ("position", "velocity"):
            raise ValueError(
                f"X80Settings.command_mode must be 'position' or 'velocity', got {self.command_mode!r}"
            )
        checks.in_range(owner, "position_horizon", self.position_horizon, 0.05, 1.0, "s")
        checks.in_range(owner, "position_ramp", self.position_ramp, 0.0, 1.0, "s")
        if self.position_pid is not None:
            if len(self.position_pid) != 3:
                raise ValueError(
                    f"X80Settings.position_pid must be (Kp, Kd, Ki x 100), got {self.position_pid!r}"
                )
            for gain in self.position_pid:
                checks.in_range(owner, "position_pid", gain, 0, 65535)
        checks.in_range(owner, "settle_timeout", self.settle_timeout, 0.0, 60.0, "s", low_open=True)
        checks.in_range(owner, "settle_speed", self.settle_speed, 0, 10_000, "counts/s")
        checks.in_range(owner, "dwell", self.dwell, 0.0, 10.0, "s")
