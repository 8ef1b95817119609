"""The simulator's speed on the thesis path: the reference plant against the compiled one, side by side.

    .venv/bin/python benchmarks/bench_simulation.py [--repeats 20] [--surface cement]

Two measures, medians over `--repeats` seeds, both plants timed in the same run:

- **plant**: the calls one thesis run of `rls` makes to its plant (every
  hold, stop, wait and placement, in order, with its arguments), recorded
  once per seed and replayed on a fresh plant of each kind: the plant's own
  cost, what compiling it changes;
- **run**: whole `simulate` runs of three methods (the controller,
  estimator, sensors and records included, which stay Python).

It prints milliseconds per run, the ratio, and the largest difference
between the two plants' logged trajectories (round-off, or nothing).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

from rlsdrive.paths import reference_poses, thesis_path
from rlsdrive.run.options import RobotSetup
from rlsdrive.run.runner import run_experiment
from rlsdrive.run.simulate import RobotOptions, simulate
from rlsdrive.sim.plant import Plant
from rlsdrive.sim.robot import PlantKind, SimulatedRobot
from rlsdrive.sim.surface_presets import get_surface, uniform_surface_names

# Not `hold_dithered`: it carries its dither on in place, so the slices it makes (the reference's
# `hold_slices` calls) are what is recorded and replayed.
_DRIVING = ("hold_slices", "hold", "step", "stop", "wait", "place")


def record_calls(method: str, surface: str, seed: int) -> list[tuple[str, tuple[Any, ...]]]:
    """Record the calls a run of `method` makes to its plant, in order (the outermost only: the reference's
    `hold_slices` calls `hold`), the reference plant running it."""
    calls: list[tuple[str, tuple[Any, ...]]] = []
    depth = [0]

    def recording(name: str, original: Callable[..., None]) -> Callable[..., None]:
        def call(*args: Any) -> None:
            if depth[0] == 0:
                calls.append((name, args))
            depth[0] += 1
            try:
                original(*args)
            finally:
                depth[0] -= 1

        return call

    robot = _robot(surface, seed, PlantKind.REFERENCE)
    for name in _DRIVING:
        setattr(robot.plant, name, recording(name, getattr(robot.plant, name)))
    run_experiment(
        method,
        robot,
        robot,
        thesis_path(),
        robot=RobotSetup(geometry=robot.physics.geometry, truth=robot, clock=robot),
    )
    return calls


def _robot(surface: str, seed: int, kind: PlantKind) -> SimulatedRobot:
    return SimulatedRobot(surface, seed, start=reference_poses(thesis_path())[0], plant=kind)


def replay(plant: Plant, calls: list[tuple[str, tuple[Any, ...]]]) -> float:
    """Seconds the plant takes for `calls`."""
    start = time.perf_counter()
    for name, args in calls:
        getattr(plant, name)(*args)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--surface", default="cement", choices=uniform_surface_names())
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")
    kinds = (PlantKind.REFERENCE, PlantKind.COMPILED)
    _robot(args.surface, 0, PlantKind.COMPILED).plant.stop()  # compile (or load) before timing

    plant_times: dict[PlantKind, list[float]] = {kind: [] for kind in kinds}
    gap = 0.0
    steps = 0
    for seed in range(args.repeats):
        calls = record_calls("rls", args.surface, seed)
        plants = {}
        for kind in kinds:
            plants[kind] = _robot(args.surface, seed, kind).plant
            plant_times[kind].append(replay(plants[kind], calls))
        reference, compiled = plants[PlantKind.REFERENCE], plants[PlantKind.COMPILED]
        steps = len(reference.times)
        for a, b in (
            (reference.xs, compiled.xs),
            (reference.ys, compiled.ys),
            (reference.thetas, compiled.thetas),
        ):
            gap = max(gap, max(abs(u - v) for u, v in zip(a, b, strict=True)))
    print(f"the thesis path on {args.surface}, median of {args.repeats} seeds (ms per run)")
    _line("plant (rls's calls replayed)", plant_times, f"{steps} steps; largest gap {gap:.1e} m or rad")

    for method in ("open-loop", "feedback", "rls"):
        run_times: dict[PlantKind, list[float]] = {kind: [] for kind in kinds}
        for seed in range(args.repeats):
            for kind in kinds:
                start = time.perf_counter()
                simulate(method, get_surface(args.surface), seed, robot_options=RobotOptions(plant=kind))
                run_times[kind].append(time.perf_counter() - start)
        _line(f"run: {method}", run_times, "")


def _line(label: str, times: dict[PlantKind, list[float]], note: str) -> None:
    reference = statistics.median(times[PlantKind.REFERENCE]) * 1e3
    compiled = statistics.median(times[PlantKind.COMPILED]) * 1e3
    print(
        f"  {label:30s} reference {reference:7.2f}  compiled {compiled:6.2f}  "
        f"ratio {reference / compiled:5.1f}x  {note}"
    )


if __name__ == "__main__":
    main()
