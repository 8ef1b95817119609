import json
import math
import os
import time
from pathlib import Path

import pytest
from openpyxl import load_workbook

from rlsdrive.analysis.metrics import TRACKING_METRICS
from rlsdrive.analysis.summary import METRICS
from rlsdrive.report.export import write_comparison
from rlsdrive.report.tables import convergence_table, error_table, failure_notes
from rlsdrive.run.methods import PRESETS, Method
from rlsdrive.studies.comparison import compare


@pytest.fixture(scope="module")
def comparison():  # type: ignore[no-untyped-def]
    return compare(["carpet", "plywood"], ["open-loop", "rls"], runs=3, seed=5, jobs=1)


def test_results_json_contract(comparison, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    data = comparison.to_json_dict()
    assert {k: data[k] for k in ("schema", "path", "runs", "seed")} == {
        "schema": 1,
        "path": "thesis",
        "runs": 3,
        "seed": 5,
    }
    assert [(r["surface"], r["method"]) for r in data["rows"]] == [
        ("carpet", "open-loop"),
        ("carpet", "rls"),
        ("plywood", "open-loop"),
        ("plywood", "rls"),
    ]
    for row in data["rows"]:
        assert row["runs"] == 3
        for kind in ("measured", "true"):
            assert list(row[kind]) == list(METRICS)
            for name, value in row[kind].items():
                if (
                    row["method"] == "open-loop" and name.startswith("convergence")
                ) or name in TRACKING_METRICS:
                    assert value is None  # no reference for open loop; no control ticks in turn-and-go
                else:
                    assert set(value) == {"mean", "ci95"}
                    lo, hi = value["ci95"]
                    assert lo <= value["mean"] <= hi
    json.dumps(data, allow_nan=False)


def test_convergence_is_computed_from_mean_final_errors(comparison) -> None:  # type: ignore[no-untyped-def]
    ol = comparison.result("carpet", "open-loop").per_run("measured")
    rls = comparison.result("carpet", "rls").per_run("measured")
    ef_ol = sum(m.final_position_error_m for m in ol) / 3
    ef_rls = sum(m.final_position_error_m for m in rls) / 3
    got = comparison.result("carpet", "rls").measured["convergence_position_pct"]
    assert got.mean == pytest.approx((ef_ol - ef_rls) / ef_ol * 100)


def test_results_do_not_depend_on_the_number_of_workers(comparison) -> None:  # type: ignore[no-untyped-def]
    parallel = compare(["carpet", "plywood"], ["open-loop", "rls"], runs=3, seed=5, jobs=2)
    assert parallel.to_json_dict() == comparison.to_json_dict()


def test_a_table_longer_than_a_sheet_goes_on_in_the_next(  # type: ignore[no-untyped-def]
    comparison, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Excel's sheet holds 1,048,576 rows: the waypoints of a large campaign go on in ``waypoints 2``
    and on, each with the header, every row once and in order (here with sheets of 50 rows)."""
    from rlsdrive.report.export import workbook

    whole = tmp_path / "whole.xlsx"
    workbook.write_xlsx(comparison, whole)
    monkeypatch.setattr(workbook, "EXCEL_ROWS", 50)
    split = tmp_path / "split.xlsx"
    workbook.write_xlsx(comparison, split)
    expected = list(load_workbook(whole)["waypoints"].iter_rows(values_only=True))
    book = load_workbook(split)
    assert book.sheetnames == ["summary", "runs", "waypoints", "waypoints 2", "waypoints 3", "waypoints 4"]
    got: list[tuple[object, ...]] = []
    for name in book.sheetnames[2:]:
        rows = list(book[name].iter_rows(values_only=True))
        assert len(rows) <= 50 and rows[0] == expected[0]
        got += rows[1:]
    assert got == expected[1:]


def test_written_files(comparison, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    files = write_comparison(comparison, tmp_path)
    assert json.loads(files["json"].read_text()) == comparison.to_json_dict()
    book = load_workbook(files["xlsx"])
    assert book.sheetnames == ["summary", "runs", "waypoints"]
    assert book["runs"].max_row == 1 + 4 * 3
    assert book["waypoints"].max_row == 1 + 4 * 3 * 14
    assert files["csv"].read_text().count("\n") == 1 + 4 * 2
    report = files["report"].read_text()
    for surface in ("carpet", "plywood"):
        for kind in ("positions", "orientations", "position_errors", "orientation_errors"):
            figure = tmp_path / "figures" / f"{surface}_{kind}.png"
            assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
            assert f"figures/{surface}_{kind}.png" in report
    assert len(list((tmp_path / "records").glob("*.jsonl"))) == 12


def test_the_workbook_holds_every_value_exactly(  # type: ignore[no-untyped-def]
    comparison, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Read back by openpyxl (an independent reader): each run's waypoints as its record has them, to
    the last bit; a missing value (open loop's convergence, a record without truth) or one that is
    not a finite number is an empty cell."""
    from rlsdrive.report.export import workbook

    file = tmp_path / "results.xlsx"
    workbook.write_xlsx(comparison, file)
    book = load_workbook(file, read_only=True)
    rows = list(book["waypoints"].iter_rows(values_only=True))
    columns = rows[0]
    expected = [
        (surface, str(method), record.header.seed, w.index, w.measured.x, w.measured.y, w.true.x, w.true.y)
        for surface in comparison.surfaces
        for method in comparison.methods
        for record in comparison.result(surface, method).records
        for w in record.waypoints[1:]
        if w.true is not None
    ]
    names = ("surface", "method", "seed", "waypoint", "x_measured_m", "y_measured_m", "x_true_m", "y_true_m")
    picked = [tuple(row[columns.index(n)] for n in names) for row in rows[1:]]
    assert picked == expected and len(expected) == 4 * 3 * 14
    summary = list(book["summary"].iter_rows(values_only=True))
    at = summary[0].index("convergence_position_pct")
    open_loop = [row for row in summary[1:] if row[1] == "open-loop"]
    assert comparison.result("carpet", "open-loop").measured["convergence_position_pct"] is None
    assert open_loop and all(row[at] is None for row in open_loop)

    header, rows_ = workbook.summary_rows(comparison)
    odd = [*rows_[0][:4], math.nan, math.inf, -math.inf, None, 1.5]
    monkeypatch.setattr(workbook, "summary_rows", lambda _: (header[: len(odd)], [odd]))
    workbook.write_xlsx(comparison, file)
    written = list(load_workbook(file, read_only=True)["summary"].iter_rows(values_only=True))
    assert written == [tuple(header[: len(odd)]), (*odd[:4], None, None, None, None, 1.5)]


def test_records_that_fail_in_their_process_fail_the_outputs(  # type: ignore[no-untyped-def]
    comparison, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rlsdrive.report.export import comparison as outputs

    def broken(*_: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(outputs, "write_records", broken)
    with pytest.raises(RuntimeError, match=r"writing the records failed in its own process \(exit code 1"):
        write_comparison(comparison, tmp_path)
    assert not list((tmp_path / "records").iterdir())


def test_records_written_from_the_runs_alone(  # type: ignore[no-untyped-def]
    comparison, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`RecordsAlongside` (compare's `collected`) writes the same files as `write_comparison`, in its
    own process; once only; its failure is the call's; leaving by an exception ends its process."""
    from rlsdrive.report.export import RecordsAlongside, records

    outcomes = [r for result in comparison.results.values() for r in result.records]
    write_comparison(comparison, tmp_path / "whole")
    with RecordsAlongside(tmp_path / "early") as writer:
        writer(outcomes)
        with pytest.raises(RuntimeError, match="given them already"):
            writer(outcomes)
    whole = sorted((tmp_path / "whole" / "records").iterdir())
    early = sorted((tmp_path / "early").iterdir())
    assert [f.name for f in early] == [f.name for f in whole] and len(early) == 12
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(early, whole, strict=True))

    def broken(*_: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(records, "_write_outcomes", broken)
    writer = RecordsAlongside(tmp_path / "failed")
    writer(outcomes)
    with pytest.raises(RuntimeError, match=r"writing the records failed in its own process"):
        writer.__exit__(None)

    pid_file = tmp_path / "child"

    def stuck(*_: object) -> None:
        _write_pid(pid_file)
        time.sleep(60)

    monkeypatch.setattr(records, "_write_outcomes", stuck)
    writer = RecordsAlongside(tmp_path / "stopped")
    writer(outcomes)
    child = _pid_in(pid_file)
    writer.__exit__(KeyboardInterrupt)  # left by an exception
    with pytest.raises(ProcessLookupError):  # the stuck child was ended and reaped
        os.kill(child, 0)


def _write_pid(file: Path) -> None:
    """This process's id in `file`, whole or not at all (a reader never sees it half-written)."""
    (file.parent / "pid.part").write_text(f"{os.getpid()}\n")
    os.replace(file.parent / "pid.part", file)


def _pid_in(file: Path, timeout: float = 30.0) -> int:
    """The process id a child writes into `file` (`_write_pid`), once it has."""
    deadline = time.monotonic() + timeout
    while not file.exists():
        assert time.monotonic() < deadline, f"no process id in {file}"
        time.sleep(0.01)
    return int(file.read_text())


def test_a_workbook_that_fails_in_its_process_fails_the_outputs(  # type: ignore[no-untyped-def]
    comparison, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The workbook is written in a process of its own: its failure is the call's, and a failure of
    the rest ends that process too."""
    from rlsdrive.report.export import comparison as outputs

    def broken(*_: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(outputs, "write_xlsx", broken)
    with pytest.raises(RuntimeError, match=r"writing results\.xlsx failed in its own process \(exit code 1"):
        write_comparison(comparison, tmp_path / "a", records=False)
    monkeypatch.undo()

    pid_file = tmp_path / "child"

    def stuck(*_: object) -> None:
        _write_pid(pid_file)
        time.sleep(60)

    def broken_once_the_child_runs(*_: object) -> None:
        _pid_in(pid_file)
        raise OSError("disk full")

    monkeypatch.setattr(outputs, "write_xlsx", stuck)
    monkeypatch.setattr(outputs, "write_json", broken_once_the_child_runs)
    with pytest.raises(OSError, match="disk full"):
        write_comparison(comparison, tmp_path / "b", records=False)
    with pytest.raises(ProcessLookupError):  # the stuck child was ended and reaped
        os.kill(_pid_in(pid_file), 0)


def test_tables_show_the_seeds_figures(comparison) -> None:  # type: ignore[no-untyped-def]
    table = error_table(comparison, "carpet")
    assert "0.119" in table and "2.43" in table and "0.016" in table and "0.47" in table
    assert "84.92" in convergence_table(comparison, "carpet")
    assert "| rls |" in convergence_table(comparison, "carpet", markdown=True)
    # The thesis's column is headed "thesis" ("seed" is the random seed).
    assert error_table(comparison, "carpet", markdown=True).splitlines()[0] == (
        "| method | position [m] measured | true | thesis | orientation [deg] measured | true | thesis |"
    )


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="runs"):
        compare(["carpet"], ["rls"], runs=0)
    with pytest.raises(ValueError, match="unknown surface"):
        compare(["mud"], ["rls"], runs=1)


def test_diverged_runs_are_counted_apart_not_crashed_on() -> None:
    # Updating after every segment, as the thesis did, makes the plain RLS diverge in many runs.
    from rlsdrive.settings import ExperimentConfig

    thesis_like = ExperimentConfig.of(min_update_duration=0.0, guard_kinematics=False)
    comparison = compare(["carpet"], ["open-loop", "rls"], runs=6, seed=0, config=thesis_like, jobs=1)
    rls = comparison.result("carpet", "rls")
    assert len(rls.failures) + len(rls.records) == 6
    assert rls.failures, "expected at least one diverged run"
    assert all("SegmentTooLongError" in f.reason for f in rls.failures)
    row = comparison.to_json_dict()["rows"][1]
    assert row["runs"] == len(rls.records) and row["failed"] == len(rls.failures)
    notes = failure_notes(comparison, "carpet")
    assert len(notes) == 1 and notes[0].startswith(f"rls: {len(rls.failures)} of 6 runs abandoned")


def test_umbmark_calibrates_each_floor_then_navigates_open_loop() -> None:
    comparison = compare(["cement"], ["open-loop", "umbmark"], runs=4, seed=9, jobs=1)
    calibration = comparison.umbmark["cement"]
    umbmark = comparison.result("cement", "umbmark")
    assert all(r.header.method == Method.UMBMARK for r in umbmark.records)
    assert all(r.header.initial_params == calibration.result.params for r in umbmark.records)
    open_loop = comparison.result("cement", "open-loop").true
    assert umbmark.true["mean_position_error_m"].mean < open_loop["mean_position_error_m"].mean
    data = comparison.to_json_dict()
    assert data["umbmark"]["cement"]["seed"] == 2_000_009
    assert data["umbmark"]["cement"]["e_b"] == pytest.approx(calibration.result.e_b)
    assert "72.84" in convergence_table(comparison, "cement") or "69.28" in convergence_table(
        comparison, "cement"
    )


def test_every_method_runs_the_warehouse_on_the_mixed_floor() -> None:
    from rlsdrive.paths import warehouse_path

    methods = list(PRESETS)
    comparison = compare(["mixed"], methods, runs=1, seed=3, path=warehouse_path(loops=1))
    for method in methods:
        result = comparison.result("mixed", method)
        assert len(result.records) == 1 and not result.failures
        assert len(result.records[0].waypoints) == 31
    feedback = comparison.result("mixed", "feedback").true["mean_position_error_m"]
    open_loop = comparison.result("mixed", "open-loop").true["mean_position_error_m"]
    assert feedback.mean < open_loop.mean


def test_both_adaptive_variants_side_by_side(tmp_path: Path) -> None:
    both = compare(["cement"], ["open-loop", "rls", "rls-increments"], runs=3, seed=0, jobs=1)
    increments = both.result("cement", "rls-increments")
    assert len(increments.records) == 3 and not increments.failures
    # It adapts, on the same segments as the thesis's rls (the same duration gate).
    gated = [
        [s.estimate is None for s in both.result("cement", m).records[0].segments]
        for m in ("rls", "rls-increments")
    ]
    assert any(gated[1]) and not all(gated[1])
    open_loop = both.result("cement", "open-loop").measured["mean_position_error_m"]
    assert open_loop is not None and increments.measured["mean_position_error_m"].mean < open_loop.mean / 3  # type: ignore[union-attr]
    report = write_comparison(both, tmp_path, records=False)["report"].read_text()
    assert "## Speed-based and increment-based RLS" in report
    # The discussion is computed: the gap between the two final estimates, run by run, as the report says.
    gaps = [
        max(
            abs(a - b)
            for a, b in zip(r.estimates[-1][1].as_tuple(), i.estimates[-1][1].as_tuple(), strict=True)
        )
        for r, i in zip(both.result("cement", "rls").records, increments.records, strict=True)
    ]
    assert f"| cement | {sorted(gaps)[1]:.1e} [{max(gaps):.1e}] over 3 paired runs |" in report
    assert "Duration gate of these runs: 0.25 s." in report
    assert "Energy: kinetic" in report and "motor [J]" in report
    row = next(r for r in both.to_json_dict()["rows"] if r["method"] == "rls-increments")
    assert row["measured"]["motor_energy_j"]["mean"] > 0.0


def test_a_run_whose_sensor_fails_is_counted_apart_not_crashed_on() -> None:
    from rlsdrive.sim.sensor_models import SENSOR_MODELS

    # Blind over waypoints 5..9, the positions come back 2 m away: a sensor fault for the runner.
    c = compare(
        ["cement"], ["open-loop", "feedback"], runs=2, seed=0, sensors=SENSOR_MODELS["dropouts"], jobs=1
    )
    failures = c.result("cement", "open-loop").failures
    assert len(failures) == 2 and all(f.reason.startswith("SensorJumpError") for f in failures)
    assert "SensorJumpError" in failure_notes(c, "cement")[0]
