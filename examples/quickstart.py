"""The README's Python quick start: one RLS run on simulated carpet, then its metrics."""

from rlsdrive import evaluate, run_experiment, thesis_path
from rlsdrive.run.options import RobotSetup, RunLog
from rlsdrive.sim import SimulatedRobot

robot = SimulatedRobot("carpet", seed=1)
record = run_experiment(
    "rls",
    robot,
    robot,
    thesis_path(),
    robot=RobotSetup(truth=robot, clock=robot),
    log=RunLog(surface="carpet", seed=1),
)
metrics = evaluate(record)
print(
    f"measured mean error: {metrics.measured.mean_position_error_m:.3f} m, "
    f"{metrics.measured.mean_orientation_error_deg:.2f} deg"
)
assert metrics.true is not None
print(
    f"true mean error:     {metrics.true.mean_position_error_m:.3f} m, "
    f"{metrics.true.mean_orientation_error_deg:.2f} deg"
)
print("final estimate:", record.estimates[-1][1])
record.save("quickstart_record.jsonl")
