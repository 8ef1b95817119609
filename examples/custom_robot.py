"""Plug your own robot or simulator into rlsdrive: a drive base and a pose sensor.

`MyRobot` stands for anything you have: here, a unicycle whose right wheel is
3 % larger than its controller thinks. rlsdrive only needs `drive`, `stop` and
`read_pose`.
"""

import math

from rlsdrive import DriveCommand, Pose, evaluate, run_experiment, thesis_path


class MyRobot:
    def __init__(self) -> None:
        self.x = self.y = self.theta = 0.0

    def drive(self, command: DriveCommand) -> None:  # blocks for command.duration, then stops
        right = 0.0825 * 1.03 * command.wheels.right  # m/s at the right rim
        left = 0.0825 * command.wheels.left
        v, w = (right + left) / 2, (right - left) / 0.28
        for _ in range(100):  # integrate in small steps
            dt = command.duration / 100
            self.x += v * dt * math.cos(self.theta + w * dt / 2)
            self.y += v * dt * math.sin(self.theta + w * dt / 2)
            self.theta += w * dt

    def stop(self) -> None:
        pass

    def read_pose(self) -> Pose:
        return Pose(self.x, self.y, self.theta)


for method in ("open-loop", "rls"):
    robot = MyRobot()
    record = run_experiment(method, robot, robot, thesis_path())
    m = evaluate(record).measured
    print(f"{method:9s} mean error {m.mean_position_error_m:.3f} m, {m.mean_orientation_error_deg:.2f} deg")
