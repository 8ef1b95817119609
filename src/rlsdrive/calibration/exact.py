"""UMBmark without the first-order approximation: the squares driven exactly, solved by least squares.

The formulas of `rlsdrive.calibration.formulas` are first order in the error
angles. `umbmark_exact` solves the same measurements without that
approximation: it finds the E_d, E_b (and the scale of the driven legs) for
which the exact-arc motion of the squares, as commanded, ends where the robot
ended.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares

from rlsdrive.calibration.formulas import UmbmarkResult, _result, _true_params, umbmark_correction
from rlsdrive.datatypes import BodyVelocity, KinematicParams, Pose, RobotGeometry
from rlsdrive.kinematics import body_velocity, integrate_pose, wheel_speeds

__all__ = ["leg_lengths", "square_corners", "umbmark_exact"]


def square_corners(
    direction: str,
    e_d: float,
    e_b: float,
    side: float,
    wheel_separation: float,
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
    unit = RobotGeometry(1.0, 1.0, wheel_separation, 1e12, 1.0)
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
    """Return the four legs of a square, corner to corner, in m, from its start and four corners.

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
    wheel_separation: float,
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
    cw_errors, ccw_errors, side, wheel separation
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
    first = umbmark_correction(cw_errors, ccw_errors, side, wheel_separation)
    if leg_length is not None and not (math.isfinite(leg_length) and leg_length > 0.0):
        raise ValueError(f"leg_length must be > 0, got {leg_length!r} m")
    target = np.array([*first.cg_cw, *first.cg_ccw])

    def unpack(v: np.ndarray) -> tuple[float, float, float]:
        return float(v[0]), float(v[1]), float(v[2]) if leg_length is not None else 1.0

    def residuals(v: np.ndarray) -> np.ndarray[tuple[int], np.dtype[np.float64]]:
        e_d, e_b, scale = unpack(v)
        if not (e_d > 0.0 and e_b > 0.0 and scale > 0.0):
            return np.full(5 if leg_length is not None else 4, 1e3)
        cw = square_corners("cw", e_d, e_b, side, wheel_separation, scale=scale, driven_with=driven_with)
        ccw = square_corners("ccw", e_d, e_b, side, wheel_separation, scale=scale, driven_with=driven_with)
        out = np.asarray([cw[-1].x, cw[-1].y, ccw[-1].x, ccw[-1].y] - target, dtype=np.float64)
        if leg_length is None:
            return out
        return np.append(out, 0.5 * (_mean_leg(cw) + _mean_leg(ccw)) - leg_length)

    start = [first.e_d, first.e_b] + ([leg_length / side] if leg_length is not None else [])
    solution = least_squares(residuals, np.array(start), method="lm", xtol=1e-14, ftol=1e-14)
    e_d, e_b, scale = unpack(solution.x)
    if not (solution.success and e_d > 0.0 and e_b > 0.0 and scale > 0.0):
        raise ValueError(f"no exact UMBmark solution from these errors ({solution.message})")
    half = 0.5 * wheel_separation
    # The first-order relations backwards: E_d = (R + b/2)/(R - b/2), R = (L/2)/sin(beta/2),
    # E_b = (pi/2)/(pi/2 - alpha).
    radius = math.inf if e_d == 1.0 else half * (e_d + 1.0) / (e_d - 1.0)
    chord = 0.5 * side / radius
    if abs(chord) > 1.0:
        raise ValueError(f"curvature radius {radius:.3f} m is shorter than half the side: errors too large")
    beta = 2.0 * math.asin(chord)
    alpha = 0.5 * math.pi - 0.5 * math.pi / e_b
    return _result(alpha, beta, radius, e_d, e_b, first.cg_cw, first.cg_ccw, scale)
