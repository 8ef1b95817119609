"""Every setting of rlsdrive, declared once with its unit, range and help (`declare`).

The components a run is made of each have their settings class:
`NavigatorSettings`, `EstimatorSettings`, `LocalizerSettings` (with the
filter's `EkfSettings`), `TrackerSettings` (with `PursuitSettings`);
`ExperimentConfig` holds one of each. The command line, its ``--help`` and
docs/settings.md are generated from these declarations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.settings.choices import Localization as Localization
    from rlsdrive.settings.choices import SpeedMeasure as SpeedMeasure
    from rlsdrive.settings.estimator import EstimatorSettings as EstimatorSettings
    from rlsdrive.settings.experiment import ExperimentConfig as ExperimentConfig
    from rlsdrive.settings.localizer import EkfSettings as EkfSettings
    from rlsdrive.settings.localizer import LocalizerSettings as LocalizerSettings
    from rlsdrive.settings.navigator import NavigatorSettings as NavigatorSettings
    from rlsdrive.settings.tracker import MpcSettings as MpcSettings
    from rlsdrive.settings.tracker import PursuitSettings as PursuitSettings
    from rlsdrive.settings.tracker import TrackerSettings as TrackerSettings

__all__, __getattr__, __dir__ = exports(__name__, __file__)
