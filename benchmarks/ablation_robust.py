"""Ablation of the robust estimator: each remedy off in turn.

    .venv/bin/python benchmarks/ablation_robust.py [--updates 72000]

For every variant: the first violation in each hour-long scenario
(`rlsdrive.studies.scenarios`), and the median number of updates to
recover within 5 % after a -20 % step of the right wheel's radius.
"""

from __future__ import annotations

import argparse
import statistics
from dataclasses import replace

from rlsdrive.datatypes import X80PRO
from rlsdrive.estimation.kinematic_rls import KinematicRLS
from rlsdrive.estimation.robust import RobustKinematicRLS, RobustSettings
from rlsdrive.studies.scenarios import SCENARIOS, health_violations, recovery_updates

REMEDIES = ("directional", "bounded", "outliers", "projection", "change_detection")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=72_000)
    args = parser.parse_args()
    variants: dict[str, object] = {"thesis's plain RLS": None, "robust, all remedies": RobustSettings()}
    for remedy in REMEDIES:
        variants[f"robust without {remedy}"] = replace(RobustSettings(), **{remedy: False})
    for name, settings in variants.items():

        def build(settings: object = settings) -> KinematicRLS | RobustKinematicRLS:
            if settings is None:
                return KinematicRLS(X80PRO)
            assert isinstance(settings, RobustSettings)
            return RobustKinematicRLS(X80PRO, settings)

        cells = []
        for kind in SCENARIOS:
            found = health_violations(build(), kind, args.updates)
            cells.append(f"{kind}: {'ok' if not found else found[0]}")
        recovery = statistics.median(recovery_updates(build(), seed) for seed in range(5))
        print(f"{name}\n    recovery {recovery:g} updates\n    " + "\n    ".join(cells))


if __name__ == "__main__":
    main()
