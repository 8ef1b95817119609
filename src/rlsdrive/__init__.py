"""rlsdrive: adaptive motion control of differential-drive robots on real floors.

The thesis's method (online RLS estimation of the kinematic parameters
{alpha, beta, gamma, psi}, wheel commands from the corrected model), the
navigation baselines it is compared with, and a physical simulator of the
Dr Robot X80Pro on carpet, cement and plywood.
"""

from rlsdrive.analysis.metrics import ErrorMetrics, RunMetrics, evaluate
from rlsdrive.datatypes import (
    X80PRO,
    BodyVelocity,
    DriveCommand,
    KinematicParams,
    MotionSample,
    Point,
    Pose,
    RobotGeometry,
    WheelSpeeds,
)
from rlsdrive.paths import WaypointPath, load_path, thesis_path
from rlsdrive.run.methods import Method
from rlsdrive.run.record import RunRecord
from rlsdrive.run.runner import run_experiment
from rlsdrive.settings import ExperimentConfig

__version__ = "0.1.0"

__all__ = [
    "X80PRO",
    "BodyVelocity",
    "DriveCommand",
    "ErrorMetrics",
    "ExperimentConfig",
    "KinematicParams",
    "Method",
    "MotionSample",
    "Point",
    "Pose",
    "RobotGeometry",
    "RunMetrics",
    "RunRecord",
    "WaypointPath",
    "WheelSpeeds",
    "evaluate",
    "load_path",
    "run_experiment",
    "thesis_path",
]
