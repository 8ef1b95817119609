"""The commands of ``rlsdrive``: each takes the parsed arguments, wires the pieces and prints.

Nothing is computed here: the studies compute, `rlsdrive.report` formats and
writes. Bad input raises `UsageError` (one line, exit status 2).
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import AbstractContextManager, ExitStack, contextmanager, nullcontext
from importlib import resources
from pathlib import Path as FilePath

from tqdm import tqdm

from rlsdrive.analysis.localization import best_localizations
from rlsdrive.analysis.metrics import evaluate
from rlsdrive.analysis.summary import Comparison
from rlsdrive.analysis.thesis_results import THESIS_FLOORS
from rlsdrive.bench.check import check_bench
from rlsdrive.bench.compass import calibrate_compass, calibration_toml
from rlsdrive.bench.config import BenchConfig, BenchFileError, load_bench_config
from rlsdrive.bench.runs import BENCH_RUNS, BenchHaltedError, bench_compare, bench_run
from rlsdrive.bench.session import BenchSession, fake_bench, fake_config, open_bench
from rlsdrive.calibration import UmbmarkSettings
from rlsdrive.cli.edge import (
    UsageError,
    check_outputs,
    check_seed_range,
    locked_folder,
    output_file,
    output_folder,
    read_json,
    writable_folder,
)
from rlsdrive.cli.options import config_from
from rlsdrive.cli.types import DEFAULT_SENSORS
from rlsdrive.dashboard.app import Dashboard, Server, new_token
from rlsdrive.dashboard.targets import BenchTarget, SimulatorTarget, Target
from rlsdrive.datatypes import X80PRO, KinematicParams
from rlsdrive.fakes.bench import FakeBench
from rlsdrive.hw.serial_sensors import StaleSensorError
from rlsdrive.hw.x80 import LinkLostError
from rlsdrive.paths import thesis_path
from rlsdrive.ports import HaltedError
from rlsdrive.report import console
from rlsdrive.report.export import (
    COMPARISON_FILES,
    RUN_FILES,
    UMBMARK_FILES,
    RecordsAlongside,
    comparison_figures,
    paper_files,
    record_files,
    write_comparison,
    write_json,
    write_localization,
    write_mcap_file,
    write_mcap_folder,
    write_paper,
    write_run,
    write_umbmark,
)
from rlsdrive.report.files import cannot_write, is_full, write_text
from rlsdrive.report.mcap import McapRangeError
from rlsdrive.report.sweep import heatmap, write_table
from rlsdrive.ros2 import diff_drive_yaml, ros2_multipliers
from rlsdrive.run.executors import DaskExecutor, Executor, ExecutorKind
from rlsdrive.run.methods import Method, MethodError
from rlsdrive.run.record import RecordFormatError, RunRecord
from rlsdrive.run.runner import SegmentTooLongError, SensorError
from rlsdrive.run.simulate import RobotOptions
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.sensor_models import SENSOR_MODELS, SensorModel
from rlsdrive.sim.surface_presets import surfaces
from rlsdrive.studies.comparison import (
    DEFAULT_RUNS,
    compare_localizations,
    comparison_size,
    needs_calibration,
)
from rlsdrive.studies.floor_calibration import calibrate_floor, write_calibration
from rlsdrive.studies.paper import PaperSettings, reproduce
from rlsdrive.studies.single_run import simulated_run
from rlsdrive.studies.sweep import Sweep, SweepError, parse_grid
from rlsdrive.studies.umbmark import UMBMARK_SEED, check_transfer, simulate_umbmark

__all__ = [
    "cmd_bench",
    "cmd_bench_check",
    "cmd_compare",
    "cmd_compass_calibrate",
    "cmd_convert",
    "cmd_dashboard",
    "cmd_export",
    "cmd_paper",
    "cmd_paths_show",
    "cmd_run",
    "cmd_sim_calibrate",
    "cmd_sim_surfaces",
    "cmd_umbmark",
]

_HALTS = (HaltedError, LinkLostError, StaleSensorError, BenchHaltedError)

_FAILURE_WORDS: tuple[tuple[tuple[type[BaseException], ...], str], ...] = (
    (_HALTS, "the bench halted the robot"),
    ((SensorError,), "the pose sensor failed"),
    ((SegmentTooLongError,), "the run was abandoned"),
    ((OSError,), "cannot open the bench"),
)
"""How each way a robot, a bench or a run can fail is reported (exit status 1)."""

_FAILURES = tuple(kind for kinds, _ in _FAILURE_WORDS for kind in kinds)


def _failed(error: BaseException, where: str = "") -> int:
    words = next(w for kinds, w in _FAILURE_WORDS if isinstance(error, kinds))
    print(f"rlsdrive: {words}: {error}{where}", file=sys.stderr)
    return 1


def _config(args: argparse.Namespace, several: bool = False) -> ExperimentConfig:
    """Return the experiment's settings; with several localizations (compare), the first's."""
    if len(args.localization) > 1 and not several:
        where = f"{args.command} --bench" if getattr(args, "bench", None) is not None else args.command
        raise UsageError(f"--localization: {where} takes one, got {len(args.localization)}")
    try:
        return config_from(args)
    except ValueError as error:
        raise UsageError(str(error)) from None


def _method(args: argparse.Namespace) -> Method:
    """Return the run's method: --method, or composed from --controller, --estimator and --start."""
    parts = {name: getattr(args, name) for name in ("controller", "estimator", "start")}
    given = {name: value for name, value in parts.items() if value is not None}
    if args.method is not None and given:
        raise UsageError(f"--method or --{', --'.join(given)}: give the method one way")
    if args.method is not None:
        if len(args.method) > 1:
            raise UsageError("run takes one --method and one --surface")
        return args.method[0]  # type: ignore[no-any-return]
    try:
        return Method(**given) if given else Method.RLS
    except MethodError as error:
        raise UsageError(str(error)) from None


