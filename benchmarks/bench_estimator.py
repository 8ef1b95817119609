"""The thesis's estimator step: closed form against the general RLS and padasip, on the same data.

    .venv/bin/pip install -e '.[bench]'        # padasip, for this benchmark only
    .venv/bin/python benchmarks/bench_estimator.py [--steps 20000] [--repeat 5]

One step = the thesis's two 2x2 RLS updates (alpha, beta from V; gamma, -psi
from thetadot) and, for ours, the inverse kinematics of the next wanted
velocity. Timed over the same `--steps` random segments (wheels uniform in
+/- 8 rad/s, speeds from fixed parameters plus noise), best of `--repeat`,
in microseconds per step, side by side in one run:

- ``compiled``: `FastKinematicStep.step` with ``compiled=True`` (`kinematic_step` compiled by numba,
  called from Python once a step, as a run calls it);
- ``fast``: `FastKinematicStep.step` (the same `kinematic_step` in Python);
- ``general``: `KinematicRLS.update` + `kinematics.wheel_speeds` (numpy);
- ``padasip``: two `padasip.FilterRLS(n=2)` `adapt` calls (no inverse kinematics).

It also prints the largest difference between the three final estimates (the
same equations: it should be round-off).
"""

from __future__ import annotations

import argparse
import statistics
import timeit
from collections.abc import Callable

import numpy as np
import padasip

from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, MotionSample, WheelSpeeds
from rlsdrive.estimation.fast import FastKinematicStep
from rlsdrive.estimation.kinematic_rls import KinematicRLS, regressors
from rlsdrive.kinematics import wheel_speeds

LAM, DELTA = 0.99, 0.01
TRUTH = KinematicParams(1.03, 0.98, 0.95, 0.97)
WANTED = BodyVelocity(0.5, 0.2)


def data(steps: int) -> tuple[list[WheelSpeeds], list[BodyVelocity]]:
    rng = np.random.default_rng(0)
    wheels = [WheelSpeeds(*rng.uniform(-8.0, 8.0, 2)) for _ in range(steps)]
    measured = []
    for w in wheels:
        u1, u2 = regressors(w, X80PRO)
        measured.append(
            BodyVelocity(
                float(u1 @ [TRUTH.alpha, TRUTH.beta]) + rng.normal(0.0, 0.005),
                float(u2 @ [TRUTH.gamma, -TRUTH.psi]) + rng.normal(0.0, 0.02),
            )
        )
    return wheels, measured


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    if args.steps < 1 or args.repeat < 1:
        parser.error("--steps and --repeat must be >= 1")
    wheels, measured = data(args.steps)
    samples = [MotionSample(w, 1.0, m) for w, m in zip(wheels, measured, strict=True)]
    inputs = [(regressors(w, X80PRO), m) for w, m in zip(wheels, measured, strict=True)]
    finals: dict[str, tuple[float, ...]] = {}

    def stepper(name: str, compiled: bool) -> Callable[[], None]:
        def run() -> None:
            step = FastKinematicStep(X80PRO, LAM, DELTA, compiled=compiled)
            for w, m in zip(wheels, measured, strict=True):
                step.step(w, m, WANTED)
            finals[name] = step.params.as_tuple()

        return run

    def general() -> None:
        estimator = KinematicRLS(X80PRO, LAM, DELTA)
        for s in samples:
            wheel_speeds(WANTED, X80PRO, estimator.update(s))
        finals["general"] = estimator.params.as_tuple()

    def padasip_rls() -> None:
        linear = padasip.filters.FilterRLS(n=2, mu=LAM, eps=DELTA, w=np.array([1.0, 1.0]))
        angular = padasip.filters.FilterRLS(n=2, mu=LAM, eps=DELTA, w=np.array([1.0, -1.0]))
        for (u1, u2), m in inputs:
            linear.adapt(m.linear, u1)
            angular.adapt(m.angular, u2)
        finals["padasip"] = (*linear.w, angular.w[0], -angular.w[1])

    print(f"the thesis's estimator step, {args.steps} segments, best of {args.repeat} (µs per step)")
    results = {}
    FastKinematicStep(X80PRO, compiled=True)  # compile (or load) before timing
    runs = (
        ("compiled", stepper("compiled", True)),
        ("fast", stepper("fast", False)),
        ("general", general),
        ("padasip", padasip_rls),
    )
    for name, run in runs:
        times = timeit.repeat(run, number=1, repeat=args.repeat)
        results[name] = min(times) / args.steps * 1e6
        print(
            f"  {name:8s} {results[name]:7.2f} us  (median {statistics.median(times) / args.steps * 1e6:.2f})"
        )
    for name in ("compiled", "fast"):
        print(
            f"  {name} is {results['general'] / results[name]:.1f}x the general RLS and "
            f"{results['padasip'] / results[name]:.1f}x padasip (which does no inverse kinematics)"
        )
    gaps = {
        other: max(abs(a - b) for a, b in zip(finals["compiled"], finals[other], strict=True))
        for other in ("fast", "general", "padasip")
    }
    print("  final estimates: " + ", ".join(f"compiled - {k} {v:.1e}" for k, v in gaps.items()))


if __name__ == "__main__":
    main()
