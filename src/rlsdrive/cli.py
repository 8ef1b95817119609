"""The ``rlsdrive`` command line.

Bad input (unknown surface or method, malformed path file, non-positive
counts) prints one line naming the problem and exits with status 2.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path as FilePath
from typing import Any, NoReturn

from tqdm import tqdm

from rlsdrive.control.turn_and_go import Method
from rlsdrive.estimation.measurement import SpeedMeasure
from rlsdrive.experiments.config import ExperimentConfig
from rlsdrive.paths import Path, PathFileError, command_series, get_path, reference_poses
from rlsdrive.sim.models import SURFACES

__all__ = ["main"]

DEFAULT_RUNS = 100


class UsageError(Exception):
    """Bad command-line input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _surfaces(text: str) -> list[str]:
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise argparse.ArgumentTypeError("give at least one surface")
    for name in names:
        if name not in SURFACES:
            raise argparse.ArgumentTypeError(f"unknown surface {name!r}; choose from {', '.join(SURFACES)}")
    return names


def _methods(text: str) -> list[str]:
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise argparse.ArgumentTypeError("give at least one method")
    choices = [str(m) for m in Method]
    for name in names:
        if name not in choices:
            raise argparse.ArgumentTypeError(f"unknown method {name!r}; choose from {', '.join(choices)}")
    return names


def _path(text: str) -> Path:
    try:
        return get_path(text)
    except PathFileError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _add_config_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = ExperimentConfig()
    group = parser.add_argument_group("estimator (defaults: the seed's table 4.1)")
    group.add_argument(
        "--lam",
        type=_positive_float,
        default=defaults.lam,
        help=f"RLS forgetting factor lambda, in (0, 1] (default: {defaults.lam})",
    )
    group.add_argument(
        "--delta",
        type=_positive_float,
        default=defaults.delta,
        help=f"RLS regularisation, P(0) = I / delta (default: {defaults.delta})",
    )
    group.add_argument(
        "--speed-measure",
        choices=[str(m) for m in SpeedMeasure],
        default=str(defaults.speed_measure),
        help="measured V: signed projection, or the seed's unsigned norm (default: signed)",
    )
    group.add_argument(
        "--min-update-duration",
        type=float,
        default=defaults.min_update_duration,
        help="segments shorter than this (s) do not update the estimator; "
        f"0 updates after every segment as the seed did (default: {defaults.min_update_duration})",
    )
    group.add_argument(
        "--no-guard",
        action="store_true",
        help="use the estimates even when implausible, as the seed did (default: fall back to the last good)",
    )


def _config(args: argparse.Namespace) -> ExperimentConfig:
    try:
        return ExperimentConfig(
            lam=args.lam,
            delta=args.delta,
            speed_measure=SpeedMeasure(args.speed_measure),
            min_update_duration=args.min_update_duration,
            guard_kinematics=not args.no_guard,
        )
    except ValueError as error:
        raise UsageError(str(error)) from None


def _add_floors_and_methods(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--surfaces",
        type=_surfaces,
        default=["carpet", "cement", "plywood"],
        help="comma-separated floors (default: carpet,cement,plywood)",
    )
    parser.add_argument(
        "--methods",
        type=_methods,
        default=["open-loop", "umbmark", "feedback", "rls", "rls-robust"],
        help="comma-separated methods (default: open-loop,umbmark,feedback,rls,rls-robust)",
    )


def _add_comparison_outputs(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", type=FilePath, default=None, help="output folder (default: runs/<timestamp>)"
    )
    parser.add_argument("--json", type=FilePath, default=None, help="also write results.json here")
    parser.add_argument("--no-records", action="store_true", help="do not write one record file per run")


def _add_umbmark_square_arguments(parser: argparse.ArgumentParser, fake: bool = False) -> None:
    side, runs = (1.0, 2) if fake else (4.0, 5)
    group = parser.add_argument_group("UMBmark squares on a bench")
    group.add_argument(
        "--umbmark-side", type=_positive_float, default=side, help=f"square side in m (default: {side:g})"
    )
    group.add_argument(
        "--umbmark-runs", type=_positive_int, default=runs, help=f"squares per direction (default: {runs})"
    )


def _load_bench(file: FilePath) -> Any:
    from rlsdrive.bench.config import BenchFileError, load_bench_config

    try:
        return load_bench_config(file)
    except BenchFileError as error:
        raise UsageError(str(error)) from None


