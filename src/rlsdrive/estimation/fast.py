"""The thesis's estimator step in closed form: two 2x2 RLS updates and the inverse kinematics, in floats.

`RecursiveLeastSquares` is general (n parameters, numpy); the thesis's
estimator is two of size 2, where numpy's call overhead is most of the
cost. Written out for n = 2 with the same equations (eq. numbers of
`rlsdrive.estimation.rls`), with P symmetric (three numbers)::

    P u     = (p00 u0 + p01 u1,  p01 u0 + p11 u1)
    G       = P u / (lam + u . P u)                        gain
    xi      = y - w . u                                    a priori error
    w      += G xi
    P       = (P - G (P u)^T) / lam, symmetrised           (as the general one)

`kinematic_step` folds in one segment (both estimators) and returns the
wheel speeds for the next wanted body velocity through eq. 3.27-3.28
(`kinematics.inverse_unchecked`, the one place they are written), on a
state of fourteen floats. `FastKinematicStep` runs it in Python, or compiled by
numba from the same source (``compiled=True``, `rlsdrive.jit`). Both equal
`KinematicRLS` + `kinematics.wheel_speeds` to 1e-12
(`tests/estimation/test_fast.py`); `benchmarks/bench_estimator.py` times them
beside padasip's `FilterRLS` (the figures: docs/estimation.md).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from rlsdrive import jit, kinematics
from rlsdrive.datatypes import BodyVelocity, KinematicParams, RobotGeometry, WheelSpeeds
from rlsdrive.estimation.rls import check_settings
from rlsdrive.kinematics import inverse, inverse_unchecked, singular

__all__ = ["STATE_SIZE", "FastKinematicStep", "kinematic_step", "rls2_update"]

STATE_SIZE = 14
"""`kinematic_step`'s state: (w0, w1, p00, p01, p11) of the linear estimator (alpha, beta), the same of
the angular one (gamma, -psi), then its constants: lambda and the nominal r_R, r_L and b (m)."""


def rls2_update(
    w0: float, w1: float, p00: float, p01: float, p11: float, lam: float, u0: float, u1: float, y: float
) -> tuple[float, float, float, float, float]:
    """One observation y = w . u folded into (w0, w1, p00, p01, p11) (the equations above)."""
    pu0 = p00 * u0 + p01 * u1
    pu1 = p01 * u0 + p11 * u1
    denominator = lam + (u0 * pu0 + u1 * pu1)
    g0, g1 = pu0 / denominator, pu1 / denominator
    xi = y - (w0 * u0 + w1 * u1)
    return (
        w0 + g0 * xi,
        w1 + g1 * xi,
        (p00 - g0 * pu0) / lam,
        0.5 * ((p01 - g0 * pu1) / lam + (p01 - g1 * pu0) / lam),
        (p11 - g1 * pu1) / lam,
    )


def kinematic_step(
    state: Any,
    wheel_right: float,
    wheel_left: float,
    measured_linear: float,
    measured_angular: float,
    wanted_linear: float,
    wanted_angular: float,
) -> tuple[float, float, bool]:
    """Fold a segment driven at (`wheel_right`, `wheel_left`) rad/s that measured (V, thetadot) into
    `state` (`STATE_SIZE` floats, changed in place); return the wheel speeds for the wanted (V,
    thetadot) with the new estimate, and False (speeds 0) where the estimate is singular."""
    lam, r_right, r_left, b = state[10], state[11], state[12], state[13]
    rim_r, rim_l = r_right * wheel_right, r_left * wheel_left
    # u1 = [r_R phi_R, r_L phi_L] / 2, u2 = [r_R phi_R, r_L phi_L] / b (SPEC §6)
    state[0], state[1], state[2], state[3], state[4] = rls2_update(
        state[0], state[1], state[2], state[3], state[4], lam, rim_r / 2.0, rim_l / 2.0, measured_linear
    )
    state[5], state[6], state[7], state[8], state[9] = rls2_update(
        state[5], state[6], state[7], state[8], state[9], lam, rim_r / b, rim_l / b, measured_angular
    )
    alpha, beta, gamma, psi = state[0], state[1], state[5], -state[6]
    if singular(alpha, beta, gamma, psi):
        return 0.0, 0.0, False
    right, left = inverse_unchecked(
        wanted_linear, wanted_angular, alpha, beta, gamma, psi, r_right, r_left, b
    )
    return right, left, True


class FastKinematicStep:
    """The thesis's estimator (`KinematicRLS`) and the inverse kinematics, one call per segment.

    Parameters
    ----------
    geometry : RobotGeometry
        Nominal radii and wheel separation (m).
    lam, delta : float
        The two estimators' forgetting factor and regularisation.
    initial : KinematicParams, optional
        Initial estimate (all 1 by default).
    compiled : bool
        Run `kinematic_step` compiled by numba (the same results) instead of in Python.
    """

    __slots__ = ("_state", "_step")

    def __init__(
        self,
        geometry: RobotGeometry,
        lam: float = 0.99,
        delta: float = 0.01,
        initial: KinematicParams | None = None,
        compiled: bool = False,
    ) -> None:
        check_settings(lam, delta)
        start = initial or KinematicParams.nominal()
        p = 1.0 / delta
        values = [start.alpha, start.beta, p, 0.0, p, start.gamma, -start.psi, p, 0.0, p, lam]
        values += [geometry.wheel_radius_right, geometry.wheel_radius_left, geometry.wheel_separation]
        self._state: Any = np.array(values, dtype=float) if compiled else [float(v) for v in values]
        self._step: Callable[..., tuple[float, float, bool]] = _kernel() if compiled else kinematic_step

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        s = self._state
        return KinematicParams(float(s[0]), float(s[1]), float(s[5]), -float(s[6]))

    def step(self, wheels: WheelSpeeds, measured: BodyVelocity, wanted: BodyVelocity) -> WheelSpeeds:
        """Update both estimators from a segment driven at `wheels` that measured `measured`; return the
        wheel speeds (rad/s) for `wanted` with the new estimate (unsaturated). Raises
        `SingularKinematicsError` as `kinematics.inverse` does."""
        right, left, invertible = self._step(
            self._state,
            wheels.right,
            wheels.left,
            measured.linear,
            measured.angular,
            wanted.linear,
            wanted.angular,
        )
        if not invertible:
            p = self.params
            inverse(wanted.linear, wanted.angular, p.alpha, p.beta, p.gamma, p.psi, 1.0, 1.0, 1.0)
        return WheelSpeeds(right, left)


@cache
def _kernel() -> Callable[..., tuple[float, float, bool]]:
    """`kinematic_step` compiled (or loaded), once per process."""
    from numba import types as t

    jit.share((rls2_update, singular, inverse_unchecked), inline=(rls2_update, inverse_unchecked))
    f = t.float64
    signature = t.Tuple((f, f, t.boolean))(t.float64[::1], f, f, f, f, f, f)  # type: ignore[no-untyped-call]
    directory = jit.cache_directory("estimator", (kinematics, sys.modules[__name__]))
    return jit.compile_kernel(kinematic_step, signature, directory)  # type: ignore[no-any-return]
