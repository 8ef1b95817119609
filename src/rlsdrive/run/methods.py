"""The one table of navigation methods: what each is made of.

A method is a controller (how the path is followed), whether its legs are
re-planned from the measured pose, an estimator (or none) and how it is
built from the `ExperimentConfig`, whether the duration gate applies to its
updates, which model it starts from (nominal, or a UMBmark calibration done
first, with or without the legs' measured scale), and how it is shown (a
one-line description and a plot colour). Every other module asks
this table; none compares a method with a name.

Adding a method is one member of `Method` and one row of `METHODS`, plus its
estimator or controller class where it is new (docs/architecture.md, "Where
new code goes").
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType

from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.control.pursuit import RegulatedPurePursuit
from rlsdrive.control.turn_and_go import TurnAndGoNavigator
from rlsdrive.datatypes import KinematicParams, RobotGeometry
from rlsdrive.estimation.increments import IncrementRLS
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.localization import JointEKF, LocalizerInputs, joint_filter
from rlsdrive.paths import Path
from rlsdrive.ports import Controller, Estimator, Localizer
from rlsdrive.run.config import ExperimentConfig

__all__ = [
    "DEFAULT_METHODS",
    "METHODS",
    "REFERENCE_METHOD",
    "TRACKING_REFERENCE",
    "ControllerFactory",
    "EstimatorFactory",
    "LocalizerFactory",
    "Method",
    "MethodSpec",
    "Start",
    "method_spec",
]


class Method(StrEnum):
    """Navigation methods of the comparison (their value is the name users type)."""

    OPEN_LOOP = "open-loop"
    UMBMARK = "umbmark"
    FEEDBACK = "feedback"
    RLS = "rls"
    RLS_ROBUST = "rls-robust"
    RLS_INCREMENTS = "rls-increments"
    UMBMARK_SCALED = "umbmark-scaled"
    UMBMARK_FEEDBACK = "umbmark-feedback"
    RLS_UMBMARK = "rls-umbmark"
    RLS_ROBUST_UMBMARK = "rls-robust-umbmark"
    EKF_JOINT = "ekf-joint"
    PURSUIT = "pursuit"
    PURSUIT_RLS = "pursuit-rls"
    PURSUIT_RLS_ROBUST = "pursuit-rls-robust"
    PURSUIT_EKF_JOINT = "pursuit-ekf-joint"

    @property
    def spec(self) -> MethodSpec:
        """This method's row of `METHODS`."""
        return METHODS[self]

    @property
    def replans(self) -> bool:
        """Whether legs are planned from the measured pose."""
        return self.spec.replans

    @property
    def adapts(self) -> bool:
        """Whether the kinematic parameters are estimated online."""
        return self.spec.adapts


class Start(StrEnum):
    """The model a method drives with (or starts estimating from)."""

    NOMINAL = "nominal"
    UMBMARK = "umbmark"
    """Borenstein and Feng's correction: E_d and E_b, the mean diameter kept."""
    UMBMARK_SCALED = "umbmark-scaled"
    """The same squares' correction with the legs' measured scale on alpha and beta."""

    def params(self, calibration: UmbmarkRecord | None) -> KinematicParams | None:
        """The parameters this start takes from a calibration (None: the nominal model)."""
        if self is Start.NOMINAL:
            return None
        if calibration is None:
            raise ValueError(f"a {self} start needs a UMBmark calibration")
        return calibration.result.params if self is Start.UMBMARK else calibration.scaled_params


ControllerFactory = Callable[[Path, RobotGeometry, ExperimentConfig, bool], Controller]
"""``factory(path, geometry, config, replan)`` builds a method's controller for one run."""

EstimatorFactory = Callable[[RobotGeometry, ExperimentConfig, KinematicParams, Localizer], Estimator]
"""``factory(geometry, config, initial, localizer)`` builds a method's estimator for one run."""

LocalizerFactory = Callable[[LocalizerInputs], Localizer]
"""``factory(inputs)``: a method's own localizer (``ekf-joint``'s filter), whatever the run's localization."""


