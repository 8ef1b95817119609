"""Build a method's parts for one run, from the classes its rows name (`rlsdrive.run.methods`).

Each row names its implementation as ``module:Class``; the class is imported
here, when a run needs it, and made by its ``from_settings`` constructor.
"""

from __future__ import annotations

import importlib
from typing import Any, Protocol, cast

from rlsdrive.calibration import UmbmarkRecord
from rlsdrive.datatypes import KinematicParams, RobotGeometry
from rlsdrive.localization import LocalizerInputs
from rlsdrive.paths import WaypointPath
from rlsdrive.ports import Estimator, Localizer
from rlsdrive.run.methods import Method, Start
from rlsdrive.settings import ExperimentConfig

__all__ = ["build_controller", "build_estimator", "build_own_localizer", "implementation", "start_params"]


class _ControllerClass(Protocol):
    def from_settings(
        self, path: WaypointPath, geometry: RobotGeometry, config: ExperimentConfig, replans: bool
    ) -> Any: ...


class _EstimatorClass(Protocol):
    def from_settings(
        self,
        geometry: RobotGeometry,
        config: ExperimentConfig,
        initial: KinematicParams,
        localizer: Localizer,
    ) -> Estimator: ...


def implementation(reference: str) -> Any:
    """Import what ``module:attribute`` names (a row's implementation)."""
    module, _, attribute = reference.partition(":")
    return getattr(importlib.import_module(module), attribute)


def build_controller(
    method: Method, path: WaypointPath, geometry: RobotGeometry, config: ExperimentConfig
) -> Any:
    """Make the method's controller for one run along `path`: a `Controller`, or a tracker (`tracks`)."""
    cls = cast(_ControllerClass, implementation(method.controller.implementation))
    return cls.from_settings(path, geometry, config, method.replans)


def build_estimator(
    method: Method,
    geometry: RobotGeometry,
    config: ExperimentConfig,
    initial: KinematicParams,
    localizer: Localizer,
) -> Estimator | None:
    """Make the method's estimator, starting at `initial`; None when it does not adapt."""
    if method.estimator.implementation is None:
        return None
    cls = cast(_EstimatorClass, implementation(method.estimator.implementation))
    return cls.from_settings(geometry, config, initial, localizer)


def build_own_localizer(method: Method, inputs: LocalizerInputs) -> Localizer | None:
    """Make the method's own localizer (its estimator's filter); None when it uses the run's."""
    if method.estimator.own_filter is None or not method.own_localizer:
        return None
    return cast(Localizer, implementation(method.estimator.own_filter)(inputs))


def start_params(start: Start, calibration: UmbmarkRecord | None) -> KinematicParams | None:
    """Return the parameters a start takes from a calibration (None: the nominal model).

    Raises
    ------
    ValueError
        A calibrated start without a calibration.
    """
    if start is Start.NOMINAL:
        return None
    if calibration is None:
        raise ValueError(f"a {start} start needs a UMBmark calibration")
    return calibration.result.params if start is Start.UMBMARK else calibration.scaled_params
