"""The joint filter: `PoseEKF` with the kinematic parameters as states, localizer and estimator at once.

The state ``(x, y, theta, b, alpha, beta, gamma, psi)``; the equations (E1)-(E8)
are `rlsdrive.localization.ekf`'s, with the parameters' columns of F and their
random walk Q_p per metre driven.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rlsdrive.datatypes import PLAUSIBLE_PARAMS, KinematicParams, MotionSample, Pose, RobotGeometry
from rlsdrive.localization.ekf import POSE_STATES, Array, PoseEKF
from rlsdrive.localization.window import REST_POLL_PERIOD, REST_WINDOW
from rlsdrive.ports import Clock, Localizer, OutcomeKind, UpdateOutcome, WheelOdometry
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.localizer import EkfSettings

__all__ = ["JointEKF"]

JOINT_STATES = POSE_STATES + 4
"""... and alpha, beta, gamma, psi."""


class JointEKF(PoseEKF):
    """`PoseEKF` with alpha..psi as states: localizer and estimator at once (``ekf-joint``).

    The odometry runs on the filter's own parameters; `params` is the
    estimate (each clipped to `PLAUSIBLE_PARAMS` for the navigator).
    Implements `rlsdrive.ports.Localizer` and `rlsdrive.ports.Estimator`.

    Parameters
    ----------
    initial : KinematicParams
        The parameters' prior mean (nominal, or a calibration).
    others
        As `PoseEKF` (`params` is not taken: the filter has its own).
    """

    states = JOINT_STATES

    @classmethod
    def from_settings(
        cls, geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
    ) -> JointEKF:
        """Return the run's localizer, which must be this filter: it estimates as it localizes."""
        if not isinstance(localizer, JointEKF):
            raise ValueError(
                f"ekf-joint estimates with its own filter, not with a {type(localizer).__name__}: "
                "pass no localizer to run it"
            )
        return localizer

    def __init__(
        self,
        read: Callable[[], Pose],
        encoders: WheelOdometry,
        clock: Clock,
        geometry: RobotGeometry,
        initial: KinematicParams,
        settings: EkfSettings | None = None,
        window: float = REST_WINDOW,
        period: float = REST_POLL_PERIOD,
    ) -> None:
        self._initial = initial
        super().__init__(read, encoders, clock, geometry, self._state_params, settings, window, period)

    def _initial_extra(self, x: Array, P: Array) -> tuple[Array, Array]:
        x[POSE_STATES:, 0] = self._initial.as_tuple()
        for i in range(POSE_STATES, JOINT_STATES):
            P[i, i] = self.settings.params_sigma**2
        return x, P

    def _state_params(self) -> KinematicParams:
        if self._last_counts is None:
            return self._initial
        low, high = PLAUSIBLE_PARAMS
        values = (min(max(float(v), low), high) for v in self._x[POSE_STATES:, 0])
        return KinematicParams(*values)

    def _odometry_params(self) -> KinematicParams:
        return self._state_params()

    def _extra_jacobian(self, F: Array, J: Array, d_right: float, d_left: float, ds: float) -> Array:
        g = self._geometry
        rr, rl, bw = g.wheel_radius_right, g.wheel_radius_left, g.wheel_separation
        # d(ds, dtheta) / d(alpha, beta, gamma, psi), from (E1)-(E2)
        D_p = np.array(
            [
                [0.5 * rr * d_right, 0.5 * rl * d_left, 0.0, 0.0],
                [0.0, 0.0, rr * d_right / bw, -rl * d_left / bw],
            ]
        )
        F[:3, POSE_STATES:] = J @ D_p
        Q = np.zeros_like(F)
        walk = self.settings.params_walk**2 * abs(ds)
        for i in range(POSE_STATES, JOINT_STATES):
            Q[i, i] = walk
        return Q

    # -- the Estimator port ---------------------------------------------------------------

    @property
    def params(self) -> KinematicParams:
        """The filter's current parameters (clipped to the plausible range)."""
        return self._state_params()

    @property
    def last_outcome(self) -> UpdateOutcome:
        """Always joint: the filter updates the parameters at every reading, not per segment."""
        return UpdateOutcome(OutcomeKind.JOINT)

    def update(self, sample: MotionSample) -> KinematicParams:
        """Return the parameters now (the segment's readings were folded in as they came)."""
        return self.params