def _cmd_bench_compare(args: argparse.Namespace, fake: bool) -> int:
    from contextlib import AbstractContextManager

    from rlsdrive.bench.runs import BenchHaltedError, bench_compare
    from rlsdrive.bench.session import BenchSession, fake_bench, open_bench
    from rlsdrive.experiments.umbmark import UmbmarkSettings
    from rlsdrive.paths import thesis_path

    if fake:

        def open_session(surface: str) -> AbstractContextManager[BenchSession]:
            return fake_bench(surface, args.seed)

    else:
        config = _load_bench(args.bench)

        def open_session(surface: str) -> AbstractContextManager[BenchSession]:
            if len(args.surfaces) > 1:
                input(f"Put the robot on the {surface} floor, at the start pose, then press Enter: ")
            return open_bench(config)

    runs = args.runs or 1
    methods = args.methods
    out: FilePath = args.out or _default_out()
    total = len(args.surfaces) * (len(methods) * runs + ("umbmark" in methods))
    squares = UmbmarkSettings(side=args.umbmark_side, runs=args.umbmark_runs)
    where = "the fake bench (loopback, simulated robot, real time)" if fake else f"the bench of {args.bench}"
    print(
        f"driving {total} runs on {where}; every run goes through the X80Pro, Marvelmind and compass drivers"
    )
    with tqdm(total=total, desc="runs", unit="run", file=sys.stderr, disable=None) as bar:
        try:
            comparison = bench_compare(
                open_session,
                args.surfaces,
                methods,
                runs,
                args.path or thesis_path(),
                config=_config(args),
                umbmark=squares,
                journal_dir=None if args.no_records else out / "records",
                progress=lambda: _advance(bar),
            )
        except BenchHaltedError as error:
            print(
                f"rlsdrive: the bench halted the robot: {error} ({len(error.records)} runs done)",
                file=sys.stderr,
            )
            return 1
    args.no_records = True  # the journals are the records
    return _report(comparison, args, out)


def _cmd_bench_run(args: argparse.Namespace, method: str, surface: str) -> int:
    from rlsdrive.bench.runs import BenchHaltedError, bench_run
    from rlsdrive.bench.session import open_bench
    from rlsdrive.experiments import plots
    from rlsdrive.experiments.metrics import evaluate
    from rlsdrive.experiments.runner import SegmentTooLongError
    from rlsdrive.hw.serial_sensors import StaleSensorError
    from rlsdrive.hw.x80 import HaltedError, LinkLostError
    from rlsdrive.paths import thesis_path

    if method == "umbmark":
        raise UsageError("the umbmark method needs a calibration: use compare --bench with it")
    config = _load_bench(args.bench)
    out: FilePath = args.out or _default_out()
    out.mkdir(parents=True, exist_ok=True)
    try:
        with open_bench(config) as session:
            record = bench_run(
                session,
                method,
                args.path or thesis_path(),
                config=_config(args),
                surface=surface,
                journal=out / "record.jsonl",
            )
    except (HaltedError, LinkLostError, StaleSensorError, BenchHaltedError) as error:
        print(
            f"rlsdrive: the bench halted the robot: {error}; record: {out / 'record.jsonl'}", file=sys.stderr
        )
        return 1
    except SegmentTooLongError as error:
        print(f"rlsdrive: the run was abandoned: {error}", file=sys.stderr)
        return 1
    except OSError as error:
        print(f"rlsdrive: cannot open the bench: {error}", file=sys.stderr)
        return 1
    m = evaluate(record).measured
    print(
        f"{method} on the bench ({config.source}): {len(record.segments)} segments; mean error "
        f"{m.mean_position_error_m:.3f} m, {m.mean_orientation_error_deg:.2f} deg; final "
        f"{m.final_position_error_m:.3f} m, {m.final_orientation_error_deg:.2f} deg"
    )
    plots.trajectory_figure(record).savefig(out / "trajectory.png", dpi=110)
    print(f"wrote {out}/: record.jsonl, trajectory.png")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    if args.bench_command == "check":
        return _cmd_bench_check(args)
    if not args.fake:
        raise UsageError("bench runs on the fakes with --fake; on the real bench use compare --bench FILE")
    return _cmd_bench_compare(args, fake=True)