def turn_and_go(path: Path, geometry: RobotGeometry, config: ExperimentConfig, replan: bool) -> Controller:
    """The seed's navigator with the config's speeds, dead band and guard."""
    return TurnAndGoNavigator(
        path,
        geometry,
        replan=replan,
        linear_speed=config.linear_speed,
        angular_speed=config.angular_speed,
        min_rotation=config.min_rotation,
        guard=config.guard_kinematics,
        arrival_tolerance=config.arrival_tolerance,
        max_corrections=config.max_corrections,
        min_move_duration=config.min_move_duration,
        heading_tolerance=config.heading_tolerance,
    )


def seed_rls(
    geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
) -> Estimator:
    """The seed's two RLS on measured speeds, with the config's lambda and delta."""
    return KinematicRLS(geometry, config.lam, config.delta, initial)


def robust_rls(
    geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
) -> Estimator:
    """The robust RLS with the config's lambda (its own prior, docs/estimation.md)."""
    return RobustKinematicRLS(geometry, RobustSettings(lam=config.lam), initial)


def increment_rls(
    geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
) -> Estimator:
    """The appended paper's RLS on pose increments, with the config's lambda and delta."""
    return IncrementRLS(geometry, config.lam, config.delta, initial)


def joint_estimator(
    geometry: RobotGeometry, config: ExperimentConfig, initial: KinematicParams, localizer: Localizer
) -> Estimator:
    """``ekf-joint``'s estimator: its own filter, which is also the run's localizer."""
    if not isinstance(localizer, JointEKF):
        raise ValueError(
            f"ekf-joint estimates with its own filter, not with a {type(localizer).__name__}: "
            "pass no localizer to run it"
        )
    return localizer


@dataclass(frozen=True, slots=True)
class MethodSpec:
    """What one method is made of.

    Attributes
    ----------
    method : Method
        The method this row describes.
    description : str
        One line for help texts and reports.
    colour : str
        Its colour in every figure (a matplotlib colour name).
    replans : bool
        Legs planned from the measured pose (else the series is played blind).
    estimator : EstimatorFactory or None
        How its estimator is built; None for the methods that do not adapt.
    gated : bool
        Segments shorter than `ExperimentConfig.min_update_duration` skip the
        update (a 20 ms segment's speed, or increment, is mostly noise).
    start : Start
        The model it drives with, or starts estimating from: nominal, or a
        UMBmark calibration done first.
    controller : ControllerFactory
        How its controller is built.
    localizer : LocalizerFactory or None
        Its own localizer, in place of the run's localization (``ekf-joint``);
        None: the run's.
    tracks : bool
        Follows the path continuously (regulated pure pursuit at the control
        rate, `rlsdrive.run.tracking`) instead of turn-and-go; `controller` unused.
    """

    method: Method
    description: str
    colour: str
    replans: bool
    estimator: EstimatorFactory | None = None
    gated: bool = False
    start: Start = Start.NOMINAL
    controller: ControllerFactory = turn_and_go
    localizer: LocalizerFactory | None = None
    tracks: bool = False

    def __post_init__(self) -> None:
        if self.gated and self.estimator is None:
            raise ValueError(f"method {self.method}: only a method with an estimator can be gated")

    @property
    def adapts(self) -> bool:
        """Whether the kinematic parameters are estimated online."""
        return self.estimator is not None

    @property
    def calibrated(self) -> bool:
        """Whether it needs a UMBmark calibration first."""
        return self.start is not Start.NOMINAL

    def build_controller(self, path: Path, geometry: RobotGeometry, config: ExperimentConfig) -> Controller:
        """This method's controller for one run along `path`."""
        return self.controller(path, geometry, config, self.replans)

    def build_tracker(self, path: Path, config: ExperimentConfig) -> RegulatedPurePursuit:
        """This method's path tracker for one run along `path` (the tracking methods)."""
        return RegulatedPurePursuit(path, config.pursuit)

    def build_estimator(
        self,
        geometry: RobotGeometry,
        config: ExperimentConfig,
        initial: KinematicParams,
        localizer: Localizer,
    ) -> Estimator | None:
        """This method's estimator, starting at `initial`; None when it does not adapt."""
        return None if self.estimator is None else self.estimator(geometry, config, initial, localizer)


