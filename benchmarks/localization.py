"""The figures of issue 13 and docs/localization.md: localizations and leg corrections, 200 seeds.

    .venv/bin/python benchmarks/localization.py   # every section (about an hour on 2 cores)
    .venv/bin/python benchmarks/localization.py --only white --runs 50

Sections (`--only`):

thesis
    The thesis's sensors. Each method under raw, rest-average and ekf with
    the thesis's legs, and under rest-average and ekf with corrected legs
    (``LEGS``: heading hold, arrival correction, minimum move duration);
    the best configuration's true and measured errors against the goals.
white
    The same on white sensors (2 cm, 2 deg); the best against raw feedback.
dropouts
    The thesis's sensors blind over 2 m of the path; with ekf, each
    method's true error inside the zone against outside it.

Every run is a `compare` run (its seeds 0..runs-1); the localization tables
are the ones `rlsdrive compare --localization raw,rest-average,ekf` prints.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

from rlsdrive.analysis.localization import LocalizationChoice, best_localizations, dropout_split
from rlsdrive.analysis.summary import Comparison
from rlsdrive.localization import Localization
from rlsdrive.report.console import localization_lines
from rlsdrive.report.tables import dropout_table, format_estimate
from rlsdrive.run.methods import Method
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.sensor_models import SENSOR_MODELS, SensorModel
from rlsdrive.studies.comparison import compare

FLOORS = ("carpet", "cement", "plywood")
METHODS = (Method.FEEDBACK, Method.RLS, Method.RLS_ROBUST, Method.EKF_JOINT)
LEGS = ExperimentConfig.of(
    heading_hold=True, arrival_tolerance=0.008, max_corrections=3, min_move_duration=0.5
)
"""Corrected legs, as ``rlsdrive compare --heading-hold --arrival-tolerance 0.008 --max-corrections 3
--min-move-duration 0.5``."""

MEASURED_GOAL = {"carpet": 0.008, "cement": 0.012, "plywood": 0.019}
"""m: half the thesis's RLS, measured (SPEC's thesis figures)."""
TRUE_GOAL = 0.015
ORIENTATION_GOAL = 0.5


def _runs(
    sensors: SensorModel, configs: dict[str, ExperimentConfig], runs: int, jobs: int | None
) -> dict[str, Comparison]:
    """One comparison per labelled config; the methods with their own filter only where it differs."""
    done: dict[str, Comparison] = {}
    seen_legs: set[tuple[bool, float, int, float]] = set()
    for label, config in configs.items():
        legs = (
            config.navigator.heading_hold,
            config.navigator.arrival_tolerance,
            config.navigator.max_corrections,
            config.navigator.min_move_duration,
        )
        methods = [m for m in METHODS if not m.own_localizer or legs not in seen_legs]
        seen_legs.add(legs)
        start = time.perf_counter()
        done[label] = compare(FLOORS, methods, runs, 0, config=config, jobs=jobs, sensors=sensors)
        print(f"  {label}: {len(methods)} methods x {len(FLOORS)} floors x {runs} runs "
              f"in {time.perf_counter() - start:.0f} s", flush=True)  # fmt: skip
    return done


def _configs() -> dict[str, ExperimentConfig]:
    thesis_legs = ExperimentConfig()
    return {
        "raw": thesis_legs,
        "rest-average": thesis_legs.updated(localization=Localization.REST_AVERAGE),
        "ekf": thesis_legs.updated(localization=Localization.EKF),
        "rest-average + legs": LEGS.updated(localization=Localization.REST_AVERAGE),
        "ekf + legs": LEGS.updated(localization=Localization.EKF),
    }


def _best_per_floor(choices: list[LocalizationChoice]) -> dict[str, LocalizationChoice]:
    """Pick the method and configuration with the smallest error on each floor."""
    best: dict[str, tuple[float, LocalizationChoice]] = {}
    for c in choices:
        if c.best_error is not None and (c.surface not in best or c.best_error.mean < best[c.surface][0]):
            best[c.surface] = (c.best_error.mean, c)
    return {floor: c for floor, (_, c) in best.items()}


def _verdict(ok: bool) -> str:
    return "reached" if ok else "NOT reached"


def _localization_tables(
    sensors: SensorModel, runs: int, jobs: int | None
) -> tuple[dict[str, Comparison], list[LocalizationChoice]]:
    """Every configuration on `sensors`; each method's best printed as `compare` prints it."""
    comparisons = _runs(sensors, _configs(), runs, jobs)
    choices = best_localizations(comparisons)
    print("\n".join(localization_lines(choices, FLOORS, sensors)))
    return comparisons, choices