def _load_bench(file: FilePath) -> BenchConfig:
    try:
        return load_bench_config(file)
    except BenchFileError as error:
        raise UsageError(str(error)) from None


@contextmanager
def _bar(total: int, unit: str) -> Iterator[Callable[[], None]]:
    with tqdm(total=total, desc=f"{unit}s", unit=unit, file=sys.stderr, disable=None) as bar:

        def advance() -> None:
            bar.update(1)

        yield advance


def _print(lines: Sequence[str]) -> None:
    for line in lines:
        print(line)


def _existing(folder: FilePath, names: Iterable[str]) -> list[str]:
    """Those of `names` (files of `folder`) already there: the only ones that can be in the way."""
    try:
        there = set(os.listdir(folder))
    except OSError:
        return []
    return [name for name in names if name in there]


def _mcap_folder(args: argparse.Namespace, runs: int) -> FilePath | None:
    """Return the folder of `--mcap` (made now), its files not in the way."""
    if args.mcap is None:
        return None
    folder = writable_folder(args.mcap, "--mcap")
    names = record_files(args.surfaces, args.methods, args.seed, runs, ".mcap")
    check_outputs(folder, "--mcap", files=_existing(folder, names))
    return folder


def _comparison_folder(args: argparse.Namespace, runs: int, records: bool) -> FilePath:
    """Make a comparison's output folder now: none of the files or folders it will write in the way."""
    out = output_folder(
        args,
        files=COMPARISON_FILES if len(args.localization) > 1 else COMPARISON_FILES[:-1],
        folders=("figures", "records") if records else ("figures",),
    )
    check_outputs(out, "--out", files=comparison_figures(args.surfaces, args.methods))
    if records and (out / "records").is_dir():
        names = record_files(args.surfaces, args.methods, args.seed, runs)
        check_outputs(out / "records", "--out", files=_existing(out / "records", names))
    return out


