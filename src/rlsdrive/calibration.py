"""UMBmark (Borenstein & Feng 1996): systematic odometry errors from two squares.

The robot drives an L x L square clockwise and counter-clockwise, several
times each, with its nominal model and no feedback. The end-position errors
(true minus believed) give two error angles, from which the wheel-diameter
ratio E_d and the wheelbase error E_b follow (the formulas and their signs in
our frame are restated in the project's UMBMARK notes):

    alpha = (x_cw + x_ccw) / (-4 L)      type A: wheelbase
    beta  = (x_cw - x_ccw) / (-4 L)      type B: unequal wheels
    R     = (L / 2) / sin(beta / 2)
    E_d   = (R + b/2) / (R - b/2)        = D_R / D_L
    E_b   = (pi/2) / (pi/2 - alpha)      b_actual = E_b b_nominal
    c_L   = 2 / (E_d + 1),  c_R = 2 / (1/E_d + 1)

alpha > 0: the robot under-turns (E_b > 1); beta > 0: the straight legs curve
left (E_d > 1). In the improved kinematic model the correction is
alpha = c_R, beta = c_L, gamma = c_R / E_b, psi = c_L / E_b.

The formulas are first order in the error angles. `umbmark_exact` solves the
same measurements without that approximation: it finds the E_d, E_b (and the
scale of the driven legs) for which the exact-arc motion of the squares, as
commanded, ends where the robot ended.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from rlsdrive import checks
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose, RobotGeometry
from rlsdrive.kinematics import body_velocity, integrate_pose, wheel_speeds

__all__ = [
    "CORRECTIONS",
    "DIRECTIONS",
    "MAX_UMBMARK_RUNS",
    "UMBMARK_SIDES",
    "Correction",
    "SquareRun",
    "UmbmarkRecord",
    "UmbmarkResult",
    "UmbmarkSettings",
    "leg_lengths",
    "square_corners",
    "umbmark_correction",
    "umbmark_exact",
]

DIRECTIONS = ("cw", "ccw")


UMBMARK_SIDES = (0.25, 50.0)
"""m: the squares' sides that make sense (Borenstein and Feng use 4 m)."""

MAX_UMBMARK_RUNS = 100
"""Squares per direction at most."""


class Correction(StrEnum):
    """How the squares are solved: exactly (`umbmark_exact`) or with the first-order formulas."""

    EXACT = "exact"
    FIRST_ORDER = "first-order"


CORRECTIONS = tuple(Correction)


@dataclass(frozen=True, slots=True)
class UmbmarkSettings:
    """The procedure's settings (defaults: Borenstein & Feng's 4 m, 5 + 5 runs, slow).

    Attributes
    ----------
    side : float
        L, in m.
    runs : int
        Runs per direction.
    linear_speed : float
        Speed on the legs, in m/s.
    angular_speed : float
        Turning rate at the corners, in rad/s.
    correction : str
        ``"exact"`` (default): `umbmark_exact` with the measured legs;
        ``"first-order"``: Borenstein & Feng's formulas with the nominal side.
    """

    side: float = 4.0
    runs: int = 5
    linear_speed: float = 0.2
    angular_speed: float = math.pi / 4
    correction: Correction = Correction.EXACT

    def __post_init__(self) -> None:
        checks.in_range("UmbmarkSettings", "side", self.side, *UMBMARK_SIDES, "m")
        checks.positive("UmbmarkSettings", "linear_speed", self.linear_speed, "m/s")
        checks.positive("UmbmarkSettings", "angular_speed", self.angular_speed, "rad/s")
        checks.in_range("UmbmarkSettings", "runs", self.runs, 1, MAX_UMBMARK_RUNS)
        if self.correction not in CORRECTIONS:
            raise ValueError(
                f"UmbmarkSettings.correction must be one of {', '.join(CORRECTIONS)}, got {self.correction!r}"
            )
        object.__setattr__(self, "correction", Correction(self.correction))


