"""Frozen value types shared by every layer.

Every type validates itself on construction and raises `ValueError` naming the
offending field and its unit. All quantities are SI (m, s, rad, rad/s, kg). A
field takes any real number (numpy's floats and integers, as drivers return
them) and keeps it as a float; a bool is refused (it is no measurement).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rlsdrive.angles import wrap_angle
from rlsdrive.checks import positive, real, reals, shown
from rlsdrive.values import Frozen

__all__ = [
    "GRAVITY",
    "PLAUSIBLE_PARAMS",
    "X80PRO",
    "BodyVelocity",
    "DriveCommand",
    "EncoderReading",
    "KinematicParams",
    "MotionSample",
    "Point",
    "Pose",
    "RobotGeometry",
    "WheelSpeeds",
]


GRAVITY = 9.81
"""Standard gravity, in m/s^2."""

PLAUSIBLE_PARAMS = (0.5, 1.5)
"""The range in which each of alpha, beta, gamma, psi is physically plausible (a wheel
that rolls at half or one and a half times its nominal rim speed): the navigator's guard
and the robust estimator's projection both keep to it."""


def _distance(x0: float, y0: float, x1: float, y1: float) -> float:
    """Euclidean distance from (x0, y0) to (x1, y1), in m."""
    return math.hypot(x1 - x0, y1 - y0)


@dataclass(frozen=True, slots=True)
class Point(Frozen):
    """A position in the world frame.

    Attributes
    ----------
    x, y : float
        Coordinates in m.

    Examples
    --------
    >>> from rlsdrive import Point
    >>> Point(3.0, 4.0)
    Point(x=3.0, y=4.0)
    """

    x: float
    y: float

    def __post_init__(self) -> None:
        reals(self, "Point", ("x", "m"), ("y", "m"))

    def distance_to(self, other: Point) -> float:
        """Euclidean distance to `other`, in m."""
        return _distance(self.x, self.y, other.x, other.y)

    def bearing_to(self, other: Point) -> float:
        """Heading of the straight line from here to `other`, in rad, in (-pi, pi]."""
        return wrap_angle(math.atan2(other.y - self.y, other.x - self.x))


@dataclass(frozen=True, slots=True)
class Pose(Frozen):
    """A planar pose in the world frame.

    Attributes
    ----------
    x, y : float
        Position in m.
    theta : float
        Heading in rad, counter-clockwise from +x; wrapped to (-pi, pi] on construction.

    Examples
    --------
    >>> from rlsdrive import Pose
    >>> Pose(1.0, 2.0, 0.5).distance_to(Pose(1.0, 0.0, 0.0))
    2.0
    """

    x: float
    y: float
    theta: float

    def __post_init__(self) -> None:
        reals(self, "Pose", ("x", "m"), ("y", "m"))
        object.__setattr__(self, "theta", wrap_angle(real("Pose", "theta", self.theta, "rad")))

    @property
    def point(self) -> Point:
        """The position part of the pose."""
        return Point(self.x, self.y)

    def distance_to(self, other: Pose) -> float:
        """Euclidean distance between the two positions, in m (``self.point.distance_to(other.point)``)."""
        return _distance(self.x, self.y, other.x, other.y)


@dataclass(frozen=True, slots=True)
class WheelSpeeds(Frozen):
    """Wheel angular speeds; positive drives the robot forward.

    Attributes
    ----------
    right, left : float
        Angular speed of the right (R) and left (L) wheel, in rad/s.

    Examples
    --------
    >>> from rlsdrive import WheelSpeeds
    >>> WheelSpeeds(right=5.0, left=4.0)
    WheelSpeeds(right=5.0, left=4.0)
    """

    right: float
    left: float

    def __post_init__(self) -> None:
        reals(self, "WheelSpeeds", ("right", "rad/s"), ("left", "rad/s"))

    @property
    def largest(self) -> float:
        """The larger of the two magnitudes, in rad/s."""
        return max(abs(self.right), abs(self.left))