METHODS: Mapping[Method, MethodSpec] = MappingProxyType(
    {
        spec.method: spec
        for spec in (
            MethodSpec(Method.OPEN_LOOP, "the series C_vit played blind, nominal model", "tab:red", False),
            MethodSpec(
                Method.UMBMARK,
                "open loop with a UMBmark calibration (Borenstein and Feng's: E_d, E_b, mean diameter kept)",
                "tab:orange",
                False,
                start=Start.UMBMARK,
            ),
            MethodSpec(
                Method.FEEDBACK, "legs re-planned from the measured pose, nominal model", "tab:green", True
            ),
            MethodSpec(
                Method.RLS,
                "feedback with the seed's RLS on measured speeds",
                "tab:blue",
                True,
                seed_rls,
                gated=True,
            ),
            MethodSpec(
                Method.RLS_ROBUST,
                "feedback with the robust RLS (information-weighted, bounded, projected)",
                "tab:purple",
                True,
                robust_rls,
            ),
            MethodSpec(
                Method.RLS_INCREMENTS,
                "feedback with the appended paper's RLS on pose increments",
                "tab:brown",
                True,
                increment_rls,
                gated=True,
            ),
            MethodSpec(
                Method.UMBMARK_SCALED,
                "open loop with the UMBmark correction and the legs' measured scale (static, complete)",
                "tab:olive",
                False,
                start=Start.UMBMARK_SCALED,
            ),
            MethodSpec(
                Method.UMBMARK_FEEDBACK,
                "feedback with the full static calibration (umbmark-scaled's model, legs re-planned)",
                "tab:cyan",
                True,
                start=Start.UMBMARK_SCALED,
            ),
            MethodSpec(
                Method.RLS_UMBMARK,
                "rls starting from the full static calibration instead of the nominal model",
                "tab:pink",
                True,
                seed_rls,
                gated=True,
                start=Start.UMBMARK_SCALED,
            ),
            MethodSpec(
                Method.RLS_ROBUST_UMBMARK,
                "rls-robust starting from the full static calibration",
                "tab:gray",
                True,
                robust_rls,
                start=Start.UMBMARK_SCALED,
            ),
            MethodSpec(
                Method.EKF_JOINT,
                "feedback with alpha..psi estimated as states of the pose filter (encoders needed)",
                "black",
                True,
                joint_estimator,
                localizer=joint_filter,
            ),
            MethodSpec(
                Method.PURSUIT,
                "continuous tracking: regulated pure pursuit, wheel speeds from the nominal model",
                "darkgreen",
                True,
                tracks=True,
            ),
            MethodSpec(
                Method.PURSUIT_RLS,
                "regulated pure pursuit, wheel speeds from the seed's RLS (updated per window)",
                "navy",
                True,
                seed_rls,
                gated=True,
                tracks=True,
            ),
            MethodSpec(
                Method.PURSUIT_RLS_ROBUST,
                "regulated pure pursuit, wheel speeds from the robust RLS (updated per window)",
                "indigo",
                True,
                robust_rls,
                tracks=True,
            ),
            MethodSpec(
                Method.PURSUIT_EKF_JOINT,
                "regulated pure pursuit, wheel speeds and pose from the joint Kalman filter",
                "darkgoldenrod",
                True,
                joint_estimator,
                localizer=joint_filter,
                tracks=True,
            ),
        )
    }
)
"""Every method's row, in the order of `Method`."""

DEFAULT_METHODS = (
    Method.OPEN_LOOP,
    Method.UMBMARK,
    Method.UMBMARK_SCALED,
    Method.FEEDBACK,
    Method.RLS,
    Method.RLS_ROBUST,
)
"""The methods a comparison runs unless told otherwise."""

REFERENCE_METHOD = Method.OPEN_LOOP
"""The method convergence %C is measured against (eq. 4.2)."""

TRACKING_REFERENCE = Method.PURSUIT
"""The tracker the adapted trackers are measured against: the same pursuit with the nominal model."""


def method_spec(method: Method | str) -> MethodSpec:
    """A method's row by the method or its name; an unknown name raises `ValueError` listing the choices."""
    try:
        return METHODS[Method(method)]
    except ValueError:
        raise ValueError(f"unknown method {method!r}; choose from {', '.join(Method)}") from None
