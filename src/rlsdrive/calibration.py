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
        Wheelbase error E_b = b_actual / b_nominal.
    c_l, c_r : float
        Correction factors of the left and right wheel diameters.
    e_max_syst : float
        Benchmark figure max(|cg_cw|, |cg_ccw|), in m.
    cg_cw, cg_ccw : (float, float)
        Centres of gravity of the clockwise and counter-clockwise errors, in m.
    params : KinematicParams
        (c_R, c_L, c_R / E_b, c_L / E_b).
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
    c_l = 2.0 / (e_d + 1.0)
    c_r = 2.0 / (1.0 / e_d + 1.0)
    return UmbmarkResult(
        alpha=alpha,
        beta=beta,
        radius=radius,
        e_d=e_d,
        e_b=e_b,
        c_l=c_l,
        c_r=c_r,
        e_max_syst=max(math.hypot(x_cw, y_cw), math.hypot(x_ccw, y_ccw)),
        cg_cw=(x_cw, y_cw),
        cg_ccw=(x_ccw, y_ccw),
        params=KinematicParams(c_r, c_l, c_r / e_b, c_l / e_b),
    )
