"""Settings of one navigation experiment."""

from __future__ import annotations

import math
from dataclasses import MISSING, asdict, dataclass, field, fields
from typing import Any

from rlsdrive import checks
from rlsdrive.control.pursuit import PursuitSettings
from rlsdrive.control.turn_and_go import ARRIVAL_HEADING_TOLERANCE
from rlsdrive.estimation.measurement import SpeedMeasure
from rlsdrive.localization import EkfSettings, Localization
from rlsdrive.localization.window import REST_WINDOW
from rlsdrive.paths import THESIS_ANGULAR_SPEED, THESIS_LINEAR_SPEED
from rlsdrive.values import Frozen

__all__ = [
    "DELTA_RANGE",
    "LAM_RANGE",
    "MAX_ARRIVAL_TOLERANCE",
    "MAX_CONTROL_RATE",
    "MAX_CORRECTIONS",
    "MAX_MOVE_DURATION",
    "MAX_REST_WINDOW",
    "MAX_UPDATE_DURATION",
    "MAX_UPDATE_WINDOW",
    "ExperimentConfig",
]

LAM_RANGE = (0.5, 1.0)
"""The forgetting factors that make sense for a kinematic RLS: below 0.5 an estimate remembers
less than two samples."""

DELTA_RANGE = (1e-6, 1e6)
"""The regularisations that make sense: P(0) = I / delta from 1e6 (no prior) to 1e-6 (a fixed prior)."""

MAX_REST_WINDOW = 10.0
"""s: the longest rest window of ``rest-average``."""

MAX_MOVE_DURATION = 5.0
"""s: the longest minimum move duration (a short move stretched beyond it is a crawl)."""

MAX_ARRIVAL_TOLERANCE = 1.0
"""m: the largest arrival tolerance (a waypoint missed by more is a navigation failure, not a miss)."""

MAX_CORRECTIONS = 10
"""The most corrective moves per waypoint."""

MAX_CONTROL_RATE = 200.0
"""Hz: the fastest control rate of continuous tracking (the simulated driver re-sends at 20 Hz; a real
link carries a few hundred datagrams a second at most)."""

MAX_UPDATE_WINDOW = 5.0
"""s: the longest estimation window of continuous tracking (longer windows average the curvature away)."""

MAX_UPDATE_DURATION = 10.0
"""s: a duration gate longer than any segment of a path would switch the estimator off."""