def _cmd_bench_check(args: argparse.Namespace) -> int:
    from contextlib import ExitStack

    from rlsdrive.bench.check import check_bench
    from rlsdrive.bench.session import fake_config
    from rlsdrive.fakes.bench import FakeBench

    with ExitStack() as stack:
        if args.check_fake:
            config = fake_config(stack.enter_context(FakeBench("cement", 0)))
        else:
            config = _load_bench(args.config)
        reports = check_bench(config, args.duration)
    for report in reports:
        print(f"{'ok     ' if report.ok else 'MISSING'} {report.name}: {report.summary}")
    missing = [r.name for r in reports if not r.ok]
    if missing:
        print(f"rlsdrive: bench check failed: {', '.join(missing)}", file=sys.stderr)
        return 1
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    import json

    from rlsdrive.experiments import plots
    from rlsdrive.experiments.paper import PAPER_TABLE_II, PaperSettings, reproduce, true_robot
    from rlsdrive.experiments.tables import format_estimate

    out: FilePath = args.out or _default_out()
    out.mkdir(parents=True, exist_ok=True)
    print(
        "Kachour et al., VPPC 2017, table II: kinetic energy (J), mean of m V^2 / 2 over the steps; "
        f"{args.runs} runs each way, seeds {args.seed}..{args.seed + args.runs - 1}, "
        f"alpha = {args.alpha:g}; mean [95 % CI]"
    )
    header = f"{'':32s} {'paper':>8s}" + "".join(f"  {floor:>24s}" for floor in args.floors)
    results = {}
    for floor in args.floors:
        results[floor] = reproduce(PaperSettings(alpha=args.alpha, floor=floor), args.runs, args.seed)
    print(header)
    first = results[args.floors[0]]
    print(
        f"{'desired trajectory':32s} {PAPER_TABLE_II['desired']:8.4f}"
        + f"  {first.desired_j:24.4f}" * len(args.floors)
    )
    for key, label in (("without", "without adaptive controller"), ("with", "with adaptive controller")):
        cells = [
            format_estimate(r.without if key == "without" else r.with_adaptation, 4) for r in results.values()
        ]
        print(f"{label:32s} {PAPER_TABLE_II[key]:8.4f}" + "".join(f"  {c:>24s}" for c in cells))
    data = {
        "paper": PAPER_TABLE_II,
        "runs": args.runs,
        "seed": args.seed,
        "alpha": None if math.isinf(args.alpha) else args.alpha,
        "floors": {},
    }
    for floor, r in results.items():
        truth, true_geometry = true_robot(r.settings)
        radius, base = true_geometry.wheel_radius, true_geometry.wheelbase
        c1 = (truth.alpha * radius / 2, truth.beta * radius / 2)
        c2 = (truth.gamma * radius / base, -truth.psi * radius / base)
        nominal_c1, nominal_c2 = r.settings.wheel_radius / 2, r.settings.wheel_radius / r.settings.wheelbase
        print(
            f"  {floor}: true C1 = [{c1[0]:.5f}, {c1[1]:.5f}] m, C2 = [{c2[0]:.4f}, {c2[1]:.4f}] "
            f"(nominal [{nominal_c1:.5f}, ...], [{nominal_c2:.4f}, ...]); final distance to (0, 5): "
            f"{format_estimate(_mean_final(r.runs_without), 3)} m without, "
            f"{format_estimate(_mean_final(r.runs_with), 3)} m with"
        )
        data["floors"][floor] = {
            "desired_j": r.desired_j,
            "without_j": r.without.to_dict(),
            "with_j": r.with_adaptation.to_dict(),
            "true_params": dict(zip(("alpha", "beta", "gamma", "psi"), truth.as_tuple(), strict=True)),
        }
        plots.paper_path_figure(r).savefig(out / f"paper-path-{floor}.png", dpi=110)
        plots.paper_errors_figure(r).savefig(out / f"paper-errors-{floor}.png", dpi=110)
    (out / "paper.json").write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out}/: paper.json, paper-path-<floor>.png, paper-errors-<floor>.png")
    return 0


def _mean_final(runs: Sequence[Any]) -> Any:
    from rlsdrive.experiments.stats import mean_ci

    return mean_ci([r.errors_m[-1] for r in runs])