@dataclass(frozen=True, slots=True)
class BodyVelocity(Frozen):
    """The robot's body velocity (the thesis's V and thetadot).

    Attributes
    ----------
    linear : float
        Forward speed V, in m/s.
    angular : float
        Yaw rate thetadot, in rad/s, counter-clockwise positive.

    Examples
    --------
    A value checks itself, naming the field and the unit:

    >>> from rlsdrive import BodyVelocity
    >>> BodyVelocity(0.5, 0.0).linear
    0.5
    >>> BodyVelocity(float("nan"), 0.0)
    Traceback (most recent call last):
    ValueError: BodyVelocity.linear must be finite, got nan m/s
    """

    linear: float
    angular: float

    def __post_init__(self) -> None:
        reals(self, "BodyVelocity", ("linear", "m/s"), ("angular", "rad/s"))


@dataclass(frozen=True, slots=True)
class DriveCommand(Frozen):
    """Constant wheel speeds held for a duration, then a stop.

    Attributes
    ----------
    wheels : WheelSpeeds
        Commanded wheel speeds, in rad/s.
    duration : float
        How long to hold them, in s (> 0).

    Examples
    --------
    >>> from rlsdrive import DriveCommand, WheelSpeeds
    >>> DriveCommand(WheelSpeeds(5.0, 5.0), 2.0).duration
    2.0
    """

    wheels: WheelSpeeds
    duration: float

    def __post_init__(self) -> None:
        reals(self, "DriveCommand", ("duration", "s"))
        positive("DriveCommand", "duration", self.duration, "s")


@dataclass(frozen=True, slots=True)
class EncoderReading(Frozen):
    """How far each wheel has turned, as its encoder counts it: rotation, not ground distance.

    Attributes
    ----------
    right, left : float
        Wheel rotation since the encoders started, in rad (unwrapped, whole counts).
    time : float
        When the counts were read, in s (the reader's clock).
    """

    right: float
    left: float
    time: float

    def __post_init__(self) -> None:
        reals(self, "EncoderReading", ("right", "rad"), ("left", "rad"), ("time", "s"))


@dataclass(frozen=True, slots=True)
class RobotGeometry(Frozen):
    """Nominal geometry and limits of a differential-drive robot.

    Attributes
    ----------
    wheel_radius_right, wheel_radius_left : float
        Nominal wheel radii r_R, r_L, in m.
    wheel separation : float
        Distance b between the wheels' contact points, in m.
    max_wheel_speed : float
        Largest wheel angular speed the motors accept, in rad/s.
    mass : float
        Robot mass, in kg (used for kinetic energy).

    Examples
    --------
    The thesis's robot, `X80PRO`:

    >>> from rlsdrive import X80PRO
    >>> X80PRO.wheel_separation, X80PRO.max_linear_speed
    (0.28, 0.75)
    """

    wheel_radius_right: float
    wheel_radius_left: float
    wheel_separation: float
    max_wheel_speed: float
    mass: float

    def __post_init__(self) -> None:
        reals(self, "RobotGeometry", *_GEOMETRY_UNITS)
        positive("RobotGeometry", "wheel_radius_right", self.wheel_radius_right, "m")
        positive("RobotGeometry", "wheel_radius_left", self.wheel_radius_left, "m")
        positive("RobotGeometry", "wheel_separation", self.wheel_separation, "m")
        positive("RobotGeometry", "max_wheel_speed", self.max_wheel_speed, "rad/s")
        positive("RobotGeometry", "mass", self.mass, "kg")

    @property
    def wheel_radius(self) -> float:
        """Mean nominal wheel radius, in m."""
        return 0.5 * (self.wheel_radius_right + self.wheel_radius_left)

    @property
    def max_linear_speed(self) -> float:
        """Top forward speed, in m/s, reached with both wheels at the limit."""
        return self.max_wheel_speed * self.wheel_radius