@dataclass(frozen=True, slots=True)
class ExperimentConfig(Frozen):
    """Parameters of the navigator and the estimator (defaults: the seed's table 4.1).

    Attributes
    ----------
    linear_speed : float
        V_ref, in m/s.
    angular_speed : float
        |thetadot_ref|, in rad/s.
    lam : float
        RLS forgetting factor lambda.
    delta : float
        RLS regularisation, P(0) = I / delta.
    speed_measure : SpeedMeasure
        How V_m is measured: ``signed`` projection (default) or the seed's ``unsigned`` norm.
    min_update_duration : float
        Segments shorter than this (s) do not update the estimator: their
        measured speeds are dominated by sensor noise (a 2 deg compass error
        over a 20 ms re-aiming turn reads as 1.7 rad/s). 0 updates after every
        segment, as the seed did. ``rls-robust`` ignores it: it weighs every
        sample by its information instead.
    min_rotation : float
        Rotations by less than this angle (rad) are not driven.
    max_segment_duration : float
        A planned segment longer than this (s) stops the run with
        `SegmentTooLongError`: it means the estimates have diverged, so the
        inverse kinematics asks for wheel speeds far beyond the limit.
    localization : Localization
        How the robot is localized: ``raw`` (one reading at each stop, the
        seed's way), ``rest-average`` (the readings of `rest_window` s
        averaged) or ``ekf`` (the Kalman filter over odometry, positions and
        compass, docs/localization.md).
    rest_window : float
        The rest window of ``rest-average`` and ``ekf``, in s.
    ekf : EkfSettings
        The noise model of ``ekf`` and ``ekf-joint``.
    heading_hold : bool
        Steer every translation from the localizer while it runs, holding the
        heading it was aimed at (`rlsdrive.control.heading_hold`); needs a
        drive base that changes speeds on the move (`ports.SteeredDrive`).
    heading_gain : float
        Heading hold's proportional gain, in 1/s (rad/s of turn per rad of error).
    track_period : float
        While a leg is steered or a filter follows the odometry, the wheel
        speeds are held for slices of this long, in s, the localizer polled between.
    arrival_tolerance : float
        After a translation, a waypoint missed by more than this (m, by the
        localizer) is approached again by a short corrective move (rotation
        and translation, backwards if it is behind); 0 switches it off.
    max_corrections : int
        The most corrective moves per waypoint.
    heading_tolerance : float
        With arrival correction on, a waypoint reached but turned by more
        than this (rad) from the heading it was reached with gets a rotation back.
    min_move_duration : float
        Rotations and translations shorter than this (s) are driven slower so
        that they last this long: the motors cannot deliver a 20 ms re-aiming
        turn at the thesis's angular speed. 0 switches it off.
    guard_kinematics : bool
        Plan with the last plausible parameters (flagged ``fallback`` in the
        record) when the estimate leaves `PLAUSIBLE_PARAMS` or nears a singular
        inverse kinematics. False reproduces the seed, which used whatever
        the estimator gave.
    control_rate : float
        Continuous tracking (the ``pursuit`` methods): control ticks per second, in Hz.
    update_window : float
        Continuous tracking: the estimator is updated once per window of this
        many seconds, from the positions and encoders at its ends, in s.
    pursuit : PursuitSettings
        Continuous tracking: regulated pure pursuit's parameters (Nav2's names).
    """

    linear_speed: float = THESIS_LINEAR_SPEED
    angular_speed: float = THESIS_ANGULAR_SPEED
    lam: float = 0.99
    delta: float = 0.01
    speed_measure: SpeedMeasure = SpeedMeasure.SIGNED
    min_update_duration: float = 0.25
    min_rotation: float = 0.0
    max_segment_duration: float = 30.0
    guard_kinematics: bool = True
    localization: Localization = Localization.RAW
    rest_window: float = REST_WINDOW
    ekf: EkfSettings = field(default_factory=EkfSettings)
    heading_hold: bool = False
    heading_gain: float = 2.0
    track_period: float = 0.05
    arrival_tolerance: float = 0.0
    max_corrections: int = 2
    heading_tolerance: float = ARRIVAL_HEADING_TOLERANCE
    min_move_duration: float = 0.0
    control_rate: float = 20.0
    update_window: float = 0.5
    pursuit: PursuitSettings = field(default_factory=PursuitSettings)

    def __post_init__(self) -> None:
        checks.positive("ExperimentConfig", "linear_speed", self.linear_speed, "m/s")
        checks.positive("ExperimentConfig", "angular_speed", self.angular_speed, "rad/s")
        checks.positive("ExperimentConfig", "max_segment_duration", self.max_segment_duration, "s")
        checks.in_range("ExperimentConfig", "lam", self.lam, *LAM_RANGE)
        checks.in_range("ExperimentConfig", "delta", self.delta, *DELTA_RANGE)
        checks.in_range(
            "ExperimentConfig", "min_update_duration", self.min_update_duration, 0.0, MAX_UPDATE_DURATION, "s"
        )
        checks.non_negative("ExperimentConfig", "min_rotation", self.min_rotation, "rad")
        checks.in_range(
            "ExperimentConfig", "rest_window", self.rest_window, 0.0, MAX_REST_WINDOW, "s", low_open=True
        )
        checks.positive("ExperimentConfig", "heading_gain", self.heading_gain, "1/s")
        checks.in_range("ExperimentConfig", "track_period", self.track_period, 0.0, 1.0, "s", low_open=True)
        checks.in_range(
            "ExperimentConfig", "arrival_tolerance", self.arrival_tolerance, 0.0, MAX_ARRIVAL_TOLERANCE, "m"
        )
        checks.in_range(
            "ExperimentConfig",
            "heading_tolerance",
            self.heading_tolerance,
            0.0,
            math.pi,
            "rad",
            low_open=True,
        )
        checks.in_range("ExperimentConfig", "max_corrections", self.max_corrections, 0, MAX_CORRECTIONS)
        checks.in_range(
            "ExperimentConfig", "min_move_duration", self.min_move_duration, 0.0, MAX_MOVE_DURATION, "s"
        )
        checks.in_range(
            "ExperimentConfig", "control_rate", self.control_rate, 0.0, MAX_CONTROL_RATE, "Hz", low_open=True
        )
        checks.in_range(
            "ExperimentConfig",
            "update_window",
            self.update_window,
            0.0,
            MAX_UPDATE_WINDOW,
            "s",
            low_open=True,
        )
        if self.update_window * self.control_rate < 1.0 - 1e-9:
            raise ValueError(
                f"ExperimentConfig.update_window ({self.update_window} s) must hold at least one "
                f"control tick (1 / control_rate = {1.0 / self.control_rate:g} s)"
            )
        object.__setattr__(self, "speed_measure", SpeedMeasure(self.speed_measure))
        object.__setattr__(self, "localization", Localization(self.localization))

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict."""
        data = asdict(self)
        data["speed_measure"] = str(self.speed_measure)
        data["localization"] = str(self.localization)
        data["ekf"] = self.ekf.to_dict()
        data["pursuit"] = self.pursuit.to_dict()
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ExperimentConfig:
        """Inverse of `to_dict` (records written before a field existed get its default)."""
        data = dict(data)
        for name, settings in _NESTED.items():
            if name in data:
                data[name] = settings.from_dict(data[name])
        return cls(**data)


_NESTED: dict[str, type[EkfSettings] | type[PursuitSettings]] = {
    f.name: type(f.default_factory()) for f in fields(ExperimentConfig) if f.default_factory is not MISSING
}
"""The config's nested settings by field name, each read back by its own ``from_dict``."""
