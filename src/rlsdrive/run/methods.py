"""A navigation method is a composition: controller x estimator x start x localizer.

Each part is a row of its table (`CONTROLLERS`, `ESTIMATORS`): its name, what it needs, and the
class that implements it, named as Nav2 names its plugins ("package.module:Class") and imported only
when a run builds it (`rlsdrive.run.build`). This module imports no algorithm, so a record names its
method without loading any.

Any valid composition runs; the names of the comparison so far (``rls``,
``pursuit-ekf-joint``, ...) are presets of it (`PRESETS`). A composition no
preset names is written ``controller+estimator+start`` (``+localizer`` where
it is not the estimator's default), e.g. ``pursuit+rls-increments+umbmark-scaled``.

Adding a controller or an estimator is one row of its table and its class, with a
``from_settings`` constructor (docs/architecture.md, "Where new code goes").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from types import MappingProxyType
from typing import ClassVar, TypeVar

__all__ = [
    "CONTROLLERS",
    "DEFAULT_METHODS",
    "ESTIMATORS",
    "PRESETS",
    "REFERENCE_METHOD",
    "ControllerPart",
    "EstimatorPart",
    "LocalizerSource",
    "Method",
    "MethodError",
    "Start",
    "tracking_reference",
]


class MethodError(ValueError):
    """A method that cannot be composed: an unknown part, or parts that do not go together."""


class Start(StrEnum):
    """The model a method drives with (or starts estimating from)."""

    NOMINAL = "nominal"
    UMBMARK = "umbmark"
    """Borenstein and Feng's correction: E_d and E_b, the mean diameter kept."""
    UMBMARK_SCALED = "umbmark-scaled"
    """The same squares' correction with the legs' measured scale on alpha and beta."""


class LocalizerSource(StrEnum):
    """Where a method's poses come from."""

    RUN = "run"
    """The run's localization (``--localization``)."""
    OWN = "own"
    """The estimator's own filter, which localizes as it estimates (``ekf-joint``)."""


@dataclass(frozen=True, slots=True)
class ControllerPart:
    """How the path is followed.

    Attributes
    ----------
    name : str
        The name users type.
    description : str
        One line for help texts.
    implementation : str
        ``module:Class`` whose ``from_settings(path, geometry, config, replans)`` builds it.
    replans : bool
        Legs planned from the measured pose (else the series is played blind).
    tracks : bool
        Follows the path continuously at the control rate (`rlsdrive.run.tracking`)
        and needs a drive base that takes streamed wheel speeds.
    """

    name: str
    description: str
    implementation: str
    replans: bool
    tracks: bool = False


@dataclass(frozen=True, slots=True)
class EstimatorPart:
    """What estimates alpha..psi online, if anything.

    Attributes
    ----------
    name : str
        The name users type.
    description : str
        One line for help texts.
    implementation : str or None
        ``module:Class`` whose ``from_settings(geometry, config, initial, localizer)``
        builds it; None for no estimator.
    gated : bool
        Segments shorter than ``min_update_duration`` skip its update.
    own_filter : str or None
        ``module:function`` building its own localizer from the run's inputs,
        which is then the method's localizer (``ekf-joint``); None: it
        estimates from the run's localization.
    """

    name: str
    description: str
    implementation: str | None
    gated: bool = False
    own_filter: str | None = None


_P = TypeVar("_P", ControllerPart, EstimatorPart)
_E = TypeVar("_E", Start, LocalizerSource)


def _table(*rows: _P) -> Mapping[str, _P]:
    return MappingProxyType({row.name: row for row in rows})


CONTROLLERS: Mapping[str, ControllerPart] = _table(
    ControllerPart(
        "open-loop",
        "turn-and-go, the series C_vit planned before the run and played blind",
        "rlsdrive.control.turn_and_go:TurnAndGoNavigator",
        replans=False,
    ),
    ControllerPart(
        "feedback",
        "turn-and-go, every leg re-planned from the measured pose",
        "rlsdrive.control.turn_and_go:TurnAndGoNavigator",
        replans=True,
    ),
    ControllerPart(
        "pursuit",
        "regulated pure pursuit at the control rate (Nav2's), wheel speeds through the current model",
        "rlsdrive.control.pursuit:RegulatedPurePursuit",
        replans=True,
        tracks=True,
    ),
    ControllerPart(
        "mpc",
        "model-predictive tracking at the control rate, the prediction through the current model",
        "rlsdrive.control.mpc:ModelPredictiveTracker",
        replans=True,
        tracks=True,
    ),
)
"""Every controller, by name."""