@dataclass(frozen=True, slots=True)
class UmbmarkResult:
    """The UMBmark correction.

    Attributes
    ----------
    alpha, beta : float
        Type A and type B error angles, in rad.
    radius : float
        Signed radius R of the curved "straight" legs, in m (inf when beta = 0).
    e_d : float
        Wheel-diameter ratio E_d = D_R / D_L.
    e_b : float
        Wheelbase error E_b = b_actual / b_nominal.
    c_l, c_r : float
        Correction factors of the left and right wheel diameters.
    e_max_syst : float
        Benchmark figure max(|cg_cw|, |cg_ccw|), in m.
    cg_cw, cg_ccw : (float, float)
        Centres of gravity of the clockwise and counter-clockwise errors, in m.
    params : KinematicParams
        (c_R, c_L, c_R / E_b, c_L / E_b): Borenstein and Feng's correction,
        which keeps the mean wheel diameter.
    leg_scale : float
        Driven leg length over the nominal side, found by `umbmark_exact` from
        the measured legs; 1 when not measured (the first-order formulas).
    """

    alpha: float
    beta: float
    radius: float
    e_d: float
    e_b: float
    c_l: float
    c_r: float
    e_max_syst: float
    cg_cw: tuple[float, float]
    cg_ccw: tuple[float, float]
    params: KinematicParams
    leg_scale: float = 1.0

    @property
    def scaled_params(self) -> KinematicParams:
        """The correction with the measured scale: (s c_R, s c_L, c_R / E_b, c_L / E_b).

        The legs give the mean wheel diameter (s), the legs' curvature the
        ratio of the two (E_d), hence both radii; the turns give the yaw per
        wheel turn, which already holds s (gamma = c_R / E_b, E_b measuring
        the turns' deficit whatever its cause: wheelbase, radii, scrub). What
        the squares cannot separate is the wheelbase from the radii in the
        turns, and the slip of a given speed from the geometry.
        """
        return _true_params(self.e_d, self.e_b, self.leg_scale)


def _centre(errors: Sequence[tuple[float, float]], name: str) -> tuple[float, float]:
    if len(errors) == 0:
        raise ValueError(f"no {name} runs: UMBmark needs at least one run in each direction")
    for i, (x, y) in enumerate(errors):
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"{name} run {i}: end-position error ({x!r}, {y!r}) m is not finite")
    return (
        sum(x for x, _ in errors) / len(errors),
        sum(y for _, y in errors) / len(errors),
    )


