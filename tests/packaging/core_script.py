"""Run in a venv that holds rlsdrive's core alone (numpy, scipy): what it must do there."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

from rlsdrive import X80PRO, KinematicParams, Method, RunRecord, run_experiment, thesis_path
from rlsdrive.datatypes import BodyVelocity, DriveCommand, MotionSample, Pose, WheelSpeeds
from rlsdrive.estimation import KinematicRLS
from rlsdrive.kinematics import integrate_pose, rim_speeds
from rlsdrive.run.options import RobotSetup

OPTIONAL = ("numba", "matplotlib", "orjson", "yaml", "tqdm", "starlette", "serial", "foxglove", "filterpy")


class MyRobot:
    """The script's own robot: it drives exactly as alpha..psi = TRUE say, on its own clock."""

    TRUE = KinematicParams(1.04, 0.97, 0.95, 1.02)

    def __init__(self) -> None:
        self.pose, self.t = Pose(0.0, 0.0, 0.0), 0.0

    def drive(self, command: DriveCommand) -> None:
        right, left = rim_speeds(command.wheels, X80PRO)
        p = self.TRUE
        velocity = BodyVelocity(
            (p.alpha * right + p.beta * left) / 2, (p.gamma * right - p.psi * left) / X80PRO.wheel_separation
        )
        self.pose = integrate_pose(self.pose, velocity, command.duration)
        self.t += command.duration

    def stop(self) -> None:
        pass

    def read_pose(self) -> Pose:
        return self.pose

    def now(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.t += seconds


def main(out: Path) -> dict[str, object]:
    missing = [m for m in OPTIONAL if importlib.util.find_spec(m) is None]
    estimator = KinematicRLS(X80PRO, 1.0, 1e-6)  # no forgetting, a vague prior: the least-squares fit
    for right, left in ((5.0, 5.0), (5.0, -5.0), (4.0, 6.0), (6.0, 2.0)):
        wheels = WheelSpeeds(right, left)
        rims = rim_speeds(wheels, X80PRO)
        p = MyRobot.TRUE
        measured = BodyVelocity(
            (p.alpha * rims[0] + p.beta * rims[1]) / 2,
            (p.gamma * rims[0] - p.psi * rims[1]) / X80PRO.wheel_separation,
        )
        estimate = estimator.update(MotionSample(wheels, 1.0, measured))
    robot = MyRobot()
    record = run_experiment(Method.RLS, robot, robot, thesis_path(), robot=RobotSetup(clock=robot))
    record.save(out)
    again = RunRecord.load(out)
    final = again.waypoints[-1].measured
    goal = thesis_path().waypoints[-1]
    from rlsdrive.run.simulate import RobotOptions, simulate
    from rlsdrive.sim.robot import PlantKind

    simulated, _ = simulate("rls", "cement", 0, robot_options=RobotOptions(plant=PlantKind.REFERENCE))
    return {
        "simulated": simulated.end,
        "missing": missing,
        "estimate": list(estimate.as_tuple()),
        "round_trip": again == record,
        "final_error_m": math.hypot(final.x - goal.x, final.y - goal.y),
        "segments": len(again.segments),
    }


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]))))
