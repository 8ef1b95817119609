"""The step-change figure: plain and robust RLS after the right wheel loses 20 % of its radius.

    .venv/bin/python benchmarks/step_change.py [--out runs/step_change.png]

Turn-and-go samples (1 s segments, the scenario noise of
`rlsdrive.studies.scenarios`), 400 updates on the old floor, then alpha
and gamma drop by 20 %. Prints the updates each estimator needs to be back
within 5 % and draws alpha over the updates.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib.figure import Figure

from rlsdrive.datatypes import X80PRO, BodyVelocity, KinematicParams, MotionSample, WheelSpeeds
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS
from rlsdrive.kinematics import body_velocity
from rlsdrive.studies.scenarios import SIGMA_ANGULAR, SIGMA_LINEAR, TRUE_PARAMS, recovery_updates


def trace(estimator: KinematicRLS | RobustKinematicRLS, seed: int) -> list[float]:
    rng = np.random.default_rng(seed)
    t = TRUE_PARAMS
    after = KinematicParams(t.alpha * 0.8, t.beta, t.gamma * 0.8, t.psi)
    alphas = []
    for k in range(-400, 400):
        params = t if k < 0 else after
        wheels = WheelSpeeds(6.0, 6.0) if k % 2 == 0 else WheelSpeeds(5.3, -5.3)
        v = body_velocity(wheels, X80PRO, params)
        measured = BodyVelocity(
            v.linear + rng.normal(0, SIGMA_LINEAR), v.angular + rng.normal(0, SIGMA_ANGULAR)
        )
        alphas.append(estimator.update(MotionSample(wheels, 1.0, measured)).alpha)
    return alphas


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/step_change.png"))
    args = parser.parse_args()
    for name, build in (
        ("plain rls", lambda: KinematicRLS(X80PRO)),
        ("rls-robust", lambda: RobustKinematicRLS(X80PRO)),
    ):
        updates = [recovery_updates(build(), seed) for seed in range(10)]
        median, worst = np.median(updates), max(updates)
        print(f"{name:10s} updates to within 5 %: median {median:g}, max {worst} (seeds 0..9)")
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    k = np.arange(-400, 400)
    ax.plot(k, trace(KinematicRLS(X80PRO), 1), label="plain rls (the thesis's)")
    ax.plot(k, trace(RobustKinematicRLS(X80PRO), 1), label="rls-robust")
    ax.step(
        [-400, 0, 400],
        [TRUE_PARAMS.alpha, TRUE_PARAMS.alpha * 0.8, TRUE_PARAMS.alpha * 0.8],
        "k--",
        where="post",
        lw=0.8,
        label="true alpha",
    )
    ax.set_xlim(-50, 300)
    ax.set_xlabel("update (the right wheel loses 20 % of its radius at 0)")
    ax.set_ylabel("alpha")
    ax.grid(True, alpha=0.3)
    ax.legend()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
