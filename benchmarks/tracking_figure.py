"""Where continuous tracking loses its accuracy: one run of each tracker, and the perfect robot's floor.

    .venv/bin/python benchmarks/tracking_figure.py [--seed 0] [--figure docs/images/tracking.png]

The figure eight on the mixed floor (left lobe on plywood, right lobe on
carpet) with the ``dropouts`` sensors, whose blind strip covers the right
lobe's tip; localization ``ekf`` (``pursuit-ekf-joint``: its own filter).
For each tracker, the true distance from the path at every control tick
against the time; the blind stretch is shaded. Beside them, the same
regulated pure pursuit driving a perfect unicycle (no slip, exact poses,
20 Hz): what pure pursuit's lookahead costs whatever the model — the floor
no kinematic model can remove. Prints each run's RMS and largest distance.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from matplotlib.figure import Figure

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.control.pursuit import RegulatedPurePursuit
from rlsdrive.kinematics import integrate_pose
from rlsdrive.localization import Localization
from rlsdrive.paths import figure_eight_path, reference_poses
from rlsdrive.report.styles import colour
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.tracker import PursuitSettings
from rlsdrive.sim.sensor_models import DROPOUT_SENSORS
from rlsdrive.studies.single_run import simulated_run

TRACKERS = (Method.PURSUIT, Method.PURSUIT_RLS, Method.PURSUIT_RLS_ROBUST, Method.PURSUIT_EKF_JOINT)
PERIOD = 0.05


def perfect(settings: PursuitSettings | None = None) -> tuple[list[float], list[float]]:
    """Measure times and distances from the path of pure pursuit driving a perfect unicycle."""
    path = figure_eight_path()
    tracker = RegulatedPurePursuit(path, settings)
    pose = reference_poses(path)[0]
    times, errors = [], []
    t = 0.0
    while (command := tracker.command(pose, PERIOD)) is not None:
        pose = integrate_pose(pose, command, PERIOD)
        t += PERIOD
        times.append(t)
        errors.append(path.distance_to(pose.point))
    return times, errors


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--figure", type=Path, default=None)
    args = parser.parse_args()
    path = figure_eight_path()
    config = ExperimentConfig.of(localization=Localization.EKF)
    runs = {}
    for method in TRACKERS:
        record, _ = simulated_run(method, "mixed", args.seed, path, config, DROPOUT_SENSORS)
        ticks = [t for s in record.segments for t in s.track]
        metrics = evaluate(record).true
        assert metrics is not None and metrics.cross_track_rms_m is not None
        runs[method] = (
            [t.time for t in ticks],
            [path.distance_to(t.true.point) for t in ticks if t.true is not None],
            [DROPOUT_SENSORS.sees(t.true.x, t.true.y) for t in ticks if t.true is not None],
        )
        print(
            f"{method!s:20s} cross-track RMS {metrics.cross_track_rms_m:.4f} m, "
            f"largest {metrics.cross_track_max_m:.3f} m, {metrics.duration_s:.1f} s"
        )
    floor_t, floor_e = perfect()
    rms = math.sqrt(sum(e * e for e in floor_e) / len(floor_e))
    print(
        f"{'perfect unicycle':20s} cross-track RMS {rms:.4f} m, largest {max(floor_e):.3f} m "
        "(pursuit's own floor)"
    )
    if args.figure:
        figure = Figure(figsize=(10, 4))
        axes = figure.add_subplot(1, 1, 1)
        times, _, seen = runs[Method.PURSUIT]
        for t, visible in zip(times, seen, strict=True):
            if not visible:
                axes.axvspan(t - PERIOD / 2, t + PERIOD / 2, color="0.9", linewidth=0)
        for method, (times, errors, _) in runs.items():
            axes.plot(times, errors, label=str(method), color=colour(method), linewidth=1.2)
        axes.plot(floor_t, floor_e, label="perfect unicycle (pursuit's floor)", color="black", linestyle="--")
        axes.set_xlabel("time [s]")
        axes.set_ylabel("true distance from the path [m]")
        axes.set_title(
            f"figure eight, mixed floor, dropouts (shaded: no position), seed {args.seed}; ekf localization"
        )
        axes.grid(True, alpha=0.3)
        axes.legend(fontsize=8)
        figure.tight_layout()
        args.figure.parent.mkdir(parents=True, exist_ok=True)
        figure.savefig(args.figure, dpi=110)
        print(f"wrote {args.figure}")


if __name__ == "__main__":
    main()
