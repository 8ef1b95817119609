"""A kinematic RLS that survives long missions, outliers and changes of floor.

The thesis's plain RLS (`KinematicRLS`) forgets uniformly: with lambda = 0.99
its covariance P grows by 1/lambda at every update along every direction the
data do not excite — without bound at standstill or on straight lines — and a
single wild measurement moves the estimate as much as a good one. Each remedy
here is switchable (`RobustSettings`) so its effect can be measured alone;
`docs/estimation.md` gives the equations and their sources.

Textbook letters inside: ``w`` estimate, ``R`` information matrix (= P^-1),
``u`` regressor, ``lam`` forgetting factor, ``z`` normalised innovation.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rlsdrive import checks
from rlsdrive.datatypes import PLAUSIBLE_PARAMS, KinematicParams, MotionSample, RobotGeometry
from rlsdrive.estimation.kinematic_rls import params_from_weights, regressors
from rlsdrive.estimation.rls import FloatArray
from rlsdrive.ports import APPLIED, NO_UPDATE, Localizer, OutcomeKind, UpdateOutcome
from rlsdrive.settings import ExperimentConfig

__all__ = ["RobustKinematicRLS", "RobustRLS", "RobustSettings"]


@dataclass(frozen=True, slots=True)
class RobustSettings:
    """Settings of the robust estimator; every remedy can be switched off.

    Attributes
    ----------
    lam : float
        Forgetting factor lambda.
    delta : float
        Prior information on whitened data, R(0) = delta I: each parameter's
        prior standard deviation is 1 / sqrt(delta) (0.2 by default). On
        whitened data the thesis's delta = 0.01 would be a prior of +/-10,
        which lets nearly collinear regressors throw the estimate far.
    position_noise : float
        Standard deviation assumed for each measured position coordinate, in m.
    heading_noise : float
        Standard deviation assumed for a measured heading, in rad.
    directional : bool
        Forget only along the direction the regressor excites (otherwise
        uniformly, as the thesis does).
    excitation_gate : float
        Samples whose whitened regressor has a squared norm below this carry no
        information and are rejected ("no excitation").
    bounded : bool
        Keep the eigenvalues of R within [info_min, info_max].
    info_min, info_max : float
        The eigenvalue bounds of R (P is then bounded by 1/info_min and
        1/info_max); info_min = delta keeps P within the prior.
    outliers : bool
        Reject samples whose normalised innovation exceeds `outlier_threshold`.
    outlier_threshold : float
        In standard deviations of the predicted innovation.
    projection : bool
        Keep every parameter within [param_min, param_max].
    param_min, param_max : float
        The plausible set of each kinematic parameter (`PLAUSIBLE_PARAMS`).
    change_detection : bool
        Forget the past at once (R back to R(0), estimate kept) when the recent
        normalised innovations show a persistent bias: the floor changed.
    change_threshold : float
        Bias of the exponentially weighted mean innovation that signals it.
    change_memory : float
        Weight of the past in that mean, in (0, 1).
    """

    lam: float = 0.99
    delta: float = 25.0
    position_noise: float = 0.015
    heading_noise: float = math.radians(1.5)
    directional: bool = True
    excitation_gate: float = 1e-6
    bounded: bool = True
    info_min: float = 25.0
    info_max: float = 1e8
    outliers: bool = True
    outlier_threshold: float = 5.0
    projection: bool = True
    param_min: float = PLAUSIBLE_PARAMS[0]
    param_max: float = PLAUSIBLE_PARAMS[1]
    change_detection: bool = True
    change_threshold: float = 1.5
    change_memory: float = 0.85

    def __post_init__(self) -> None:
        checks.in_range("RobustSettings", "lam", self.lam, 0.0, 1.0, low_open=True)
        for name in (
            "delta",
            "position_noise",
            "heading_noise",
            "info_min",
            "info_max",
            "outlier_threshold",
            "change_threshold",
        ):
            checks.positive("RobustSettings", name, getattr(self, name))
        if not self.info_min < self.info_max:
            raise ValueError("RobustSettings.info_min must be below info_max")
        if not self.param_min < 1.0 < self.param_max:
            raise ValueError("RobustSettings: the plausible set must contain the nominal value 1")
        checks.in_range(
            "RobustSettings", "change_memory", self.change_memory, 0.0, 1.0, low_open=True, high_open=True
        )


_APPLIED_CHANGED = UpdateOutcome(OutcomeKind.APPLIED, "change detected")
_REJECTED_NOT_FINITE = UpdateOutcome(OutcomeKind.REJECTED, "not finite")
_REJECTED_NO_EXCITATION = UpdateOutcome(OutcomeKind.REJECTED, "no excitation")
_REJECTED_OUTLIER = UpdateOutcome(OutcomeKind.REJECTED, "outlier")


class RobustRLS:
    """One robust RLS channel, y = w . u, in information form.

    Parameters
    ----------
    initial : array_like
        w(0).
    settings : RobustSettings
        The remedies and their parameters.
    bounds : (float, float) or None
        Box of plausible values of each component of w (None: no projection).
    """

    def __init__(
        self, initial: ArrayLike, settings: RobustSettings, bounds: tuple[FloatArray, FloatArray] | None
    ) -> None:
        self._w = np.array(initial, dtype=np.float64).reshape(-1)
        self._s = settings
        self._R0 = settings.delta * np.eye(self._w.size)
        self._R = self._R0.copy()
        self._bounds = bounds
        self._bias = 0.0

    @property
    def w(self) -> FloatArray:
        """Current estimate (a copy)."""
        return self._w.copy()

    @property
    def R(self) -> FloatArray:
        """Current information matrix (a copy)."""
        return self._R.copy()

    @property
    def P(self) -> FloatArray:
        """Current covariance, the inverse of R (a copy)."""
        P = np.asarray(np.linalg.inv(self._R), dtype=np.float64)
        return 0.5 * (P + P.T)

    def update(self, u: ArrayLike, y: float, sigma: float) -> UpdateOutcome:
        """Fold in y = w . u + e with std(e) = sigma; returns the outcome.

        Outcomes: applied (the reason ``change detected`` when the change
        monitor restarted R) or rejected (``not finite``, ``no excitation``,
        ``outlier``); a rejected sample leaves w and R exactly as they were
        (only the change monitor notes its innovation).
        """
        s = self._s
        # Whitening: unit-variance residuals, so information adds up across samples.
        u_k = np.asarray(u, dtype=np.float64).reshape(-1) / sigma
        y_k = float(y) / sigma
        if not (np.isfinite(u_k).all() and math.isfinite(y_k)):
            return _REJECTED_NOT_FINITE
        if float(u_k @ u_k) < s.excitation_gate:
            return _REJECTED_NO_EXCITATION
        P = np.linalg.inv(self._R)
        xi = y_k - float(self._w @ u_k)
        # Normalised innovation z = xi / sqrt(1 + u^T P u).
        z = xi / math.sqrt(1.0 + float(u_k @ P @ u_k))
        changed = False
        if s.change_detection:
            # The change monitor sees every sample, rejected or not.
            self._bias = s.change_memory * self._bias + (1.0 - s.change_memory) * max(-3.0, min(3.0, z))
            changed = abs(self._bias) > s.change_threshold
            if changed:
                self._bias = 0.0
        if s.outliers and abs(z) > s.outlier_threshold and not changed:
            return _REJECTED_OUTLIER
        R = self._R0.copy() if changed else self._R
        Ru = R @ u_k
        # Forgetting: only along u (directional), or everywhere (uniform, the thesis's).
        # (outer products as broadcasts: numpy's `outer` is this product, with more overhead)
        forget = Ru[:, None] * Ru[None, :] / float(u_k @ Ru) if s.directional else R
        R = R - (1.0 - s.lam) * forget + u_k[:, None] * u_k[None, :]
        R = 0.5 * (R + R.T)
        if s.bounded:
            values, vectors = np.linalg.eigh(R)
            R = (vectors * np.minimum(np.maximum(values, s.info_min), s.info_max)) @ vectors.T  # clipped
            R = 0.5 * (R + R.T)
        # w(k) = w(k-1) + P(k) u(k) xi(k)
        w = np.asarray(self._w + np.linalg.solve(R, u_k) * xi, dtype=np.float64)
        if s.projection and self._bounds is not None:
            w = np.minimum(np.maximum(w, self._bounds[0]), self._bounds[1])  # clipped to the box
        self._w, self._R = w, R
        return _APPLIED_CHANGED if changed else APPLIED


class RobustKinematicRLS:
    """The thesis's two kinematic estimators, made robust (method ``rls-robust``).

    Each sample is weighted by its information: the measured speeds of a
    segment of duration T have standard deviations sqrt(2) sigma / T, so a
    20 ms re-aiming turn counts for nearly nothing instead of as much as a
    0.5 s turn.

    Attributes
    ----------
    rejections : collections.Counter
        Rejected samples by reason (``linear: outlier``, ``angular: no excitation`` ...).
    last_outcome : UpdateOutcome
        What the last update did (stored in the run record).
    """

    @classmethod
    def from_settings(
        cls, geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
    ) -> RobustKinematicRLS:
        """Make the estimator with the config's lambda (its own prior, docs/estimation.md)."""
        return cls(geometry, RobustSettings(lam=config.estimator.lam), initial)

    def __init__(
        self,
        geometry: RobotGeometry,
        settings: RobustSettings | None = None,
        initial: KinematicParams | None = None,
    ) -> None:
        self.settings = settings or RobustSettings()
        start = initial or KinematicParams.nominal()
        s = self.settings
        lo, hi = s.param_min, s.param_max
        self._geometry = geometry
        self._linear = RobustRLS([start.alpha, start.beta], s, (np.array([lo, lo]), np.array([hi, hi])))
        # w2 = [gamma, -psi]: psi's box is mirrored.
        self._angular = RobustRLS([start.gamma, -start.psi], s, (np.array([lo, -hi]), np.array([hi, -lo])))
        self.rejections: Counter[str] = Counter()
        self.last_outcome: UpdateOutcome = NO_UPDATE

    @property
    def params(self) -> KinematicParams:
        """The current estimate."""
        return params_from_weights(self._linear.w, self._angular.w)

    @property
    def covariances(self) -> tuple[FloatArray, FloatArray]:
        """P1 (alpha, beta) and P2 (gamma, -psi), on whitened data (copies)."""
        return self._linear.P, self._angular.P

    def update(self, sample: MotionSample) -> KinematicParams:
        """Fold in one measured segment (each channel may reject it); returns the estimate."""
        u1, u2 = regressors(sample.wheels, self._geometry)
        sigma_v = math.sqrt(2.0) * self.settings.position_noise / sample.duration
        sigma_w = math.sqrt(2.0) * self.settings.heading_noise / sample.duration
        outcomes: list[tuple[str, UpdateOutcome]] = []
        for name, channel, u, y, sigma in (
            ("linear", self._linear, u1, sample.measured.linear, sigma_v),
            ("angular", self._angular, u2, sample.measured.angular, sigma_w),
        ):
            outcome = channel.update(u, y, sigma)
            if outcome.kind is OutcomeKind.REJECTED:
                self.rejections[f"{name}: {outcome.reason}"] += 1
            outcomes.append((name, outcome))
        self.last_outcome = UpdateOutcome.of_channels(tuple(outcomes))
        return self.params
