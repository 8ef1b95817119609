"""This plant's turn slip: the arc's yaw loss with and without it, and what it changes.

    PYTHONPATH=src .venv/bin/python benchmarks/turn_slip.py [--runs 30]

Until 0b282f2 the plant's turn scrub, c_turn tanh(w_kin / w_0), did not depend
on the rolling speed, so an arc of large radius lost a large share of its yaw
rate (0.70 of it kept on a 1.2 m arc of cement, against 0.95 on the spot;
MuJoCo keeps 0.95 on both). The presets now have a turn-slip length l
(`Surface.turn_slip_length`, the wheel radius): the scrub develops with
w_kin / (w_0 + |V| / l), on the spot as before, on an arc of radius R with
about l / R of its spot value (tyre theory's turn slip, the Magic Formula's
R0 phi). For each lab floor, the former law (no turn slip, the knobs it was
calibrated with, `FORMER_KNOBS`) against the presets (`make calibrate`):

1. the knobs and the open-loop row on the calibration seeds (the thesis's /
   the former law's / the presets');
2. the mean of gamma and psi on the spot and on arcs, ideal floor
   (`mujoco_effects.arc_gammas`);
3. the figure eight with `ekf` localization, `pursuit` against `pursuit-rls`,
   `--runs` seeds: true cross-track RMS and the paired ratio with its 95 %
   bootstrap interval;
4. the thesis path, `feedback`, `rls`, `rls-robust`: true mean position error.
Progress on stderr; the tables on stdout.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np
from mujoco_effects import arc_gammas

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.analysis.stats import bootstrap_ci
from rlsdrive.paths import figure_eight_path, thesis_path
from rlsdrive.run.batch import RunFailure, RunSpec, run_batch
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.surface import Surface
from rlsdrive.sim.surface_presets import get_uniform_surface
from rlsdrive.studies.floor_calibration import CALIBRATION_RUNS, CALIBRATION_SEED, open_loop_errors

FLOORS = ("carpet", "cement", "plywood")
FORMER_KNOBS = {
    "carpet": {"turn_resistance": 0.108341, "compression_stiffness": 15260.7},
    "cement": {"turn_resistance": 0.325087, "compression_stiffness": 1e7},
    "plywood": {"turn_resistance": 0.262451, "compression_stiffness": 1e7},
}
"""The calibrated knobs of the presets without turn slip (src/rlsdrive/sim/calibration.json at edeba69)."""
LABELS = ("no turn slip", "turn slip")
THESIS_METHODS = (Method.FEEDBACK, Method.RLS, Method.RLS_ROBUST)


def _note(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _errors(specs: list[RunSpec], metric: str) -> dict[int, float]:
    out: dict[int, float] = {}
    for spec, result in zip(specs, run_batch(specs, jobs=None), strict=True):
        if isinstance(result, RunFailure):
            _note(f"  run failed: {result.method} seed {result.seed}: {result.reason}")
            continue
        out[spec.seed] = float(getattr(evaluate(result).true, metric))
    return out


def _ratio(nominal: dict[int, float], adapted: dict[int, float]) -> tuple[float, float, float]:
    seeds = sorted(set(nominal) & set(adapted))
    a = np.array([nominal[s] for s in seeds])
    b = np.array([adapted[s] for s in seeds])
    ratio = bootstrap_ci(lambda idx: a[idx].mean(axis=-1) / b[idx].mean(axis=-1), len(seeds))
    return ratio.mean, ratio.ci95[0], ratio.ci95[1]


def _former(name: str) -> Surface:
    return dataclasses.replace(get_uniform_surface(name), turn_slip_length=None, **FORMER_KNOBS[name])


def _knobs(surface: Surface) -> str:
    errors = open_loop_errors(surface, CALIBRATION_RUNS, CALIBRATION_SEED)
    return (
        f"{surface.turn_resistance:.4g} / {surface.compression_stiffness:.4g} | "
        f"{errors[0]:.4f} / {errors[1]:.3f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30, help="seeds per tracking and thesis cell")
    args = parser.parse_args()
    if args.runs < 2:
        parser.error("--runs needs at least 2")
    PlantKind.COMPILED.prepare()

    floors = {n: (_former(n), get_uniform_surface(n)) for n in FLOORS}
    print(f"Knobs (turn_resistance / compression_stiffness N/m) and open loop on the {CALIBRATION_RUNS} "
          "calibration seeds (mean position m / orientation deg)\n")  # fmt: skip
    print("| floor | scrub | knobs | open loop |")
    print("|---|---|---|---|")
    for name, variants in floors.items():
        for label, surface in zip(LABELS, variants, strict=True):
            _note(f"{name}, {label}: open loop")
            print(f"| {name} | {label} | {_knobs(surface)} |", flush=True)

    print("\nMean of gamma and psi, ideal floor: on the spot, arcs 0.84 m and 0.31 m nominal\n")
    print("| floor | scrub | on the spot | arcs 0.84 m | arcs 0.31 m |")
    print("|---|---|---|---|---|")
    for name, variants in floors.items():
        for label, surface in zip(LABELS, variants, strict=True):
            spot, wide, tight = arc_gammas(surface, PlantKind.COMPILED)
            print(f"| {name} | {label} | {spot:.3f} | {wide:.3f} | {tight:.3f} |")

    config = ExperimentConfig.of(localization="ekf")
    eight, thesis = figure_eight_path(), thesis_path()
    print(f"\nFigure eight, ekf, {args.runs} seeds: true cross-track RMS (m), pursuit / pursuit-rls\n")
    print("| floor | scrub | pursuit | pursuit-rls | ratio [95 % CI] |")
    print("|---|---|---|---|---|")
    for name, variants in floors.items():
        for label, surface in zip(LABELS, variants, strict=True):
            _note(f"{name}, {label}: tracking")
            rms = {
                m: _errors(
                    [RunSpec(m, surface, s, eight, config) for s in range(args.runs)], "cross_track_rms_m"
                )
                for m in (Method.PURSUIT, Method.PURSUIT_RLS)
            }
            ratio, low, high = _ratio(rms[Method.PURSUIT], rms[Method.PURSUIT_RLS])
            mean = {m: float(np.mean(list(v.values()))) for m, v in rms.items()}
            print(
                f"| {name} | {label} | {mean[Method.PURSUIT]:.4f} | {mean[Method.PURSUIT_RLS]:.4f} | "
                f"{ratio:.2f}x [{low:.2f}, {high:.2f}] |",
                flush=True,
            )

    plain = ExperimentConfig()
    print(f"\nThesis path, {args.runs} seeds: true mean position error (m)\n")
    print("| floor | scrub | " + " | ".join(str(m) for m in THESIS_METHODS) + " |")
    print("|---|---|" + "---|" * len(THESIS_METHODS))
    for name, variants in floors.items():
        for label, surface in zip(LABELS, variants, strict=True):
            _note(f"{name}, {label}: thesis path")
            cells = []
            for m in THESIS_METHODS:
                errors = _errors(
                    [RunSpec(m, surface, s, thesis, plain) for s in range(args.runs)], "mean_position_error_m"
                )
                cells.append(f"{np.mean(list(errors.values())):.4f}")
            print(f"| {name} | {label} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
