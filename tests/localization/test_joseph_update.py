"""The filter's hand-written update (E6-E8) and gate quantiles (E7) against independent oracles.

The oracles: the textbook update written here with numpy in another order
(K from a solve, not an inverse), filterpy's `ExtendedKalmanFilter.update`
(which the filter used before, where filterpy is installed) and
scipy.stats' chi-square quantiles. The negative controls: the short form
P = (I - K H) P with a suboptimal gain fails the Joseph-form equality, and
the quantile of 1 degree of freedom from (1 + p) / 2 misses in the far tail.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.stats import chi2

from rlsdrive.localization.ekf import chi2_quantile, joseph_update

Array = NDArray[np.float64]
Case = tuple[Array, Array, Array, Array, Array]
Update = Callable[[Array, Array, Array, Array, Array], tuple[Array, Array, float]]
TOLERANCE = {"rtol": 1e-12, "atol": 1e-12}


def _cases(count: int = 200) -> Iterator[Case]:
    """Random well-conditioned (x, P, y, H, R): 4 or 8 states, 1 or 2 measured."""
    rng = np.random.default_rng(28)
    for index in range(count):
        n, m = (4, 8)[index % 2], (1, 2)[(index // 2) % 2]
        A = rng.normal(size=(n, n))
        P = A @ A.T / n + 0.1 * np.eye(n)
        B = rng.normal(size=(m, m))
        R = 0.1 * (B @ B.T / m + 0.1 * np.eye(m))
        yield rng.normal(size=(n, 1)), P, rng.normal(size=(m, 1)), rng.normal(size=(m, n)), R


def _textbook(case: Case, gain: float = 1.0) -> tuple[Array, Array, float]:
    """Return the update of `case` with `gain` times the optimal gain: state, Joseph covariance, d^2."""
    x, P, y, H, R = case
    S = H @ P @ H.T + R
    K = gain * np.linalg.solve(S, H @ P).T  # P, S symmetric: K^T = S^-1 H P
    I_KH = np.eye(len(x)) - K @ H
    return x + K @ y, I_KH @ P @ I_KH.T + K @ R @ K.T, float(y[:, 0] @ np.linalg.solve(S, y[:, 0]))


def _agrees(update: Update, gain: float = 1.0) -> bool:
    """Whether `update` gives the textbook Joseph-form update (with `gain`) on every case."""
    for case in _cases():
        got, expected = update(*case), _textbook(case, gain)
        for a, b in zip(got, expected, strict=True):
            if not np.allclose(a, b, **TOLERANCE):
                return False
    return True


def _short_form(gain: float) -> Update:
    """Return a wrong update: `gain` times the optimal gain, and P = (I - K H) P."""

    def update(x: Array, P: Array, y: Array, H: Array, R: Array) -> tuple[Array, Array, float]:
        S = H @ P @ H.T + R
        K = gain * P @ H.T @ np.linalg.inv(S)
        distance = float((y.T @ np.linalg.solve(S, y))[0, 0])
        return x + K @ y, (np.eye(len(x)) - K @ H) @ P, distance

    return update


def test_the_update_is_the_textbook_joseph_form() -> None:
    assert _agrees(joseph_update)
    for case in _cases(20):
        _, P, _ = joseph_update(*case)
        assert np.linalg.eigvalsh(0.5 * (P + P.T)).min() > 0.0


def test_the_short_form_with_a_suboptimal_gain_fails_the_joseph_form_equality() -> None:
    # The negative control: the same comparison rejects a wrong covariance. With the optimal gain
    # the short form equals the Joseph form (up to rounding); with any other only the Joseph form holds.
    assert _agrees(_short_form(1.0))
    assert not _agrees(_short_form(0.5), gain=0.5)
    # ... and it is the covariance that fails: the state of the wrong update is the textbook one.
    for case in _cases(20):
        np.testing.assert_allclose(_short_form(0.5)(*case)[0], _textbook(case, 0.5)[0], **TOLERANCE)


def test_the_update_is_filterpys_to_the_last_bit() -> None:
    kalman = pytest.importorskip("filterpy.kalman")
    for case in _cases():
        x, P, y, H, R = case
        reference = kalman.ExtendedKalmanFilter(dim_x=len(x), dim_z=len(y))
        reference.x, reference.P = x.copy(), P.copy()
        # z = y and a residual that returns it: the innovation is y itself, no z - H x to round.
        jacobian, measure = (lambda _x, h: h), (lambda state, h: h @ state)
        reference.update(y, jacobian, measure, R=R, args=(H,), hx_args=(H,), residual=lambda z, _h: z)
        state, covariance, _ = joseph_update(*case)
        assert np.array_equal(state, reference.x)
        assert np.array_equal(covariance, reference.P)


@pytest.mark.parametrize("p", [0.5, 0.9, 0.95, 0.99, 0.999, 0.999999, 1.0 - 1e-12])
@pytest.mark.parametrize("dof", [1, 2])
def test_the_gate_quantiles_are_scipys(p: float, dof: int) -> None:
    assert chi2_quantile(p, dof) == pytest.approx(float(chi2.ppf(p, dof)), rel=1e-12)


def test_the_quantile_from_one_plus_p_misses_in_the_far_tail() -> None:
    # The negative control of the comparison above: (1 + p) / 2 is rounded, 1 - p is exact.
    p = 0.999999
    naive = statistics.NormalDist().inv_cdf(0.5 * (1.0 + p)) ** 2
    assert naive != pytest.approx(float(chi2.ppf(p, 1)), rel=1e-12)


def test_the_quantiles_are_for_one_and_two_degrees_of_freedom_and_probabilities_below_one() -> None:
    with pytest.raises(ValueError, match="3 degrees of freedom"):
        chi2_quantile(0.99, 3)
    with pytest.raises(ValueError, match=r"chi2_quantile.p must be in \[0, 1\)"):
        chi2_quantile(1.0, 1)
    assert chi2_quantile(0.0, 1) == chi2_quantile(0.0, 2) == 0.0
