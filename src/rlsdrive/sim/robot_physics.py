"""The simulated robot's physics: the real X80Pro behind the nominal geometry the controller believes in.

The plant is written in physical quantities (radii, wheel separation, loads, motor
lag), never in the estimator's alpha..psi: the kinematic parameters an
estimator finds on a simulated floor are an *outcome* of the physics.
`docs/simulation.md` gives the equations and the preset's values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive import checks
from rlsdrive.datatypes import GRAVITY, X80PRO, RobotGeometry

__all__ = ["X80_PHYSICS", "RobotPhysics"]


@dataclass(frozen=True, slots=True)
class RobotPhysics:
    """The real robot behind the nominal geometry.

    Attributes
    ----------
    geometry : RobotGeometry
        The nominal geometry the controller believes in.
    radius_error_right, radius_error_left : float
        Manufacturing error of each unloaded wheel radius, relative (0.002 = +0.2 %).
    wheel_separation_error : float
        Relative error of the nominal wheel separation: the true distance between the
        wheels' mid-planes is b (1 + error).
    caster_load_share : float
        Fraction of the weight carried by the caster, in [0, 1).
    load_imbalance : float
        Right-wheel load minus left-wheel load over their sum (battery placement).
    com_offset : float
        Centre of mass ahead (+) or behind (-) the wheel axle, in m.
    motor_time_constant : float
        First-order lag of the wheel-speed loop, in s.
    max_wheel_acceleration : float
        Acceleration limit of each wheel, in rad/s^2.
    encoder_counts : int
        Encoder counts per wheel revolution; speed commands are whole counts/s.
    timer_resolution : float
        Resolution of the motor board's timed commands, in s.
    wheel_width : float
        Width of a drive wheel's contact, in m (it carries the load on soft ground).
    """

    geometry: RobotGeometry
    radius_error_right: float
    radius_error_left: float
    wheel_separation_error: float
    caster_load_share: float
    load_imbalance: float
    com_offset: float
    motor_time_constant: float
    max_wheel_acceleration: float
    encoder_counts: int
    timer_resolution: float
    wheel_width: float

    def __post_init__(self) -> None:
        checks.number_fields(
            self, ("motor_time_constant", "max_wheel_acceleration", "timer_resolution", "wheel_width")
        )
        checks.in_range("RobotPhysics", "caster_load_share", self.caster_load_share, 0.0, 1.0, high_open=True)
        checks.in_range(
            "RobotPhysics", "load_imbalance", self.load_imbalance, -1.0, 1.0, low_open=True, high_open=True
        )
        checks.positive("RobotPhysics", "encoder_counts", self.encoder_counts)

    @property
    def count_quantum(self) -> float:
        """One encoder count, in rad: the step of the board's speed commands in rad/s (one count/s)."""
        return 2.0 * math.pi / self.encoder_counts

    def wheel_loads(self) -> tuple[float, float]:
        """Return the static normal loads (N_R, N_L) on the drive wheels, in N."""
        drive = self.geometry.mass * GRAVITY * (1.0 - self.caster_load_share)
        return 0.5 * drive * (1.0 + self.load_imbalance), 0.5 * drive * (1.0 - self.load_imbalance)


X80_PHYSICS = RobotPhysics(
    geometry=X80PRO,
    radius_error_right=0.0855 / 0.0825 - 1.0 + 0.001,
    radius_error_left=0.0855 / 0.0825 - 1.0 - 0.001,
    wheel_separation_error=0.287 / 0.28 - 1.0,
    caster_load_share=0.30,
    load_imbalance=0.08,
    com_offset=-0.04,
    motor_time_constant=0.05,
    max_wheel_acceleration=25.0,
    encoder_counts=756,
    timer_resolution=0.001,
    wheel_width=0.035,  # not in the thesis: the X80Pro's rubber tyres, about 3.5 cm wide
)
"""The simulated X80Pro.

The team's nominal geometry (r = 0.0825 m, b = 0.28 m) is not the robot's:
its unloaded wheels have the radius Dr Robot's own driver assumes (0.0855 m),
+/- 0.1 % between right and left (E_d = 1.002 on a rigid floor), and its wheel separation is
that driver's 0.287 m.
Its battery sits towards the right wheel.
"""