def umbmark_correction(
    cw_errors: Sequence[tuple[float, float]],
    ccw_errors: Sequence[tuple[float, float]],
    side: float,
    wheelbase: float,
) -> UmbmarkResult:
    """UMBmark correction from the end-position errors of the two squares.

    Parameters
    ----------
    cw_errors, ccw_errors : sequence of (x, y)
        End-position errors of the clockwise and counter-clockwise runs,
        true minus believed, in m, in the frame of the start pose (x along the
        first leg, y to its left).
    side : float
        L, the square's side, in m (> 0).
    wheelbase : float
        The nominal wheelbase b, in m (> 0).

    Returns
    -------
    UmbmarkResult

    Raises
    ------
    ValueError
        No runs, non-finite errors or sizes, or errors so large that the
        first-order formulas break down (|alpha| >= pi/2, |R| <= b/2).
    """
    for name, value in (("side", side), ("wheelbase", wheelbase)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be > 0, got {value!r} m")
    x_cw, y_cw = _centre(cw_errors, "clockwise")
    x_ccw, y_ccw = _centre(ccw_errors, "counter-clockwise")
    # alpha = (x_cw + x_ccw) / (-4 L),  beta = (x_cw - x_ccw) / (-4 L)
    alpha = (x_cw + x_ccw) / (-4.0 * side)
    beta = (x_cw - x_ccw) / (-4.0 * side)
    if abs(alpha) >= 0.5 * math.pi:
        raise ValueError(f"type A error angle {math.degrees(alpha):.1f} deg is beyond UMBmark's reach")
    half = 0.5 * wheelbase
    if beta == 0.0:
        # Straight legs really straight: R is infinite and E_d = 1 exactly.
        radius, e_d = math.inf, 1.0
    else:
        # R = (L/2) / sin(beta/2), signed
        radius = 0.5 * side / math.sin(0.5 * beta)
        if abs(radius) <= half:
            raise ValueError(f"curvature radius {radius:.3f} m is within the wheelbase: errors too large")
        # E_d = (R + b/2) / (R - b/2)
        e_d = (radius + half) / (radius - half)
    # E_b = (pi/2) / (pi/2 - alpha)
    e_b = (0.5 * math.pi) / (0.5 * math.pi - alpha)
    return _result(alpha, beta, radius, e_d, e_b, (x_cw, y_cw), (x_ccw, y_ccw))


def _result(
    alpha: float,
    beta: float,
    radius: float,
    e_d: float,
    e_b: float,
    cg_cw: tuple[float, float],
    cg_ccw: tuple[float, float],
    leg_scale: float = 1.0,
) -> UmbmarkResult:
    c_l, c_r = _diameter_corrections(e_d)
    return UmbmarkResult(
        alpha=alpha,
        beta=beta,
        radius=radius,
        e_d=e_d,
        e_b=e_b,
        c_l=c_l,
        c_r=c_r,
        e_max_syst=max(math.hypot(*cg_cw), math.hypot(*cg_ccw)),
        cg_cw=cg_cw,
        cg_ccw=cg_ccw,
        params=KinematicParams(c_r, c_l, c_r / e_b, c_l / e_b),
        leg_scale=leg_scale,
    )


def _diameter_corrections(e_d: float) -> tuple[float, float]:
    """c_L = 2 / (E_d + 1), c_R = 2 / (1/E_d + 1)."""
    return 2.0 / (e_d + 1.0), 2.0 / (1.0 / e_d + 1.0)


def _true_params(e_d: float, e_b: float, scale: float) -> KinematicParams:
    # Wheels D_R = D 2E_d/(E_d+1), D_L = D 2/(E_d+1), both scaled by `scale`; turns
    # by (pi/2)/E_b for a commanded quarter turn: gamma = c_R/E_b, psi = c_L/E_b.
    c_l, c_r = _diameter_corrections(e_d)
    return KinematicParams(scale * c_r, scale * c_l, c_r / e_b, c_l / e_b)


def square_corners(
    direction: str,
    e_d: float,
    e_b: float,
    side: float,
    wheelbase: float,
    *,
    scale: float = 1.0,
    driven_with: KinematicParams | None = None,
) -> list[Pose]:
    """Where a robot with wheel errors E_d, E_b drives the UMBmark square, exactly.

    The square is commanded as the procedure does: four legs of `side` and
    four quarter turns on the spot, right (``cw``) or left (``ccw``), from the
    origin heading +x, with the model `driven_with` (nominal by default). The
    robot's wheels are in the ratio E_d, its turns scale by 1/E_b, and its
    legs by `scale` (the mean wheel diameter over the nominal one); every
    motion is an exact arc.

    Returns
    -------
    list of Pose
        The start, the four corners reached after each leg (before turning),
        and the end after the last turn.
    """
    if direction not in ("cw", "ccw"):
        raise ValueError(f"direction must be 'cw' or 'ccw', got {direction!r}")
    unit = RobotGeometry(1.0, 1.0, wheelbase, 1e12, 1.0)
    truth = _true_params(e_d, e_b, scale)

    def move(pose: Pose, command: BodyVelocity) -> Pose:
        actual = body_velocity(wheel_speeds(command, unit, driven_with), unit, truth)
        return integrate_pose(pose, actual, 1.0)

    turn = BodyVelocity(0.0, (-0.5 if direction == "cw" else 0.5) * math.pi)
    leg = BodyVelocity(side, 0.0)
    pose = Pose(0.0, 0.0, 0.0)
    corners = [pose]
    for k in range(4):
        if k > 0:
            pose = move(pose, turn)
        pose = move(pose, leg)
        corners.append(pose)
    corners.append(move(pose, turn))
    return corners


def leg_lengths(corners: Sequence[Pose]) -> list[float]:
    """The four legs of a square, corner to corner, in m, from its start and four corners.

    Anything after the fifth pose (the end after the last turn) is ignored.
    """
    if len(corners) < 5:
        raise ValueError(f"a square has a start and four corners, got {len(corners)} poses")
    return [math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(corners[:5])]


def _mean_leg(corners: Sequence[Pose]) -> float:
    return sum(leg_lengths(corners)) / 4.0


def umbmark_exact(
    cw_errors: Sequence[tuple[float, float]],
    ccw_errors: Sequence[tuple[float, float]],
    side: float,
    wheelbase: float,
    *,
    leg_length: float | None = None,
    driven_with: KinematicParams | None = None,
) -> UmbmarkResult:
    """UMBmark's correction without its first-order approximation.

    Finds the E_d and E_b for which the exact motion of the two squares, as
    commanded (`square_corners`), ends at the two measured centres of gravity,
    by least squares over their four coordinates. With `leg_length`, the mean
    measured distance between consecutive corners, the legs' scale is solved
    for as well (a robot whose wheels are larger than nominal drives longer
    legs, and its end errors grow with them); without it the legs are taken to
    be `side` long. UMBmark does not calibrate the overall scale: the result's
    parameters keep the mean diameter, as the first-order formulas do, and the
    scale found is reported as ``leg_scale``.

    Parameters
    ----------
    cw_errors, ccw_errors, side, wheelbase
        As for `umbmark_correction`.
    leg_length : float, optional
        Mean measured leg length (corner to corner), in m (> 0).
    driven_with : KinematicParams, optional
        The model the squares were driven with (nominal by default). The
        answer is the robot's own E_d and E_b whatever the model driven with,
        whereas the first-order formulas give the error left by that model.

    Returns
    -------
    UmbmarkResult
        alpha and beta are the first-order angles equivalent to the solution
        (the formulas of `umbmark_correction` run backwards).

    Raises
    ------
    ValueError
        Bad input as for `umbmark_correction`, or no solution found.
    """
    first = umbmark_correction(cw_errors, ccw_errors, side, wheelbase)
    if leg_length is not None and not (math.isfinite(leg_length) and leg_length > 0.0):
        raise ValueError(f"leg_length must be > 0, got {leg_length!r} m")
    target = np.array([*first.cg_cw, *first.cg_ccw])

    def unpack(v: np.ndarray) -> tuple[float, float, float]:
        return float(v[0]), float(v[1]), float(v[2]) if leg_length is not None else 1.0

    def residuals(v: np.ndarray) -> np.ndarray[tuple[int], np.dtype[np.float64]]:
        e_d, e_b, scale = unpack(v)
        if not (e_d > 0.0 and e_b > 0.0 and scale > 0.0):
            return np.full(5 if leg_length is not None else 4, 1e3)
        cw = square_corners("cw", e_d, e_b, side, wheelbase, scale=scale, driven_with=driven_with)
        ccw = square_corners("ccw", e_d, e_b, side, wheelbase, scale=scale, driven_with=driven_with)
        out = [cw[-1].x, cw[-1].y, ccw[-1].x, ccw[-1].y] - target
        if leg_length is None:
            return out
        return np.append(out, 0.5 * (_mean_leg(cw) + _mean_leg(ccw)) - leg_length)

    start = [first.e_d, first.e_b] + ([leg_length / side] if leg_length is not None else [])
    solution = least_squares(residuals, np.array(start), method="lm", xtol=1e-14, ftol=1e-14)
    e_d, e_b, scale = unpack(solution.x)
    if not (solution.success and e_d > 0.0 and e_b > 0.0 and scale > 0.0):
        raise ValueError(f"no exact UMBmark solution from these errors ({solution.message})")
    half = 0.5 * wheelbase
    # The first-order relations backwards: E_d = (R + b/2)/(R - b/2), R = (L/2)/sin(beta/2),
    # E_b = (pi/2)/(pi/2 - alpha).
    radius = math.inf if e_d == 1.0 else half * (e_d + 1.0) / (e_d - 1.0)
    chord = 0.5 * side / radius
    if abs(chord) > 1.0:
        raise ValueError(f"curvature radius {radius:.3f} m is shorter than half the side: errors too large")
    beta = 2.0 * math.asin(chord)
    alpha = 0.5 * math.pi - 0.5 * math.pi / e_b
    return _result(alpha, beta, radius, e_d, e_b, first.cg_cw, first.cg_ccw, scale)


@dataclass(frozen=True, slots=True)
class SquareRun:
    """One square: measured start and end, end-position error (m, start frame), legs (m)."""

    direction: str
    index: int
    start: Pose
    end: Pose
    error: tuple[float, float]
    legs: tuple[float, ...] = ()


@dataclass(frozen=True, slots=True)
class UmbmarkRecord:
    """All squares of one procedure and the correction they give.

    ``result`` is the correction of ``settings.correction``; ``first_order``
    is Borenstein & Feng's, kept for reference (the same when that is the
    setting). ``seed`` is the simulator's seed (None on a real robot).
    """

    settings: UmbmarkSettings
    params: KinematicParams
    runs: tuple[SquareRun, ...]
    result: UmbmarkResult
    first_order: UmbmarkResult
    seed: int | None = None

    def errors(self, direction: str) -> list[tuple[float, float]]:
        """End-position errors of one direction."""
        return [r.error for r in self.runs if r.direction == direction]

    @property
    def leg_length(self) -> float | None:
        """Mean measured leg length, in m (None when no run measured its legs)."""
        legs = [leg for r in self.runs for leg in r.legs]
        return sum(legs) / len(legs) if legs else None

    @property
    def scaled_params(self) -> KinematicParams:
        """`UmbmarkResult.scaled_params` of the exact solution; with the first-order formulas, their
        correction with the mean measured leg over the side as the scale."""
        if self.settings.correction is Correction.EXACT or self.leg_length is None:
            return self.result.scaled_params
        r = self.result
        return _true_params(r.e_d, r.e_b, self.leg_length / self.settings.side)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (see docs/calibration.md)."""
        r = self.result
        data: dict[str, Any] = {} if self.seed is None else {"seed": self.seed}
        return data | {
            "settings": {
                "side_m": self.settings.side,
                "runs": self.settings.runs,
                "linear_speed_m_s": self.settings.linear_speed,
                "angular_speed_rad_s": self.settings.angular_speed,
                "correction": str(self.settings.correction),
            },
            "driven_with": self.params.to_dict(),
            "errors_m": {d: [list(e) for e in self.errors(d)] for d in DIRECTIONS},
            "leg_length_m": self.leg_length,
            "leg_scale": r.leg_scale,
            "alpha_rad": r.alpha,
            "beta_rad": r.beta,
            "radius_m": None if math.isinf(r.radius) else r.radius,
            "e_d": r.e_d,
            "e_b": r.e_b,
            "c_l": r.c_l,
            "c_r": r.c_r,
            "e_max_syst_m": r.e_max_syst,
            "cg_cw_m": list(r.cg_cw),
            "cg_ccw_m": list(r.cg_ccw),
            "params": r.params.to_dict(),
            "scaled_params": self.scaled_params.to_dict(),
            "first_order": {
                "e_d": self.first_order.e_d,
                "e_b": self.first_order.e_b,
                "params": self.first_order.params.to_dict(),
            },
        }