def _cmd_compass_calibrate(args: argparse.Namespace) -> int:
    from contextlib import AbstractContextManager

    from rlsdrive.bench.compass import calibrate_compass, calibration_toml
    from rlsdrive.bench.session import BenchSession, fake_bench, open_bench

    session_cm: AbstractContextManager[BenchSession] = (
        fake_bench("cement", 0, compass_lines="M") if args.fake else open_bench(_load_bench(args.bench))
    )
    with session_cm as session:
        print("turning on the spot, 1.25 turns at 30 deg/s ...", file=sys.stderr)
        try:
            calibration, samples = calibrate_compass(session)
        except ValueError as error:
            print(f"rlsdrive: compass calibration failed: {error}", file=sys.stderr)
            return 1
    text = calibration_toml(calibration)
    print(f"# {samples} raw samples; put these keys in the bench file's [compass] table")
    if args.out:
        args.out.write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0


def _default_out() -> FilePath:
    return FilePath("runs") / datetime.now().strftime("%Y%m%d-%H%M%S")


def _build_parser() -> _Parser:
    parser = _Parser(
        prog="rlsdrive",
        description="Adaptive motion control of a differential-drive robot (RLS on kinematic parameters).",
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    compare = commands.add_parser("compare", help="the seed's comparison on the simulated robot")
    _add_floors_and_methods(compare)
    compare.add_argument(
        "--runs",
        type=_positive_int,
        default=None,
        help=f"seeded runs per method and floor (default: {DEFAULT_RUNS}; 1 on a bench)",
    )
    compare.add_argument(
        "--bench",
        type=FilePath,
        default=None,
        help="run on the real bench of this bench file (docs/hardware.md)",
    )
    _add_umbmark_square_arguments(compare)
    compare.add_argument("--seed", type=int, default=0, help="seed of run 0; run k uses seed+k (default: 0)")
    compare.add_argument("--path", type=_path, default=None, help="built-in path name or .csv/.toml file")
    _add_comparison_outputs(compare)
    compare.add_argument(
        "--jobs", type=_positive_int, default=None, help="worker processes (default: all CPUs)"
    )
    compare.add_argument(
        "--umbmark-correction",
        choices=("exact", "first-order"),
        default="exact",
        help="how the umbmark method solves its squares (default: exact)",
    )
    _add_config_arguments(compare)

    run = commands.add_parser("run", help="one run on the simulated robot")
    run.add_argument("--method", type=_methods, default=["rls"], help="navigation method (default: rls)")
    run.add_argument("--surface", type=_surfaces, default=["carpet"], help="floor (default: carpet)")
    run.add_argument("--seed", type=int, default=0, help="simulator seed (default: 0)")
    run.add_argument("--path", type=_path, default=None, help="built-in path name or .csv/.toml file")
    run.add_argument("--out", type=FilePath, default=None, help="output folder (default: runs/<timestamp>)")
    run.add_argument(
        "--bench",
        type=FilePath,
        default=None,
        help="run on the real bench of this bench file (docs/hardware.md)",
    )
    _add_config_arguments(run)

    bench = commands.add_parser(
        "bench", help="the comparison through the hardware drivers, on the fake bench"
    )
    bench.add_argument("--fake", action="store_true", help="the loopback fakes around a simulated robot")
    _add_floors_and_methods(bench)
    bench.add_argument("--runs", type=_positive_int, default=1, help="runs per method and floor (default: 1)")
    bench.add_argument("--path", type=_path, default=None, help="built-in path name or .csv/.toml file")
    _add_comparison_outputs(bench)
    bench.add_argument("--seed", type=int, default=0, help="seed of the simulated robot (default: 0)")
    _add_umbmark_square_arguments(bench, fake=True)
    _add_config_arguments(bench)
    bench_commands = bench.add_subparsers(dest="bench_command", required=False, parser_class=_Parser)
    check = bench_commands.add_parser("check", help="talk to each device and say what it reads")
    check_source = check.add_mutually_exclusive_group(required=True)
    check_source.add_argument("config", nargs="?", type=FilePath, default=None, help="the bench file")
    check_source.add_argument("--fake", dest="check_fake", action="store_true", help="check the fake bench")
    check.add_argument(
        "--duration", type=_positive_float, default=2.0, help="seconds per device (default: 2)"
    )

    paper = commands.add_parser("paper", help="reproduce a paper appended to the seed")
    paper_commands = paper.add_subparsers(dest="paper_command", required=True, parser_class=_Parser)
    kachour = paper_commands.add_parser(
        "kachour2017", help="Kachour et al., VPPC 2017: increment RLS and kinetic energy (its table II)"
    )
    kachour.add_argument("--runs", type=_positive_int, default=1000, help="runs each way (default: 1000)")
    kachour.add_argument("--seed", type=int, default=0, help="seed of run 0 (default: 0)")
    kachour.add_argument(
        "--floors",
        type=_surfaces,
        default=["carpet", "cement", "plywood"],
        help="floors whose simulated X80 is the true robot (default: carpet,cement,plywood)",
    )
    kachour.add_argument(
        "--alpha",
        type=_positive_float,
        default=math.inf,
        help="perturbation decay exp(-k/alpha) (default: inf)",
    )
    kachour.add_argument(
        "--out", type=FilePath, default=None, help="output folder (default: runs/<timestamp>)"
    )

    compass = commands.add_parser("compass", help="the bench's compass")
    compass_commands = compass.add_subparsers(dest="compass_command", required=True, parser_class=_Parser)
    calibrate_compass = compass_commands.add_parser(
        "calibrate", help="turn once on the spot and write the hard-iron offsets"
    )
    compass_source = calibrate_compass.add_mutually_exclusive_group(required=True)
    compass_source.add_argument("--bench", type=FilePath, default=None, help="the bench file")
    compass_source.add_argument("--fake", action="store_true", help="on the fake bench (raw M lines)")
    calibrate_compass.add_argument(
        "--out", type=FilePath, default=None, help="write the [compass] keys here (default: print them)"
    )

    umbmark = commands.add_parser("umbmark", help="UMBmark calibration on the simulated robot")
    umbmark.add_argument("--surface", type=_surfaces, default=["carpet"], help="floor (default: carpet)")
    umbmark.add_argument("--side", type=_positive_float, default=4.0, help="square side in m (default: 4)")
    umbmark.add_argument("--runs", type=_positive_int, default=5, help="runs per direction (default: 5)")
    umbmark.add_argument("--speed", type=_positive_float, default=0.2, help="leg speed in m/s (default: 0.2)")
    umbmark.add_argument("--seed", type=int, default=0, help="simulator seed (default: 0)")
    umbmark.add_argument(
        "--correction",
        choices=("exact", "first-order"),
        default="exact",
        help="exact: solve the squares with the measured legs; first-order: Borenstein's formulas "
        "(default: exact)",
    )
    umbmark.add_argument(
        "--out", type=FilePath, default=None, help="output folder (default: runs/<timestamp>)"
    )
    umbmark.add_argument("--json", type=FilePath, default=None, help="also write the result here")

    export = commands.add_parser("export", help="hand the calibration to other tools")
    export_commands = export.add_subparsers(dest="export_command", required=True, parser_class=_Parser)
    ros2 = export_commands.add_parser("ros2-control", help="a diff_drive_controller parameter YAML")
    source = ros2.add_mutually_exclusive_group(required=True)
    source.add_argument("--umbmark", type=FilePath, help="a result written by `rlsdrive umbmark --json`")
    source.add_argument("--record", type=FilePath, help="a run record: its final RLS estimate")
    ros2.add_argument("--controller", default="diff_drive_controller", help="controller name in the YAML")
    ros2.add_argument("--out", type=FilePath, default=None, help="write the YAML here (default: print it)")

    paths = commands.add_parser("paths", help="show paths")
    paths_commands = paths.add_subparsers(dest="paths_command", required=True, parser_class=_Parser)
    show = paths_commands.add_parser("show", help="waypoints, reference poses and command series of a path")
    show.add_argument("path", type=_path, help="built-in path name (thesis) or .csv/.toml file")

    sim = commands.add_parser("sim", help="the simulated floors")
    sim_commands = sim.add_subparsers(dest="sim_command", required=True, parser_class=_Parser)
    sim_commands.add_parser("surfaces", help="list the floor presets and their parameters")
    calibrate = sim_commands.add_parser("calibrate", help="re-fit the floors to the seed's open-loop errors")
    calibrate.add_argument("--surfaces", type=_surfaces, default=["carpet", "cement", "plywood"])
    calibrate.add_argument("--seeds", type=_positive_int, default=200, help="runs per trial (default: 200)")
    calibrate.add_argument("--jobs", type=_positive_int, default=None)
    calibrate.add_argument(
        "--write",
        action="store_true",
        help="store the result in the package's sim/calibration.json",
    )
    return parser


def _advance(bar: tqdm[Any]) -> None:
    bar.update(1)


def _cmd_compare(args: argparse.Namespace) -> int:
    from rlsdrive.experiments.compare import compare

    if args.bench is not None:
        return _cmd_bench_compare(args, fake=False)
    args.runs = args.runs or DEFAULT_RUNS
    out: FilePath = args.out or _default_out()
    total = len(args.surfaces) * len(args.methods) * args.runs
    if "umbmark" in args.methods:
        total += len(args.surfaces)  # one calibration per floor first
    with tqdm(total=total, desc="runs", unit="run", file=sys.stderr, disable=None) as bar:
        comparison = compare(
            args.surfaces,
            args.methods,
            args.runs,
            args.seed,
            args.path,
            config=_config(args),
            jobs=args.jobs,
            progress=lambda: _advance(bar),
            umbmark_correction=args.umbmark_correction,
        )
    return _report(comparison, args, out)


def _report(comparison: Any, args: argparse.Namespace, out: FilePath) -> int:
    from rlsdrive.experiments.export import write_comparison, write_json
    from rlsdrive.experiments.tables import (
        convergence_table,
        energy_table,
        error_table,
        failure_notes,
        umbmark_lines,
    )

    print(
        f"path {comparison.path.name}: {comparison.runs} runs per method and floor, seeds "
        f"{comparison.seed}..{comparison.seed + comparison.runs - 1}; mean [95 % CI]"
    )
    for line in umbmark_lines(comparison):
        print(line)
    for surface in comparison.surfaces:
        print(f"\n{surface}: mean errors (eq. 4.1)")
        print(error_table(comparison, surface))
        for note in failure_notes(comparison, surface):
            print(f"note: {note}")
        if "open-loop" in comparison.methods and len(comparison.methods) > 1:
            print(f"\n{surface}: convergence to the final pose against open loop, % (eq. 4.2)")
            print(convergence_table(comparison, surface))
        print(f"\n{surface}: energy, kinetic (mean m V^2 / 2) and spent by the motors")
        print(energy_table(comparison, surface))
    files = write_comparison(comparison, out, records=not args.no_records)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        write_json(comparison, args.json)
    print(
        f"\nwrote {out}/: report.md, results.json, results.csv, results.xlsx, figures/"
        + ("" if args.no_records else ", records/")
    )
    print(f"report: {files['report']}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from rlsdrive.experiments import plots
    from rlsdrive.experiments.metrics import evaluate
    from rlsdrive.experiments.runner import SegmentTooLongError
    from rlsdrive.experiments.simulate import simulate, true_params_along

    method, surface = args.method[0], args.surface[0]
    if len(args.method) > 1 or len(args.surface) > 1:
        raise UsageError("run takes one --method and one --surface")
    if args.bench is not None:
        return _cmd_bench_run(args, method, surface)
    try:
        record, robot = simulate(method, surface, args.seed, args.path, config=_config(args))
    except SegmentTooLongError as error:
        print(f"rlsdrive: the run was abandoned: {error}", file=sys.stderr)
        return 1
    metrics = evaluate(record)
    out: FilePath = args.out or _default_out()
    out.mkdir(parents=True, exist_ok=True)
    record.save(out / "record.jsonl")
    _, xs, ys, _ = robot.trajectory
    plots.trajectory_figure(record, (xs, ys)).savefig(out / "trajectory.png", dpi=110)
    plots.run_errors_figure(record).savefig(out / "errors.png", dpi=110)
    plots.estimates_figure(record, true_params_along(record)).savefig(out / "estimates.png", dpi=110)
    print(
        f"{method} on {surface}, seed {args.seed}: {len(record.segments)} segments, "
        f"{record.segments[-1].t_end:.1f} s simulated"
    )
    for kind, m in (("measured", metrics.measured), ("true", metrics.true)):
        if m is None:
            continue
        print(
            f"  {kind:8s} mean error {m.mean_position_error_m:.3f} m, {m.mean_orientation_error_deg:.2f} deg;"
            f" final {m.final_position_error_m:.3f} m, {m.final_orientation_error_deg:.2f} deg;"
            f" kinetic energy {m.kinetic_energy_j:.3f} J"
        )
    if record.estimates:
        p = record.estimates[-1][1]
        print(
            f"  final estimate alpha={p.alpha:.4f} beta={p.beta:.4f} gamma={p.gamma:.4f} psi={p.psi:.4f}"
            f" ({len(record.estimates)} updates)"
        )
    print(f"wrote {out}/: record.jsonl, trajectory.png, errors.png, estimates.png")
    return 0


def _cmd_umbmark(args: argparse.Namespace) -> int:
    import json

    from rlsdrive.experiments import plots
    from rlsdrive.experiments.umbmark import UmbmarkSettings, simulate_umbmark

    if len(args.surface) > 1:
        raise UsageError("umbmark takes one --surface")
    surface = args.surface[0]
    settings = UmbmarkSettings(
        side=args.side, runs=args.runs, linear_speed=args.speed, correction=args.correction
    )
    with tqdm(total=4 * args.runs, desc="squares", unit="square", file=sys.stderr, disable=None) as bar:
        before = simulate_umbmark(surface, args.seed, settings=settings, progress=lambda: _advance(bar))
        after = simulate_umbmark(
            surface, args.seed, params=before.result.params, settings=settings, progress=lambda: _advance(bar)
        )
    r = before.result
    print(
        f"UMBmark on {surface}, seed {args.seed}: {args.runs} + {args.runs} squares of {args.side:g} m "
        f"at {args.speed:g} m/s"
    )
    print(
        f"  alpha = {math.degrees(r.alpha):+.4f} deg, beta = {math.degrees(r.beta):+.4f} deg, "
        f"R = {r.radius:.2f} m"
    )
    print(f"  E_d = {r.e_d:.6f}, E_b = {r.e_b:.6f}, c_L = {r.c_l:.6f}, c_R = {r.c_r:.6f} ({args.correction})")
    if args.correction == "exact":
        f = before.first_order
        print(
            f"  measured legs {before.leg_length:.4f} m (scale {r.leg_scale:.5f}); "
            f"first-order formulas: E_d = {f.e_d:.6f}, E_b = {f.e_b:.6f}"
        )
    p = r.params
    print(
        f"  corrected model: alpha = {p.alpha:.6f}, beta = {p.beta:.6f}, "
        f"gamma = {p.gamma:.6f}, psi = {p.psi:.6f}"
    )
    ratio = r.e_max_syst / after.result.e_max_syst if after.result.e_max_syst > 0 else math.inf
    print(
        f"  E_max,syst before {r.e_max_syst:.4f} m, after correction {after.result.e_max_syst:.4f} m "
        f"({ratio:.1f}x smaller)"
    )
    out: FilePath = args.out or _default_out()
    out.mkdir(parents=True, exist_ok=True)
    data = {"surface": surface, "seed": args.seed, **before.to_dict(), "after": after.to_dict()}
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    (out / "umbmark.json").write_text(text, encoding="utf-8")
    plots.umbmark_figure(before, after).savefig(out / "umbmark.png", dpi=110)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text, encoding="utf-8")
    print(f"wrote {out}/: umbmark.json, umbmark.png")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    import json

    from rlsdrive.datatypes import X80PRO, KinematicParams
    from rlsdrive.experiments.record import RecordFormatError, RunRecord
    from rlsdrive.ros2 import diff_drive_yaml, ros2_multipliers

    try:
        if args.umbmark is not None:
            data = json.loads(args.umbmark.read_text(encoding="utf-8"))
            params = KinematicParams(**{k: float(v) for k, v in data["params"].items()})
            geometry, source = X80PRO, f"UMBmark result {args.umbmark}"
        else:
            record = RunRecord.load(args.record)
            if not record.estimates:
                raise UsageError(
                    f"{args.record}: the record has no RLS estimate (method {record.header.method})"
                )
            params = record.estimates[-1][1]
            geometry, source = record.header.geometry, f"final RLS estimate of {args.record}"
    except (OSError, KeyError, TypeError, ValueError, RecordFormatError) as error:
        raise UsageError(f"cannot read the calibration: {error}") from None
    try:
        multipliers = ros2_multipliers(params)
    except ValueError as error:
        raise UsageError(str(error)) from None
    text = diff_drive_yaml(multipliers, geometry, args.controller, source)
    if args.out:
        args.out.write_text(text, encoding="utf-8")
        print(f"wrote {args.out}", file=sys.stderr)
    else:
        print(text, end="")
    print(
        f"residual {multipliers.residual:.3g}: the three multipliers give (alpha, beta, gamma, psi) = "
        f"{tuple(round(v, 6) for v in multipliers.represented.as_tuple())} for "
        f"{tuple(round(v, 6) for v in params.as_tuple())}",
        file=sys.stderr,
    )
    return 0


def _cmd_paths_show(args: argparse.Namespace) -> int:
    path: Path = args.path
    poses = reference_poses(path)
    print(
        f"path {path.name}: {len(path.waypoints)} waypoints, {path.length:.3f} m, "
        f"start heading {math.degrees(path.start_heading):.1f} deg"
    )
    print(f"{'i':>3} {'x [m]':>8} {'y [m]':>8} {'theta_ref [deg]':>16}")
    for i, pose in enumerate(poses):
        print(f"{i:>3} {pose.x:>8.3f} {pose.y:>8.3f} {math.degrees(pose.theta):>16.1f}")
    config = ExperimentConfig()
    print(
        f"\ncommand series C_vit (V_ref = {config.linear_speed} m/s, "
        f"thetadot_ref = {config.angular_speed:.4f} rad/s)"
    )
    print(f"{'k':>3} {'kind':<12} {'to':>3} {'V [m/s]':>8} {'thetadot [rad/s]':>17} {'dt [s]':>8}")
    for k, c in enumerate(command_series(path, config.linear_speed, config.angular_speed)):
        print(
            f"{k:>3} {c.kind!s:<12} {c.target:>3} {c.velocity.linear:>8.3f} "
            f"{c.velocity.angular:>17.4f} {c.duration:>8.4f}"
        )
    return 0


def _cmd_sim_surfaces(_: argparse.Namespace) -> int:
    from dataclasses import fields

    from rlsdrive.sim.models import Surface

    uniform = {n: f for n, f in SURFACES.items() if isinstance(f, Surface)}
    names = list(uniform)
    params = [f.name for f in fields(Surface) if f.name not in ("name", "description")]
    width = max(len(p) for p in params)
    print(f"{'':{width}}  " + "  ".join(f"{n:>10}" for n in names))
    for p in params:
        print(f"{p:{width}}  " + "  ".join(f"{getattr(uniform[n], p):>10.4g}" for n in names))
    for n, floor in SURFACES.items():
        print(f"{n}: {floor.description}")
    return 0


def _cmd_sim_calibrate(args: argparse.Namespace) -> int:
    from importlib import resources

    from rlsdrive.experiments.floor_calibration import calibrate_floor, write_calibration

    results = []
    for name in args.surfaces:
        if name not in ("carpet", "cement", "plywood"):
            raise UsageError(f"surface {name!r} has no seed figures to calibrate against")
        results.append(calibrate_floor(name, args.seeds, args.jobs, log=lambda s: print(s, file=sys.stderr)))
    print(
        f"{'surface':<8} {'position [m] target':>20} {'achieved':>9} {'dev':>7} "
        f"{'orientation [deg] target':>25} {'achieved':>9} {'dev':>7}  parameters"
    )
    for r in results:
        knobs = ", ".join(f"{k}={v:.6g}" for k, v in r.parameters.items())
        print(
            f"{r.surface:<8} {r.target_position_m:>20.3f} {r.achieved_position_m:>9.4f} "
            f"{r.position_deviation:>+7.1%} {r.target_orientation_deg:>25.2f} "
            f"{r.achieved_orientation_deg:>9.3f} {r.orientation_deviation:>+7.1%}  {knobs}"
        )
    if args.write:
        target = FilePath(str(resources.files("rlsdrive.sim").joinpath("calibration.json")))
        write_calibration(results, target)
        print(f"wrote {target}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rlsdrive`` command."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command == "compare":
            return _cmd_compare(args)
        if args.command == "run":
            return _cmd_run(args)
        if args.command == "umbmark":
            return _cmd_umbmark(args)
        if args.command == "export":
            return _cmd_export(args)
        if args.command == "paths":
            return _cmd_paths_show(args)
        if args.command == "bench":
            return _cmd_bench(args)
        if args.command == "compass":
            return _cmd_compass_calibrate(args)
        if args.command == "paper":
            return _cmd_paper(args)
        if args.sim_command == "surfaces":
            return _cmd_sim_surfaces(args)
        return _cmd_sim_calibrate(args)
    except UsageError as error:
        print(f"rlsdrive: error: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader (head, less) went away: not an error of ours.
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("rlsdrive: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
