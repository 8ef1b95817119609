"""UMBmark's first-order formulas (Borenstein & Feng 1996): the correction from two squares' end errors.

The robot drives an L x L square clockwise and counter-clockwise, several
times each, with its nominal model and no feedback. The end-position errors
(true minus believed) give two error angles, from which the wheel-diameter
ratio E_d and the wheel separation error E_b follow (the formulas and their signs in
our frame are restated in the project's UMBMARK notes):

    alpha = (x_cw + x_ccw) / (-4 L)      type A: wheel separation
    beta  = (x_cw - x_ccw) / (-4 L)      type B: unequal wheels
    R     = (L / 2) / sin(beta / 2)
    E_d   = (R + b/2) / (R - b/2)        = D_R / D_L
    E_b   = (pi/2) / (pi/2 - alpha)      b_actual = E_b b_nominal
    c_L   = 2 / (E_d + 1),  c_R = 2 / (1/E_d + 1)

alpha > 0: the robot under-turns (E_b > 1); beta > 0: the straight legs curve
left (E_d > 1). In the improved kinematic model the correction is
alpha = c_R, beta = c_L, gamma = c_R / E_b, psi = c_L / E_b.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from rlsdrive.datatypes import KinematicParams

__all__ = ["UmbmarkResult", "umbmark_correction"]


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
        Wheel separation error E_b = b_actual / b_nominal.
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
        the turns' deficit whatever its cause: wheel separation, radii, scrub). What
        the squares cannot separate is the wheel separation from the radii in the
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
    wheel_separation: float,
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
    wheel separation : float
        The nominal wheel separation b, in m (> 0).

    Returns
    -------
    UmbmarkResult

    Raises
    ------
    ValueError
        No runs, non-finite errors or sizes, or errors so large that the
        first-order formulas break down (|alpha| >= pi/2, |R| <= b/2).
    """
    for name, value in (("side", side), ("wheel_separation", wheel_separation)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be > 0, got {value!r} m")
    x_cw, y_cw = _centre(cw_errors, "clockwise")
    x_ccw, y_ccw = _centre(ccw_errors, "counter-clockwise")
    # alpha = (x_cw + x_ccw) / (-4 L),  beta = (x_cw - x_ccw) / (-4 L)
    alpha = (x_cw + x_ccw) / (-4.0 * side)
    beta = (x_cw - x_ccw) / (-4.0 * side)
    if abs(alpha) >= 0.5 * math.pi:
        raise ValueError(f"type A error angle {math.degrees(alpha):.1f} deg is beyond UMBmark's reach")
    half = 0.5 * wheel_separation
    if beta == 0.0:
        # Straight legs really straight: R is infinite and E_d = 1 exactly.
        radius, e_d = math.inf, 1.0
    else:
        # R = (L/2) / sin(beta/2), signed
        radius = 0.5 * side / math.sin(0.5 * beta)
        if abs(radius) <= half:
            raise ValueError(
                f"curvature radius {radius:.3f} m is within the wheel separation: errors too large"
            )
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