ESTIMATORS: Mapping[str, EstimatorPart] = _table(
    EstimatorPart("none", "no estimation: the start's model throughout", None),
    EstimatorPart(
        "rls",
        "the thesis's two RLS on measured speeds",
        "rlsdrive.estimation.kinematic_rls:KinematicRLS",
        gated=True,
    ),
    EstimatorPart(
        "rls-robust",
        "the robust RLS (information-weighted, bounded, projected)",
        "rlsdrive.estimation.robust:RobustKinematicRLS",
    ),
    EstimatorPart(
        "rls-increments",
        "the appended paper's RLS on pose increments",
        "rlsdrive.estimation.increments:IncrementRLS",
        gated=True,
    ),
    EstimatorPart(
        "ekf-joint",
        "alpha..psi as states of the pose filter (encoders needed)",
        "rlsdrive.localization.joint_ekf:JointEKF",
        own_filter="rlsdrive.localization:joint_filter",
    ),
)
"""Every estimator, by name."""


def _part(table: Mapping[str, _P], kind: str, name: object) -> _P:
    if isinstance(name, ControllerPart | EstimatorPart):
        name = name.name
    if not isinstance(name, str) or name not in table:
        raise MethodError(f"unknown {kind} {name!r}; choose from {', '.join(table)}")
    return table[name]


def _choice(kind: type[_E], what: str, value: object) -> _E:
    try:
        if not isinstance(value, str):
            raise ValueError(value)
        return kind(value)
    except ValueError:
        raise MethodError(f"unknown {what} {value!r}; choose from {', '.join(kind)}") from None


@dataclass(frozen=True, slots=True, init=False)
class Method:
    """One navigation method: a controller, an estimator, a start and a localizer.

    Build it by keyword, parts by name (``Method(controller="pursuit",
    estimator="rls-robust", start="umbmark")``), or from what a user types
    (`Method.parse`: a preset's name or a composed one). Parts that do not go
    together raise `MethodError` naming why. Its `name` is its preset's, or
    the composed ``controller+estimator+start``.

    Examples
    --------
    >>> from rlsdrive import Method
    >>> str(Method(controller="feedback", estimator="rls"))  # a preset's parts: its name
    'rls'
    >>> Method.parse("pursuit+rls-increments+umbmark-scaled").tracks
    True
    """

    controller: ControllerPart
    estimator: EstimatorPart
    start: Start
    localizer: LocalizerSource

    OPEN_LOOP: ClassVar[Method]
    UMBMARK: ClassVar[Method]
    UMBMARK_SCALED: ClassVar[Method]
    FEEDBACK: ClassVar[Method]
    UMBMARK_FEEDBACK: ClassVar[Method]
    RLS: ClassVar[Method]
    RLS_ROBUST: ClassVar[Method]
    RLS_INCREMENTS: ClassVar[Method]
    RLS_UMBMARK: ClassVar[Method]
    RLS_ROBUST_UMBMARK: ClassVar[Method]
    EKF_JOINT: ClassVar[Method]
    PURSUIT: ClassVar[Method]
    PURSUIT_RLS: ClassVar[Method]
    PURSUIT_RLS_ROBUST: ClassVar[Method]
    PURSUIT_EKF_JOINT: ClassVar[Method]

    def __init__(
        self,
        controller: str | ControllerPart = "feedback",
        estimator: str | EstimatorPart = "none",
        start: str | Start = Start.NOMINAL,
        localizer: str | LocalizerSource | None = None,
    ) -> None:
        control = _part(CONTROLLERS, "controller", controller)
        estimate = _part(ESTIMATORS, "estimator", estimator)
        begin = _choice(Start, "start", start)
        default = LocalizerSource.OWN if estimate.own_filter else LocalizerSource.RUN
        source = default if localizer is None else _choice(LocalizerSource, "localizer", localizer)
        _check(control, estimate, source)
        object.__setattr__(self, "controller", control)
        object.__setattr__(self, "estimator", estimate)
        object.__setattr__(self, "start", begin)
        object.__setattr__(self, "localizer", source)

    def __reduce__(self) -> tuple[type, tuple[str, str, str, str]]:
        return Method, (self.controller.name, self.estimator.name, str(self.start), str(self.localizer))

    @classmethod
    def parse(cls, text: object) -> Method:
        """Read a method as users type it: a preset's name, or ``controller+estimator[+start[+localizer]]``.

        Raises
        ------
        MethodError
            An unknown name or part, or parts that do not go together.
        """
        if isinstance(text, Method):
            return text
        if not isinstance(text, str):
            raise MethodError(f"a method is a name, got {text!r:.60}")
        if text in PRESETS:
            return PRESETS[text]
        parts = text.split("+")
        if len(parts) == 1:
            raise MethodError(
                f"unknown method {text!r}; choose a preset ({', '.join(PRESETS)}) or compose "
                "controller+estimator+start (e.g. pursuit+rls-increments+umbmark-scaled)"
            )
        if len(parts) > 4:
            raise MethodError(f"method {text!r}: at most controller+estimator+start+localizer")
        return cls(*parts)

    @property
    def name(self) -> str:
        """The name users type: the preset's, else ``controller+estimator+start[+localizer]``."""
        preset = _PRESET_NAMES.get(self)
        if preset is not None:
            return preset
        parts = [self.controller.name, self.estimator.name, str(self.start)]
        if self.localizer is not (LocalizerSource.OWN if self.estimator.own_filter else LocalizerSource.RUN):
            parts.append(str(self.localizer))
        return "+".join(parts)

    def __str__(self) -> str:
        return self.name

    @property
    def composition(self) -> dict[str, str]:
        """Its parts by name, as a record's header keeps them (``Method(**composition)`` rebuilds it)."""
        return {
            "controller": self.controller.name,
            "estimator": self.estimator.name,
            "start": str(self.start),
            "localizer": str(self.localizer),
        }

    @property
    def replans(self) -> bool:
        """Whether legs are planned from the measured pose."""
        return self.controller.replans

    @property
    def tracks(self) -> bool:
        """Whether the path is followed continuously (regulated pure pursuit)."""
        return self.controller.tracks

    @property
    def adapts(self) -> bool:
        """Whether the kinematic parameters are estimated online."""
        return self.estimator.implementation is not None

    @property
    def gated(self) -> bool:
        """Whether segments shorter than the duration gate skip the estimator's update."""
        return self.estimator.gated

    @property
    def calibrated(self) -> bool:
        """Whether it needs a UMBmark calibration first."""
        return self.start is not Start.NOMINAL

    @property
    def own_localizer(self) -> bool:
        """Whether it localizes with its estimator's own filter."""
        return self.localizer is LocalizerSource.OWN