_GEOMETRY_UNITS = (
    ("wheel_radius_right", "m"),
    ("wheel_radius_left", "m"),
    ("wheel_separation", "m"),
    ("max_wheel_speed", "rad/s"),
    ("mass", "kg"),
)

_X80_RADIUS = 0.0825
X80PRO = RobotGeometry(
    wheel_radius_right=_X80_RADIUS,
    wheel_radius_left=_X80_RADIUS,
    wheel_separation=0.28,
    max_wheel_speed=0.75 / _X80_RADIUS,
    mass=3.5,
)
"""The Dr Robot X80Pro of the thesis (SPEC §2): r = 0.0825 m, b = 0.28 m, 0.75 m/s, 3.5 kg."""


@dataclass(frozen=True, slots=True)
class KinematicParams(Frozen):
    """The thesis's kinematic parameters {alpha, beta, gamma, psi}.

    All equal to 1 is the classic model. alpha and beta scale the right and left
    wheel in the linear-speed equation, gamma and psi in the yaw-rate equation.

    Examples
    --------
    >>> from rlsdrive import KinematicParams
    >>> KinematicParams.nominal().as_tuple()
    (1.0, 1.0, 1.0, 1.0)
    """

    alpha: float
    beta: float
    gamma: float
    psi: float

    def __post_init__(self) -> None:
        reals(self, "KinematicParams", ("alpha", ""), ("beta", ""), ("gamma", ""), ("psi", ""))

    @classmethod
    def nominal(cls) -> KinematicParams:
        """Return the classic model, all four parameters equal to 1."""
        return cls(1.0, 1.0, 1.0, 1.0)

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(alpha, beta, gamma, psi)."""
        return (self.alpha, self.beta, self.gamma, self.psi)

    def to_dict(self) -> dict[str, float]:
        """``{"alpha": ..., "beta": ..., "gamma": ..., "psi": ...}`` (the form of every file)."""
        return {"alpha": self.alpha, "beta": self.beta, "gamma": self.gamma, "psi": self.psi}

    @classmethod
    def from_dict(cls, data: object) -> KinematicParams:
        """Inverse of `to_dict`; anything else (a list, a missing key, a string, a bool, an integer
        beyond the floats) raises `ValueError` naming the field."""
        if not isinstance(data, dict):
            raise ValueError(
                f"kinematic parameters must be a table of alpha, beta, gamma, psi, got {shown(data)}"
            )
        names = ("alpha", "beta", "gamma", "psi")
        missing = [n for n in names if n not in data]
        if missing:
            raise ValueError(f"kinematic parameters lack {', '.join(missing)}")
        return cls(*(real("KinematicParams", n, data[n]) for n in names))


@dataclass(frozen=True, slots=True)
class MotionSample(Frozen):
    """One measured segment, the input of a kinematic estimator.

    Attributes
    ----------
    wheels : WheelSpeeds
        Wheel speeds commanded during the segment, in rad/s.
    duration : float
        Commanded duration of the segment, in s (> 0).
    measured : BodyVelocity
        Body velocity measured over the segment (SPEC §5).
    before, after : Pose or None
        The measured poses at the segment's start and end, for the estimators
        that work on pose increments (SPEC §13); None when not given.

    Examples
    --------
    >>> from rlsdrive import BodyVelocity, MotionSample, WheelSpeeds
    >>> sample = MotionSample(WheelSpeeds(5.0, 5.0), 1.0, BodyVelocity(0.41, 0.0))
    >>> sample.measured.linear
    0.41
    """

    wheels: WheelSpeeds
    duration: float
    measured: BodyVelocity
    before: Pose | None = None
    after: Pose | None = None

    def __post_init__(self) -> None:
        reals(self, "MotionSample", ("duration", "s"))
        positive("MotionSample", "duration", self.duration, "s")
