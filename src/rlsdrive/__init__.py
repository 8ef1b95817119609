"""rlsdrive: adaptive motion control of differential-drive robots on real floors.

The thesis's method (online RLS estimation of the kinematic parameters
{alpha, beta, gamma, psi}, wheel commands from the corrected model), the
navigation baselines it is compared with, and a physical simulator of the
Dr Robot X80Pro on carpet, cement and plywood.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rlsdrive.lazy import exports

if TYPE_CHECKING:
    from rlsdrive.analysis.metrics import ErrorMetrics as ErrorMetrics
    from rlsdrive.analysis.metrics import RunMetrics as RunMetrics
    from rlsdrive.analysis.metrics import evaluate as evaluate
    from rlsdrive.datatypes import X80PRO as X80PRO
    from rlsdrive.datatypes import BodyVelocity as BodyVelocity
    from rlsdrive.datatypes import DriveCommand as DriveCommand
    from rlsdrive.datatypes import KinematicParams as KinematicParams
    from rlsdrive.datatypes import MotionSample as MotionSample
    from rlsdrive.datatypes import Point as Point
    from rlsdrive.datatypes import Pose as Pose
    from rlsdrive.datatypes import RobotGeometry as RobotGeometry
    from rlsdrive.datatypes import WheelSpeeds as WheelSpeeds
    from rlsdrive.paths import WaypointPath as WaypointPath
    from rlsdrive.paths import load_path as load_path
    from rlsdrive.paths import thesis_path as thesis_path
    from rlsdrive.run.methods import Method as Method
    from rlsdrive.run.record import RunRecord as RunRecord
    from rlsdrive.run.runner import run_experiment as run_experiment
    from rlsdrive.settings import ExperimentConfig as ExperimentConfig

__all__, __getattr__, __dir__ = exports(__name__, __file__)

__version__ = "0.1.0"