def thesis(runs: int, jobs: int | None) -> None:
    comparisons, choices = _localization_tables(SENSOR_MODELS["thesis"], runs, jobs)
    print("\ngoals (thesis sensors): the best method and configuration of each floor")
    for floor, c in _best_per_floor(choices).items():
        r = comparisons[c.best].result(floor, c.method)
        true, measured = r.true["mean_position_error_m"], r.measured["mean_position_error_m"]
        orientation = r.measured["mean_orientation_error_deg"]
        assert true is not None and measured is not None and orientation is not None
        print(
            f"  {floor}: {c.method} with {c.best}: true {format_estimate(true, 4)} m "
            f"(goal <= {TRUE_GOAL}: {_verdict(true.mean <= TRUE_GOAL)}); "
            f"measured {format_estimate(measured, 4)} m (goal <= {MEASURED_GOAL[floor]}: "
            f"{_verdict(measured.mean <= MEASURED_GOAL[floor])}); measured orientation "
            f"{format_estimate(orientation, 2)} deg (goal <= {ORIENTATION_GOAL}: "
            f"{_verdict(orientation.mean <= ORIENTATION_GOAL)})"
        )


def white(runs: int, jobs: int | None) -> None:
    comparisons, choices = _localization_tables(SENSOR_MODELS["white"], runs, jobs)
    print("\ngoal (white sensors): the best method >= 2x better than raw feedback, true mean position error")
    for floor, c in _best_per_floor(choices).items():
        raw = comparisons["raw"].result(floor, Method.FEEDBACK).true["mean_position_error_m"]
        assert raw is not None and c.best_error is not None
        gain = raw.mean / c.best_error.mean
        print(f"  {floor}: raw feedback {format_estimate(raw, 4)}; {c.method} with {c.best} "
              f"{format_estimate(c.best_error, 4)}: {gain:.2f}x ({_verdict(gain >= 2.0)})")  # fmt: skip


def dropouts(runs: int, jobs: int | None) -> None:
    sensors = SENSOR_MODELS["dropouts"]
    configs = {k: v for k, v in _configs().items() if k in ("raw", "ekf", "ekf + legs")}
    comparisons = _runs(sensors, configs, runs, jobs)
    for label in ("ekf", "ekf + legs"):
        splits = dropout_split(comparisons[label], sensors)
        if label == "ekf":  # ekf-joint ran under the first label of the thesis's legs
            splits += [s for s in dropout_split(comparisons["raw"], sensors) if s.method is Method.EKF_JOINT]
        print(f"\ndropouts, {label}: true mean position error at the waypoints the beacons cannot see")
        print(dropout_table(splits))
        adaptive = [s for s in splits if s.method.adapts and s.ratio is not None]
        print(f"goal: every adaptive method within 2x: "
              f"{_verdict(all(s.ratio <= 2.0 for s in adaptive))}")  # type: ignore[operator]  # fmt: skip
    raw = dropout_split(comparisons["raw"], sensors)
    print("\ndropouts, raw (the last position stays readable: the thesis's way sees a frozen robot)")
    print(dropout_table(raw))
    failed = {
        f"{floor} {method}": len(comparisons["raw"].result(floor, method).failures)
        for floor in FLOORS
        for method in comparisons["raw"].methods
    }
    print(f"runs abandoned with raw (of {runs}; a sensor jump when positions return): {failed}")


SECTIONS: dict[str, Callable[[int, int | None], None]] = {
    "thesis": thesis,
    "white": white,
    "dropouts": dropouts,
}


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--runs", type=int, default=200, help="seeds per method and floor (default: 200)")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: every core)")
    parser.add_argument("--only", default=",".join(SECTIONS), help=f"sections, of {','.join(SECTIONS)}")
    args = parser.parse_args()
    chosen = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in chosen if s not in SECTIONS]
    if unknown or args.runs < 2:
        parser.error(f"unknown section {unknown[0]!r}" if unknown else "--runs must be at least 2")
    for name in chosen:
        print(
            f"\n== {name} (python benchmarks/localization.py --only {name} --runs {args.runs}) ==", flush=True
        )
        start = time.perf_counter()
        SECTIONS[name](args.runs, args.jobs)
        print(f"({name}: {time.perf_counter() - start:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
