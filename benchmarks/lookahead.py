"""The lookahead's part in continuous tracking: the dropout scenario at four lookahead distances.

    PYTHONPATH=src .venv/bin/python benchmarks/lookahead.py [--runs 20]

The figure eight on the mixed floor with the ``dropouts`` sensors and ``ekf``
localization (``pursuit-ekf-joint``: its own filter), as in
``tracking_figure.py``, with Nav2's ``lookahead_dist`` L set to 0.3, 0.45,
0.6 (Nav2's default) and 0.9 m. For each L: the same pure pursuit on a
perfect unicycle (``tracking_figure.perfect``: no slip, exact poses), and
the mean true cross-track RMS of ``pursuit``, ``pursuit-rls-robust`` and
``pursuit-ekf-joint`` over seeds 0..runs-1, with the nominal tracker's mean
over each adapted one's. Progress on stderr; the table on stdout.
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from tracking_figure import perfect

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.paths import figure_eight_path
from rlsdrive.run.batch import RunFailure, RunSpec, run_batch
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.settings.tracker import PursuitSettings
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.sensor_models import DROPOUT_SENSORS
from rlsdrive.sim.surface_presets import get_surface

LOOKAHEADS = (0.3, 0.45, 0.6, 0.9)
TRACKERS = (Method.PURSUIT, Method.PURSUIT_RLS_ROBUST, Method.PURSUIT_EKF_JOINT)


def _rms(method: Method, config: ExperimentConfig, runs: int) -> float:
    path, floor = figure_eight_path(), get_surface("mixed")
    specs = [RunSpec(method, floor, s, path, config, sensors=DROPOUT_SENSORS) for s in range(runs)]
    values = []
    for result in run_batch(specs, jobs=None):
        if isinstance(result, RunFailure):
            print(f"  run failed: {result.method} seed {result.seed}: {result.reason}", file=sys.stderr)
            continue
        rms = evaluate(result).true.cross_track_rms_m
        assert rms is not None
        values.append(rms)
    return float(np.mean(values))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="seeds per tracker and lookahead")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs needs at least 1")
    PlantKind.COMPILED.prepare()
    print(f"Dropout scenario, {args.runs} seeds: true cross-track RMS (m)\n")
    print("| L [m] | perfect robot | " + " | ".join(str(m) for m in TRACKERS) + " | ratio (robust, joint) |")
    print("|---|---|---|---|---|---|")
    for lookahead in LOOKAHEADS:
        settings = PursuitSettings(lookahead_dist=lookahead)
        config = ExperimentConfig.of(localization="ekf", pursuit=settings)
        _, errors = perfect(settings)
        floor = math.sqrt(sum(e * e for e in errors) / len(errors))
        print(f"L = {lookahead} m", file=sys.stderr, flush=True)
        rms = [_rms(m, config, args.runs) for m in TRACKERS]
        label = f"{lookahead} (Nav2)" if lookahead == PursuitSettings().lookahead_dist else f"{lookahead}"
        print(
            f"| {label} | {floor:.4f} | " + " | ".join(f"{v:.4f}" for v in rms) + " | "
            f"{rms[0] / rms[1]:.2f}x, {rms[0] / rms[2]:.2f}x |",
            flush=True,
        )


if __name__ == "__main__":
    main()
