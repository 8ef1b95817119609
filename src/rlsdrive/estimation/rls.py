"""Exponentially-weighted recursive least squares (thesis 3.4-3.6.2, Annex A).

Textbook letters are used inside this module: ``w`` the parameter vector,
``P`` the covariance, ``G`` the gain, ``u`` the regressor, ``lam`` the
forgetting factor.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["RecursiveLeastSquares", "check_settings"]

FloatArray = NDArray[np.float64]


def check_settings(lam: float, delta: float) -> None:
    """Refuse a forgetting factor outside (0, 1] or a regularisation that is not > 0, by name."""
    if not (0.0 < lam <= 1.0):
        raise ValueError(f"lam (forgetting factor) must be in (0, 1], got {lam!r}")
    if not (delta > 0.0 and math.isfinite(delta)):
        raise ValueError(f"delta (regularisation) must be > 0, got {delta!r}")


class RecursiveLeastSquares:
    """Recursive least squares for y = w . u with exponential forgetting.

    Minimises sum_k lam^(N-k) (y_k - w . u_k)^2 + lam^N delta |w - w0|^2.

    Parameters
    ----------
    initial : array_like, shape (n,)
        w(0), the initial parameter estimate.
    lam : float
        Forgetting factor lambda, 0 < lam <= 1 (1: no forgetting).
    delta : float
        Regularisation: P(0) = I / delta, delta > 0. A small delta trusts
        the data quickly.
    """

    def __init__(self, initial: ArrayLike, lam: float = 0.99, delta: float = 0.01) -> None:
        w0 = np.array(initial, dtype=np.float64).reshape(-1)
        if w0.size == 0 or not np.all(np.isfinite(w0)):
            raise ValueError(f"initial parameters must be a non-empty finite vector, got {w0!r}")
        check_settings(lam, delta)
        self._w = w0
        self._P = np.eye(w0.size) / delta
        self._lam = float(lam)
        self._updates = 0

    @property
    def w(self) -> FloatArray:
        """Current estimate w(k) (a copy)."""
        return self._w.copy()

    @property
    def P(self) -> FloatArray:
        """Current covariance P(k) (a copy)."""
        return self._P.copy()

    @property
    def lam(self) -> float:
        """Forgetting factor lambda."""
        return self._lam

    @property
    def updates(self) -> int:
        """Number of updates applied so far."""
        return self._updates

    def predict(self, u: ArrayLike) -> float:
        """Return the model's output w . u for a regressor `u`."""
        return float(self._w @ self._regressor(u))

    def update(self, u: ArrayLike, y: float) -> FloatArray:
        """Fold in one observation y = w . u + noise and return the new estimate.

        Parameters
        ----------
        u : array_like, shape (n,)
            Regressor u(k).
        y : float
            Measured output y_m(k).

        Returns
        -------
        ndarray, shape (n,)
            w(k) (a copy).
        """
        u_k = self._regressor(u)
        if not math.isfinite(y):
            raise ValueError(f"measurement y must be finite, got {y!r}")
        P_u = self._P @ u_k
        # G(k) = P(k-1) u(k) / (lambda + u(k)^T P(k-1) u(k))
        G = P_u / (self._lam + float(u_k @ P_u))
        # xi(k) = y_m(k) - w(k-1) . u(k)
        xi = y - float(self._w @ u_k)
        # w(k) = w(k-1) + G(k) xi(k)
        self._w = self._w + G * xi
        # P(k) = (P(k-1) - G(k) u(k)^T P(k-1)) / lambda, symmetrised against round-off
        P = (self._P - np.outer(G, P_u)) / self._lam
        self._P = 0.5 * (P + P.T)
        self._updates += 1
        return self._w.copy()

    def _regressor(self, u: ArrayLike) -> FloatArray:
        u_k = np.asarray(u, dtype=np.float64).reshape(-1)
        if u_k.shape != self._w.shape:
            raise ValueError(f"regressor must have {self._w.size} entries, got {u_k.size}")
        if not np.all(np.isfinite(u_k)):
            raise ValueError(f"regressor must be finite, got {u_k!r}")
        return u_k
