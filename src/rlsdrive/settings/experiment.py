"""Settings of one navigation experiment: one value per component, each declared in its own module."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

from rlsdrive.settings.declare import declared, from_dict, nested, to_dict, validate
from rlsdrive.settings.estimator import EstimatorSettings
from rlsdrive.settings.localizer import LocalizerSettings
from rlsdrive.settings.navigator import NavigatorSettings
from rlsdrive.settings.tracker import TrackerSettings
from rlsdrive.values import Frozen

__all__ = ["ExperimentConfig", "component_of"]


@dataclass(frozen=True, slots=True)
class ExperimentConfig(Frozen):
    """The settings of every component a run is made of (defaults: the thesis's table 4.1).

    Build it nested (``ExperimentConfig(estimator=EstimatorSettings(lam=0.95))``)
    or by the settings' names (``ExperimentConfig.of(lam=0.95, localization="ekf")``):
    each name belongs to one component.

    Examples
    --------
    >>> from rlsdrive import ExperimentConfig
    >>> ExperimentConfig.of(lam=0.95).estimator.lam
    0.95
    >>> ExperimentConfig.of(lam=2.0)
    Traceback (most recent call last):
    ValueError: EstimatorSettings.lam must be in [0.5, 1], got 2.0
    """

    navigator: NavigatorSettings = nested(NavigatorSettings, "turn-and-go navigation")
    estimator: EstimatorSettings = nested(EstimatorSettings, "the online estimators")
    localizer: LocalizerSettings = nested(LocalizerSettings, "localization and its filter")
    tracker: TrackerSettings = nested(TrackerSettings, "continuous tracking")

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def of(cls, **settings: Any) -> ExperimentConfig:
        """Build the defaults with the settings named changed (`updated` of the defaults)."""
        return cls().updated(**settings)

    def updated(self, **settings: Any) -> ExperimentConfig:
        """Return a copy with the named settings changed, each in the component that declares it.

        Raises
        ------
        ValueError
            A name no component declares (the names listed), or a value its check refuses.
        """
        changes: dict[str, dict[str, Any]] = {}
        for name, value in settings.items():
            changes.setdefault(component_of(name), {})[name] = value
        parts = {part: dataclasses.replace(getattr(self, part), **c) for part, c in changes.items()}
        return dataclasses.replace(self, **parts)

    def to_dict(self) -> dict[str, Any]:
        """Return a plain JSON-ready dict, one table per component."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ExperimentConfig:
        """Invert `to_dict`; a record written before the components existed (its settings side by
        side, under the same names) is read as well, and a setting it lacks gets its default."""
        parts = {item.name for item in declared(cls)}
        if not isinstance(data, Mapping) or set(data) <= parts:
            return from_dict(cls, data)
        flat = {name: value for name, value in data.items() if name not in parts}
        grouped = {name: value for name, value in data.items() if name in parts}
        config = from_dict(cls, grouped)
        nested_names = {"ekf", "pursuit"}
        for name in nested_names & flat.keys():
            part = component_of(name)
            flat[name] = from_dict(type(getattr(getattr(config, part), name)), flat[name])
        return config.updated(**flat)


@cache
def _owners() -> dict[str, str]:
    owners: dict[str, str] = {}
    for part in declared(ExperimentConfig):
        for item in declared(type(part.default)):
            if item.name in owners:
                raise TypeError(
                    f"setting {item.name!r} is declared by both {owners[item.name]} and {part.name}"
                )
            owners[item.name] = part.name
    return owners


def component_of(name: str) -> str:
    """Return the component of `ExperimentConfig` that declares the setting `name`.

    Raises
    ------
    ValueError
        No component declares it (the message lists every setting).
    """
    owners = _owners()
    if name not in owners:
        raise ValueError(f"no setting {name!r}; the settings: {', '.join(owners)}")
    return owners[name]
