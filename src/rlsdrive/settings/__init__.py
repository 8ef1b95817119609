"""Every setting of rlsdrive, declared once with its unit, range and help (`declare`).

The components a run is made of each have their settings class:
`NavigatorSettings`, `EstimatorSettings`, `LocalizerSettings` (with the
filter's `EkfSettings`), `TrackerSettings` (with `PursuitSettings`);
`ExperimentConfig` holds one of each. The command line, its ``--help`` and
docs/settings.md are generated from these declarations.
"""

from rlsdrive.settings.choices import Localization, SpeedMeasure
from rlsdrive.settings.estimator import EstimatorSettings
from rlsdrive.settings.experiment import ExperimentConfig
from rlsdrive.settings.localizer import EkfSettings, LocalizerSettings
from rlsdrive.settings.navigator import NavigatorSettings
from rlsdrive.settings.tracker import PursuitSettings, TrackerSettings

__all__ = [
    "EkfSettings",
    "EstimatorSettings",
    "ExperimentConfig",
    "Localization",
    "LocalizerSettings",
    "NavigatorSettings",
    "PursuitSettings",
    "SpeedMeasure",
    "TrackerSettings",
]
