import numpy as np
import pytest

from rlsdrive.estimation.rls import RecursiveLeastSquares


def _data(n: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    U = rng.normal(size=(n, 3))
    w_true = np.array([0.8, -1.3, 2.0])
    y = U @ w_true + rng.normal(0.0, 0.1, n)
    return U, y, w_true


def test_rls_without_forgetting_equals_regularised_batch_least_squares() -> None:
    U, y, _ = _data(40)
    w0, delta = np.array([1.0, 1.0, 1.0]), 0.5
    rls = RecursiveLeastSquares(w0, lam=1.0, delta=delta)
    for u, target in zip(U, y, strict=True):
        rls.update(u, target)
    # argmin sum (y - U w)^2 + delta |w - w0|^2
    batch = np.linalg.solve(U.T @ U + delta * np.eye(3), U.T @ y + delta * w0)
    np.testing.assert_allclose(rls.w, batch, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rls.P, np.linalg.inv(U.T @ U + delta * np.eye(3)), rtol=1e-8)


def test_rls_with_forgetting_equals_weighted_batch_least_squares() -> None:
    U, y, _ = _data(30)
    lam, delta, w0 = 0.9, 0.1, np.zeros(3)
    rls = RecursiveLeastSquares(w0, lam=lam, delta=delta)
    for u, target in zip(U, y, strict=True):
        rls.update(u, target)
    n = len(y)
    weights = lam ** np.arange(n - 1, -1, -1)
    A = (U.T * weights) @ U + lam**n * delta * np.eye(3)
    batch = np.linalg.solve(A, (U.T * weights) @ y)
    np.testing.assert_allclose(rls.w, batch, rtol=1e-9)


def test_noise_free_rls_recovers_the_parameters() -> None:
    rng = np.random.default_rng(3)
    w_true = np.array([1.07, 0.94])
    rls = RecursiveLeastSquares([1.0, 1.0], lam=0.99, delta=0.01)
    for _ in range(50):
        u = rng.normal(size=2)
        rls.update(u, float(u @ w_true))
    # Only the prior's weight lambda^N delta remains (0.99^50 * 0.01 against 50 samples).
    np.testing.assert_allclose(rls.w, w_true, atol=2e-5)
    assert rls.updates == 50


def test_forgetting_tracks_a_parameter_change() -> None:
    rng = np.random.default_rng(4)
    rls = RecursiveLeastSquares([0.0], lam=0.9, delta=1.0)
    for k in range(200):
        u = rng.normal(size=1)
        rls.update(u, float(u[0] * (1.0 if k < 100 else 2.0)))
    # The 100 samples before the change weigh 0.9^100 = 2.7e-5 of the total.
    assert rls.w[0] == pytest.approx(2.0, abs=1e-4)


def test_covariance_stays_symmetric() -> None:
    U, y, _ = _data(100)
    rls = RecursiveLeastSquares(np.zeros(3), lam=0.95, delta=0.01)
    for u, target in zip(U, y, strict=True):
        rls.update(u, target)
    P = rls.P
    np.testing.assert_array_equal(P, P.T)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"initial": [], "lam": 0.99, "delta": 0.01}, "non-empty"),
        ({"initial": [1.0], "lam": 0.0, "delta": 0.01}, "forgetting factor"),
        ({"initial": [1.0], "lam": 1.5, "delta": 0.01}, "forgetting factor"),
        ({"initial": [1.0], "lam": 0.99, "delta": 0.0}, "regularisation"),
    ],
)
def test_bad_settings_are_refused(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        RecursiveLeastSquares(**kwargs)  # type: ignore[arg-type]


def test_bad_observations_are_refused_and_change_nothing() -> None:
    rls = RecursiveLeastSquares([1.0, 1.0])
    with pytest.raises(ValueError, match="2 entries"):
        rls.update([1.0], 1.0)
    with pytest.raises(ValueError, match="finite"):
        rls.update([1.0, float("nan")], 1.0)
    with pytest.raises(ValueError, match="finite"):
        rls.update([1.0, 1.0], float("inf"))
    assert rls.updates == 0
    np.testing.assert_array_equal(rls.w, [1.0, 1.0])