def _report(
    comparison: Comparison, args: argparse.Namespace, out: FilePath, records: RecordsAlongside | None = None
) -> int:
    """Print `comparison` and write its outputs into `out`; its records are `records`' to write
    (waited for here), none without it."""
    _print(console.comparison_lines(comparison))
    files = write_comparison(comparison, out, records=False)
    if records is not None:
        records.wait()
    if args.json:  # its folder was checked and made before the runs (`output_file`)
        write_json(comparison, args.json)
    if args.mcap:  # made before the runs (`_mcap_folder`)
        print(f"wrote {len(write_mcap_folder(comparison, args.mcap))} MCAP files into {args.mcap}/")
    print(
        f"\nwrote {out}/: report.md, results.json, results.csv, results.xlsx, figures/"
        + (", records/" if records is not None else "")
    )
    print(f"report: {files['report']}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    if args.bench is not None:
        config = _config(args)
        if (
            args.umbmark_floor is not None
            or args.sensors != DEFAULT_SENSORS
            or PlantKind(args.plant) is not PlantKind.COMPILED
        ):
            raise UsageError(
                "--umbmark-floor, --sensors and --plant are for the simulator; a bench has its own"
            )
        if ExecutorKind(args.executor) is not ExecutorKind.LOCAL:
            raise UsageError("--executor is for the simulator; a bench drives one robot")
        return _bench_comparison(args, config, _load_bench(args.bench))
    config = _config(args, several=True)
    sensors = SENSOR_MODELS[args.sensors]
    runs = args.runs or DEFAULT_RUNS
    check_seed_range(args.seed, runs)
    if needs_calibration(args.methods):
        check_seed_range(args.seed, 1, UMBMARK_SEED, "UMBmark calibration")
    output_file(args.json, "--json")
    _mcap_folder(args, runs)
    out = _comparison_folder(args, runs, records=not args.no_records)
    with locked_folder(out):
        return _simulated_comparison(args, config, sensors, runs, out)


def _simulated_comparison(
    args: argparse.Namespace, config: ExperimentConfig, sensors: SensorModel, runs: int, out: FilePath
) -> int:
    size = comparison_size(args.surfaces, args.methods, runs, args.umbmark_floor) * len(args.localization)
    # the records written in a process of their own from the moment the runs are in
    with nullcontext() if args.no_records else RecordsAlongside(out / "records") as writer:
        with _executor(args) as executor, _bar(size, "run") as progress:
            comparisons = compare_localizations(
                args.localization,
                config,
                collected=writer,
                surfaces=args.surfaces,
                methods=args.methods,
                runs=runs,
                seed=args.seed,
                path=args.path,
                jobs=args.jobs,
                progress=progress,
                umbmark_correction=args.umbmark_correction,
                umbmark_floor=args.umbmark_floor,
                sensors=sensors,
                executor=executor,
                plant=PlantKind(args.plant),
            )
        comparison = comparisons[args.localization[0]]
        status = _report(comparison, args, out, writer)
        if len(comparisons) > 1:
            lines = console.localization_lines(best_localizations(comparisons), comparison.surfaces, sensors)
            _print(lines)
            print(f"wrote {write_localization(lines, out)} (the other files: {args.localization[0]} only)")
    return status


@contextmanager
def _executor(args: argparse.Namespace) -> Iterator[Executor | None]:
    """Return the runs' executor of `--executor` / `--scheduler`: None for local processes, or a Dask cluster
    reached (or started) now, before any run."""
    if ExecutorKind(args.executor) is ExecutorKind.LOCAL:
        if args.scheduler is not None:
            raise UsageError("--scheduler is for --executor dask")
        yield None
        return
    try:
        import distributed  # noqa: F401  (only to say what is missing)
    except ImportError:
        raise UsageError("--executor dask needs Dask: pip install 'rlsdrive[dask]'") from None
    where = f"--scheduler {args.scheduler}" if args.scheduler else "--executor dask (a local cluster)"
    try:
        executor = DaskExecutor(args.scheduler, args.jobs, timeout=args.dask_timeout)
    except ValueError as error:
        raise UsageError(f"{where}: {error}") from None
    try:
        executor.__enter__()
    except (OSError, TimeoutError, ValueError) as error:
        executor.__exit__(None, None, None)
        raise UsageError(f"{where}: {error}") from None
    try:
        yield executor
    finally:
        executor.__exit__(None, None, None)


def cmd_sweep(args: argparse.Namespace) -> int:
    path, sensors = args.path or thesis_path(), SENSOR_MODELS[args.sensors]
    try:
        grid = parse_grid(args.grid)
        sweep = Sweep(grid, args.out, args.runs, args.seed, path, sensors=sensors)  # every cell checked first
        for pair in args.heatmap:
            sweep.check_heatmap(pair)
    except SweepError as error:
        raise UsageError(str(error)) from None
    check_seed_range(args.seed, args.runs)
    out = writable_folder(args.out, "--out")
    heatmaps = [out / f"heatmap-{args.metric}-{pair[0]}-{pair[1]}.png" for pair in args.heatmap]
    check_outputs(
        out,
        "--out",
        files=["sweep.json", "sweep.csv", "sweep.parquet", *(file.name for file in heatmaps)],
        folders=["cells"],
    )
    with locked_folder(out):
        try:
            pending = sweep.prepare()
        except SweepError as error:
            raise UsageError(str(error)) from None
        except OSError as error:
            if not is_full(error):
                raise
            raise cannot_write(out / "sweep.json", error) from None
        return _sweep(args, sweep, pending, heatmaps)


def _sweep(args: argparse.Namespace, sweep: Sweep, pending: list[int], heatmaps: list[FilePath]) -> int:
    done = len(sweep.cells) - len(pending)
    print(
        f"sweep: {len(sweep.cells)} cells x {sweep.runs} runs"
        + (f"; {done} cells already written, resuming" if done else "")
    )
    with _executor(args) as executor, _bar(len(pending) * sweep.runs, "run") as progress:
        for index in pending:
            try:
                sweep.run_cell(index, args.jobs, progress, executor)
            except OSError as error:
                if not is_full(error):
                    raise
                note = "the cells written before are kept: the same command resumes"
                raise cannot_write(sweep.cell_file(index), error, note) from None
    _print(console.sweep_lines(sweep))
    files = write_table(sweep)
    for pair, file in zip(args.heatmap, heatmaps, strict=True):
        files.append(heatmap(sweep, args.metric, pair, file))
    print(f"wrote {sweep.out}/: " + ", ".join(f.name for f in files))
    return 0


def _bench_comparison(
    args: argparse.Namespace, experiment: ExperimentConfig, config: BenchConfig | None
) -> int:
    """Return the comparison through the drivers: on the bench of `config`, or on the fakes when None."""

    def open_session(surface: str) -> AbstractContextManager[BenchSession]:
        if config is None:
            return fake_bench(surface, args.seed)
        if len(args.surfaces) > 1:
            input(f"Put the robot on the {surface} floor, at the start pose, then press Enter: ")
        return open_bench(config)

    runs = args.runs or BENCH_RUNS
    output_file(args.json, "--json")
    _mcap_folder(args, runs)
    out = _comparison_folder(args, runs, records=not args.no_records)
    with locked_folder(out):
        return _bench_runs(args, experiment, config, open_session, runs, out)


def _bench_runs(
    args: argparse.Namespace,
    experiment: ExperimentConfig,
    config: BenchConfig | None,
    open_session: Callable[[str], AbstractContextManager[BenchSession]],
    runs: int,
    out: FilePath,
) -> int:
    total = comparison_size(args.surfaces, args.methods, runs)
    where = "the fake bench (loopback, simulated robot, real time)" if config is None else config.source
    print(
        f"driving {total} runs on {where}; every run goes through the X80Pro, Marvelmind and compass drivers"
    )
    with _bar(total, "run") as progress:
        try:
            comparison = bench_compare(
                open_session,
                args.surfaces,
                args.methods,
                runs,
                args.path or thesis_path(),
                config=experiment,
                umbmark=UmbmarkSettings(side=args.umbmark_side, runs=args.umbmark_runs),
                journal_dir=None if args.no_records else out / "records",
                progress=progress,
            )
        except BenchHaltedError as error:
            print(
                f"rlsdrive: the bench halted the robot: {error} ({len(error.records)} runs done)",
                file=sys.stderr,
            )
            return 1
    return _report(comparison, args, out)  # the journals are the records


def cmd_run(args: argparse.Namespace) -> int:
    if len(args.surface) > 1:
        raise UsageError("run takes one --method and one --surface")
    method, surface, experiment = _method(args), args.surface[0], _config(args)
    if args.bench is not None and method.calibrated:
        raise UsageError(f"the {method} method needs a calibration: use compare --bench with it")
    if args.bench is not None and (
        args.sensors != DEFAULT_SENSORS or PlantKind(args.plant) is not PlantKind.COMPILED
    ):
        raise UsageError("--sensors and --plant are for the simulator; a bench has its own")
    bench = None if args.bench is None else _load_bench(args.bench)
    mcap = output_file(args.mcap, "--mcap")
    out = output_folder(args, files=RUN_FILES)
    if mcap is not None and mcap.resolve() in {(out / name).resolve() for name in RUN_FILES}:
        raise UsageError(f"--mcap {mcap}: is one of the run's own files in --out {out}")
    with locked_folder(out):
        return _run(args, method, surface, experiment, bench, out, mcap)


def _run(
    args: argparse.Namespace,
    method: Method,
    surface: str,
    experiment: ExperimentConfig,
    bench: BenchConfig | None,
    out: FilePath,
    mcap: FilePath | None,
) -> int:
    journal = out / "record.jsonl"  # written line by line: a killed run leaves what it drove
    try:
        if bench is None:
            sensors = SENSOR_MODELS[args.sensors]
            record, robot = simulated_run(
                method,
                surface,
                args.seed,
                args.path,
                experiment,
                sensors,
                journal=journal,
                robot_options=RobotOptions(plant=PlantKind(args.plant)),
            )
            trajectory: tuple[Sequence[float], Sequence[float]] | None = robot.trajectory[1:3]
            where = f"{surface}, seed {args.seed}"
        else:
            with open_bench(bench) as session:
                path = args.path or thesis_path()
                record = bench_run(session, method, path, config=experiment, surface=surface, journal=journal)
            trajectory, where = None, f"the bench ({bench.source})"
    except _FAILURES as error:
        if isinstance(error, OSError) and is_full(error):  # the journal's write, not a device
            raise cannot_write(journal, error, "the record keeps the lines written before") from None
        return _failed(error, f"; record: {journal}")
    _print(console.run_lines(record, evaluate(record), where, simulated=trajectory is not None))
    names = write_run(record, out, trajectory, save_record=False)
    print(f"wrote {out}/: {', '.join(['record.jsonl', *names])}")
    if mcap:
        write_mcap_file(record, mcap)
        print(f"wrote {mcap}")
    return 0


def cmd_convert(args: argparse.Namespace) -> int:
    target = output_file(args.mcap, "--mcap")
    assert target is not None  # a required option
    if target.exists() and args.record.exists() and os.path.samefile(args.record, target):  # links too
        raise UsageError(f"--mcap {target}: is the record {args.record} itself: name another file")
    try:
        record = RunRecord.load(args.record)
    except (OSError, RecordFormatError) as error:
        raise UsageError(f"cannot read the record: {error}") from None
    try:
        write_mcap_file(record, target)
    except McapRangeError as error:
        raise UsageError(f"cannot convert the record {args.record}: {error}") from None
    print(f"wrote {target}: {len(record.waypoints)} waypoints, {len(record.segments)} segments")
    return 0


def _dashboard_target(
    args: argparse.Namespace, experiment: ExperimentConfig, bench: BenchConfig | None, stack: ExitStack
) -> Target:
    """Return what the dashboard drives: the simulator, the fake bench, or a file's bench (opened now)."""
    if bench is not None:
        # The operator puts the robot at the start before pressing Start: the page is the confirmation.
        session = stack.enter_context(open_bench(bench, reset=lambda label, index: None, signals=False))
        return BenchTarget(session, args.surface, experiment, f"the bench ({bench.source})")
    if args.fake_bench:
        session = stack.enter_context(fake_bench(args.surface, 0, signals=False))
        return BenchTarget(session, args.surface, experiment, "the fake bench (loopback drivers, real time)")
    return SimulatorTarget(args.speed, experiment, SENSOR_MODELS[args.sensors])


def cmd_dashboard(args: argparse.Namespace) -> int:
    experiment = _config(args)
    on_bench = args.bench is not None or args.fake_bench
    if on_bench and (args.speed != 1.0 or args.sensors != DEFAULT_SENSORS):
        raise UsageError("--speed and --sensors are for the simulator; a bench has its own, in real time")
    bench = None if args.bench is None else _load_bench(args.bench)
    out = output_folder(args)
    with ExitStack() as stack:
        stack.enter_context(locked_folder(out))  # another dashboard's runs would be mixed with these
        try:
            target = _dashboard_target(args, experiment, bench, stack)
        except _FAILURES as error:
            return _failed(error)
        dashboard = Dashboard(target, out, new_token())
        try:
            server = stack.enter_context(Server(dashboard, args.host, args.port))
        except OSError as error:
            where = f"{args.host}:{args.port}"
            print(f"rlsdrive: cannot serve the dashboard on {where}: {error}", file=sys.stderr)
            return 1
        print(f"rlsdrive dashboard driving {target.description}; runs are written to {out}/")
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            print(f"warning: listening on {args.host}: whoever reaches it with the token can drive the robot")
        print(f"open {server.url}", flush=True)
        print("Ctrl-C ends the dashboard (a running robot is halted first)", flush=True)
        threading.Event().wait()
    return 0


def cmd_umbmark(args: argparse.Namespace) -> int:
    if len(args.surface) > 1:
        raise UsageError("umbmark takes one --surface")
    surface = args.surface[0]
    settings = UmbmarkSettings(
        side=args.side, runs=args.runs, linear_speed=args.speed, correction=args.correction
    )
    copy, out = output_file(args.json, "--json"), output_folder(args, files=UMBMARK_FILES)
    with locked_folder(out):
        return _umbmark(args, surface, settings, out, copy)


def _umbmark(
    args: argparse.Namespace, surface: str, settings: UmbmarkSettings, out: FilePath, copy: FilePath | None
) -> int:
    with _bar(4 * args.runs, "square") as progress:
        before = simulate_umbmark(surface, args.seed, settings=settings, progress=progress)
        after = simulate_umbmark(
            surface, args.seed, params=before.result.params, settings=settings, progress=progress
        )
    _print(console.umbmark_result_lines(before, after, f"{surface}, seed {args.seed}"))
    if args.check_transfer:
        legs = ExperimentConfig().navigator
        check = check_transfer(surface, args.seed, legs.linear_speed, legs.angular_speed, settings)
        _print(console.transfer_lines(check))
    write_umbmark(before, after, surface, out, copy)
    print(f"wrote {out}/: umbmark.json, umbmark.png")
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    check_seed_range(args.seed, args.runs)
    out = output_folder(args, files=paper_files(args.floors))
    with locked_folder(out):
        return _paper(args, out)


def _paper(args: argparse.Namespace, out: FilePath) -> int:
    results = {
        floor: reproduce(PaperSettings(alpha=args.alpha, floor=floor), args.runs, args.seed)
        for floor in args.floors
    }
    _print(console.paper_lines(results, args.runs, args.seed, args.alpha))
    write_paper(results, args.runs, args.seed, args.alpha, out)
    print(f"wrote {out}/: paper.json, paper-path-<floor>.png, paper-errors-<floor>.png")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    if not args.fake:
        raise UsageError("bench runs on the fakes with --fake; on the real bench use compare --bench FILE")
    return _bench_comparison(args, _config(args), None)


def cmd_bench_check(args: argparse.Namespace) -> int:
    with ExitStack() as stack:
        config = (
            fake_config(stack.enter_context(FakeBench("cement", 0)))
            if args.check_fake
            else _load_bench(args.config)
        )
        reports = check_bench(config, args.duration)
    for report in reports:
        print(f"{'ok     ' if report.ok else 'MISSING'} {report.name}: {report.summary}")
    missing = [r.name for r in reports if not r.ok]
    if missing:
        print(f"rlsdrive: bench check failed: {', '.join(missing)}", file=sys.stderr)
        return 1
    return 0


def cmd_compass_calibrate(args: argparse.Namespace) -> int:
    target = output_file(args.out, "--out")
    session_cm = (
        fake_bench("cement", 0, compass_lines="M") if args.fake else open_bench(_load_bench(args.bench))
    )
    try:
        with session_cm as session:
            print("turning on the spot, 1.25 turns at 30 deg/s ...", file=sys.stderr)
            calibration, samples = calibrate_compass(session)
    except ValueError as error:
        print(f"rlsdrive: compass calibration failed: {error}", file=sys.stderr)
        return 1
    except _FAILURES as error:
        return _failed(error)
    text = calibration_toml(calibration)
    print(f"# {samples} raw samples; put these keys in the bench file's [compass] table")
    if target:
        write_text(target, text)
        print(f"wrote {target}")
    else:
        print(text, end="")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    if args.with_scale and args.umbmark is None:
        raise UsageError("--with-scale goes with --umbmark (a record's estimate has no legs to scale)")
    target = output_file(args.out, "--out")
    try:
        if args.umbmark is not None:
            data = read_json(args.umbmark, "--umbmark")
            if not isinstance(data, dict) or "params" not in data:
                raise UsageError(f"--umbmark {args.umbmark}: no 'params' table: not a UMBmark result")
            key = "scaled_params" if args.with_scale else "params"
            if key not in data:
                raise UsageError(
                    f"--umbmark {args.umbmark}: no {key!r} table (written before --with-scale existed?)"
                )
            params = KinematicParams.from_dict(data[key])
            scale = " with the legs' measured scale" if args.with_scale else ""
            geometry, source = X80PRO, f"UMBmark result {args.umbmark}{scale}"
        else:
            record = RunRecord.load(args.record)
            if not record.estimates:
                raise UsageError(
                    f"{args.record}: the record has no RLS estimate (method {record.header.method})"
                )
            params = record.estimates[-1][1]
            geometry, source = record.header.geometry, f"final RLS estimate of {args.record}"
        multipliers = ros2_multipliers(params)
    except (OSError, KeyError, TypeError, ValueError, RecordFormatError) as error:
        raise UsageError(f"cannot read the calibration: {error}") from None
    text = diff_drive_yaml(multipliers, geometry, args.controller, source)
    if target:
        write_text(target, text)
        print(f"wrote {target}", file=sys.stderr)
    else:
        print(text, end="")
    print(console.ros2_residual_line(multipliers, params.as_tuple()), file=sys.stderr)
    return 0


def cmd_paths_show(args: argparse.Namespace) -> int:
    _print(console.path_lines(args.path, ExperimentConfig()))
    return 0


def cmd_sim_surfaces(_: argparse.Namespace) -> int:
    _print(console.surfaces_lines(surfaces()))
    return 0


def cmd_sim_calibrate(args: argparse.Namespace) -> int:
    unknown = [name for name in args.surfaces if name not in THESIS_FLOORS]
    if unknown:
        raise UsageError(f"surface {unknown[0]!r} has no thesis figures to calibrate against")
    target = output_file(args.out, "--out")
    if args.into_package:
        target = FilePath(str(resources.files("rlsdrive.sim").joinpath("calibration.json")))
    results = [
        calibrate_floor(name, args.seeds, args.jobs, log=lambda s: print(s, file=sys.stderr))
        for name in args.surfaces
    ]
    _print(console.floor_calibration_lines(results))
    if target is not None:
        write_calibration(results, target)
        print(f"wrote {target}")
    return 0
