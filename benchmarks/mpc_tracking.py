"""The model-predictive tracker against pure pursuit, nominal and adapted, on both plants; its compute.

    PYTHONPATH=src .venv/bin/python benchmarks/mpc_tracking.py [--runs 20] [--path figure-eight]
        [--plants own,mujoco] [--ticks 2000]

(`--runs 0`: the compute alone.)

For each plant and lab floor, `--path` with `ekf` localization, seeds
0..runs-1: the true cross-track RMS (m) of `pursuit`, `mpc` (the nominal
model), `mpc-rls-robust` (adapted), `mpc` driven with the floor's true
steady parameters (`Plant.effective_params`: the best a four-parameter model
does) and `mpc` with a model 10 % off those in alpha and gamma (alpha 1.1x,
gamma 0.9x: the negative control), each with its time to the goal (s) and
motor energy (J); then the nominal MPC's mean over the adapted one's and the
10 %-off one's over the true one's, with paired bootstrap 95 % intervals.

Then the compute per control tick: `ModelPredictiveTracker.command` timed
on a perfect unicycle along the path (`--ticks` ticks in all, laps
repeated), median and 99th percentile in ms, on one core (the process is
pinned to one CPU where the system allows it). Progress on stderr; the
tables on stdout.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import time

import numpy as np

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.analysis.stats import bootstrap_ci
from rlsdrive.control.mpc import ModelPredictiveTracker
from rlsdrive.datatypes import KinematicParams
from rlsdrive.kinematics import integrate_pose
from rlsdrive.paths import get_path, reference_poses
from rlsdrive.run.batch import RunFailure, RunSpec, run_batch
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind, SimulatedRobot
from rlsdrive.sim.surface_presets import get_uniform_surface

FLOORS = ("carpet", "cement", "plywood")
PLANTS = {"own": PlantKind.COMPILED, "mujoco": PlantKind.MUJOCO}
METRICS = ("cross_track_rms_m", "duration_s", "motor_energy_j")


def _note(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _truth(floor: str, plant: PlantKind) -> KinematicParams:
    robot = SimulatedRobot(floor, seed=0, plant=plant)
    return robot.plant.effective_params(get_uniform_surface(floor))


def _runs(specs: list[RunSpec]) -> dict[int, tuple[float, ...]]:
    out = {}
    for spec, result in zip(specs, run_batch(specs, jobs=None), strict=True):
        if isinstance(result, RunFailure):
            _note(f"  run failed: {result.method} seed {result.seed}: {result.reason}")
            continue
        metrics = evaluate(result)
        out[spec.seed] = (
            float(metrics.true.cross_track_rms_m or math.nan),
            float(metrics.true.duration_s),
            float(metrics.measured.motor_energy_j),
        )
    return out


def _ratio(a: dict[int, tuple[float, ...]], b: dict[int, tuple[float, ...]]) -> str:
    seeds = sorted(set(a) & set(b))
    x = np.array([a[s][0] for s in seeds])
    y = np.array([b[s][0] for s in seeds])
    r = bootstrap_ci(lambda idx: x[idx].mean(axis=-1) / y[idx].mean(axis=-1), len(seeds))
    return f"{r.mean:.2f}x [{r.ci95[0]:.2f}, {r.ci95[1]:.2f}]"


def _cell(runs: dict[int, tuple[float, ...]]) -> str:
    values = np.array(list(runs.values()))
    return f"{values[:, 0].mean():.4f} ({values[:, 1].mean():.1f} s, {values[:, 2].mean():.1f} J)"


def tracking(path_name: str, runs: int, plants: list[str]) -> None:
    path, config = get_path(path_name), ExperimentConfig.of(localization="ekf")
    print(f"{path_name}, ekf, {runs} seeds: true cross-track RMS [m] (time to the goal, motor energy)\n")
    print(
        "| plant | floor | pursuit | mpc | mpc-rls-robust | mpc, true model | mpc, 10 % off | "
        "mpc / mpc-rls-robust | 10 % off / true |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name in plants:
        kind = PLANTS[name]
        kind.prepare()
        for floor_name in FLOORS:
            floor = get_uniform_surface(floor_name)
            truth = _truth(floor_name, kind)
            off = dataclasses.replace(truth, alpha=1.1 * truth.alpha, gamma=0.9 * truth.gamma)
            cases = {
                "pursuit": (Method.PURSUIT, None),
                "mpc": (Method.MPC, None),
                "adapted": (Method.MPC_RLS_ROBUST, None),
                "true": (Method.MPC, truth),
                "off": (Method.MPC, off),
            }
            results = {}
            for label, (method, params) in cases.items():
                _note(f"{name}, {floor_name}: {label}")
                specs = [
                    RunSpec(method, floor, s, path, config, params=params, plant=kind) for s in range(runs)
                ]
                results[label] = _runs(specs)
            adapted = _ratio(results["mpc"], results["adapted"])
            ratios = f"{adapted} | {_ratio(results['off'], results['true'])}"
            cells = " | ".join(_cell(results[k]) for k in cases)
            print(f"| {name} | {floor_name} | {cells} | {ratios} |", flush=True)


def compute(path_name: str, ticks: int) -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    path = get_path(path_name)
    times: list[float] = []
    while len(times) < ticks:
        tracker = ModelPredictiveTracker(path)
        pose = reference_poses(path)[0]
        while len(times) < ticks:
            start = time.perf_counter()
            command = tracker.command(pose, 0.05)
            times.append(time.perf_counter() - start)
            if command is None:
                break
            pose = integrate_pose(pose, command, 0.05)
    ms = np.array(times) * 1e3
    print(
        f"\ncompute per control tick ({path_name}, perfect unicycle, {len(ms)} ticks, one core): "
        f"median {np.median(ms):.2f} ms, p99 {np.percentile(ms, 99):.2f} ms, worst {ms.max():.2f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="seeds per case (0: the compute alone)")
    parser.add_argument("--path", default="figure-eight")
    parser.add_argument("--plants", default="own,mujoco")
    parser.add_argument("--ticks", type=int, default=2000, help="control ticks timed")
    args = parser.parse_args()
    plants = [p.strip() for p in args.plants.split(",") if p.strip()]
    if args.runs == 1 or args.runs < 0 or args.ticks < 100 or any(p not in PLANTS for p in plants):
        parser.error(f"--runs needs 0 or at least 2, --ticks 100, --plants names from {', '.join(PLANTS)}")
    get_path(args.path)  # an unknown path is refused before any run
    if args.runs:
        tracking(args.path, args.runs, plants)
    compute(args.path, args.ticks)


if __name__ == "__main__":
    main()
