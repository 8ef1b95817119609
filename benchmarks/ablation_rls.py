"""Ablation of the thesis's RLS on the simulated floors: speed measure and update gate.

    .venv/bin/python benchmarks/ablation_rls.py [--runs 50]

Prints, per floor, the true mean errors of ``rls`` with the signed or the
thesis's unsigned speed measure, and with or without the 0.25 s update gate
(the thesis updates after every segment), and with or without the navigator's
guard against implausible estimates. Runs whose estimates diverge stop with
`SegmentTooLongError` and are counted, not averaged.
"""

from __future__ import annotations

import argparse

import numpy as np

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.run.runner import SegmentTooLongError
from rlsdrive.run.simulate import simulate
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.surface_presets import get_surface

VARIANTS = {
    "signed, gate 0.25 s (default)": ExperimentConfig(),
    "unsigned (thesis), gate 0.25 s": ExperimentConfig.of(speed_measure="unsigned"),
    "signed, no gate": ExperimentConfig.of(min_update_duration=0.0, guard_kinematics=False),
    "unsigned, no gate (the thesis)": ExperimentConfig.of(
        speed_measure="unsigned", min_update_duration=0.0, guard_kinematics=False
    ),
    "signed, no gate, guarded": ExperimentConfig.of(min_update_duration=0.0),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    args = parser.parse_args()
    print(
        f"{'floor':8s} {'variant':32s} {'diverged':>9s} "
        f"{'pos [m]':>8s} {'orient [deg]':>12s} {'final [m]':>9s}"
    )
    for surface in ("carpet", "cement", "plywood"):
        for name, config in VARIANTS.items():
            metrics, diverged = [], 0
            for seed in range(args.runs):
                try:
                    record, _ = simulate("rls", get_surface(surface), seed, config=config)
                except SegmentTooLongError:
                    diverged += 1
                    continue
                true = evaluate(record).true
                assert true is not None
                metrics.append(true)
            pos = np.mean([m.mean_position_error_m for m in metrics]) if metrics else float("nan")
            ori = np.mean([m.mean_orientation_error_deg for m in metrics]) if metrics else float("nan")
            fin = np.mean([m.final_position_error_m for m in metrics]) if metrics else float("nan")
            print(f"{surface:8s} {name:32s} {diverged:>4d}/{args.runs:<4d} {pos:8.4f} {ori:12.2f} {fin:9.4f}")


if __name__ == "__main__":
    main()