def _check(controller: ControllerPart, estimator: EstimatorPart, localizer: LocalizerSource) -> None:
    if estimator.implementation is not None and not controller.replans:
        raise MethodError(
            f"controller {controller.name} plays a series planned before the run: estimator "
            f"{estimator.name} would change nothing (use feedback or pursuit)"
        )
    if localizer is LocalizerSource.OWN and estimator.own_filter is None:
        raise MethodError(f"estimator {estimator.name} has no filter of its own to localize with")
    if localizer is LocalizerSource.RUN and estimator.own_filter is not None:
        raise MethodError(
            f"estimator {estimator.name} estimates with its own filter, which localizes the run"
        )


PRESETS: Mapping[str, Method] = MappingProxyType(
    {
        "open-loop": Method("open-loop"),
        "umbmark": Method("open-loop", start="umbmark"),
        "feedback": Method("feedback"),
        "rls": Method("feedback", "rls"),
        "rls-robust": Method("feedback", "rls-robust"),
        "rls-increments": Method("feedback", "rls-increments"),
        "umbmark-scaled": Method("open-loop", start="umbmark-scaled"),
        "umbmark-feedback": Method("feedback", start="umbmark-scaled"),
        "rls-umbmark": Method("feedback", "rls", "umbmark-scaled"),
        "rls-robust-umbmark": Method("feedback", "rls-robust", "umbmark-scaled"),
        "ekf-joint": Method("feedback", "ekf-joint"),
        **{  # each tracker, nominal and adapted
            f"{tracker}-{estimator}".removesuffix("-none"): Method(tracker, estimator)
            for tracker in ("pursuit", "mpc")
            for estimator in ("none", "rls", "rls-robust", "ekf-joint")
        },
    }
)
"""The methods compared so far, by the names records and results carry."""

_PRESET_NAMES = {method: name for name, method in PRESETS.items()}

for _name, _method in PRESETS.items():
    setattr(Method, _name.upper().replace("-", "_"), _method)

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


def tracking_reference(method: Method) -> Method:
    """Return the tracker an adapted one is measured against: its controller, the nominal model."""
    return Method(method.controller.name)
