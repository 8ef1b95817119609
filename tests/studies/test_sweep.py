"""Sweeps: the grid checked before any run, one row per run equal to the run itself, resumable."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from rlsdrive.analysis.metrics import evaluate
from rlsdrive.cli import main
from rlsdrive.report.sweep import heatmap, write_table
from rlsdrive.run.simulate import sensor_noise, simulate
from rlsdrive.settings import ExperimentConfig
from rlsdrive.sim.sensor_models import SENSORS
from rlsdrive.studies.sweep import Knob, Sweep, SweepError, parse_grid


def _sweep(out: Path, **grid: str) -> Sweep:
    return Sweep(parse_grid([f"{k.replace('_', '-')}={v}" for k, v in grid.items()]), out, runs=2, seed=3)


@pytest.mark.parametrize(
    ("items", "message"),
    [
        (["speed=1,2"], "unknown knob 'speed'"),
        (["lam"], "give the knob and its values"),
        (["lam=0.9", "lam=0.95"], "knob lam given twice"),
        (["lam=0.9,0.9"], "a value is repeated"),
        (["lam=0.9,0.90"], "a value is repeated"),
        ([], "at least one"),
    ],
)
def test_a_bad_grid_is_refused_by_name(items: list[str], message: str) -> None:
    with pytest.raises(SweepError, match=message):
        parse_grid(items)


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("lam=0.99,2.0", "lam=2.0: EstimatorSettings.lam"),
        ("floor=carpet,mud", "floor=mud: unknown surface 'mud'"),
        ("method=rls,umbmark", "needs a UMBmark calibration"),
        ("noise-scale=1,0", "noise-scale must be"),
        ("localization=raw,gps", "localization=gps"),
    ],
)
def test_a_value_its_knob_refuses_stops_the_sweep_before_any_run(
    item: str, message: str, tmp_path: Path
) -> None:
    with pytest.raises(SweepError, match=message):
        Sweep(parse_grid([item]), tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_every_row_is_the_run_it_names(tmp_path: Path) -> None:
    """The table's metrics equal those of the same run done by hand (the oracle: `simulate`)."""
    sweep = _sweep(tmp_path, lam="0.95,1.0", floor="cement")
    for index in sweep.prepare():
        sweep.run_cell(index, jobs=1, progress=None)
    rows = list(sweep.table())
    assert [(r["lam"], r["seed"]) for r in rows] == [(0.95, 3), (0.95, 4), (1.0, 3), (1.0, 4)]
    config = sensor_noise(ExperimentConfig.of(lam=1.0), SENSORS)
    record, _ = simulate("rls", "cement", 4, config=config)
    truth = evaluate(record).true
    assert truth is not None
    assert rows[3]["true_mean_position_error_m"] == pytest.approx(truth.mean_position_error_m, rel=1e-12)
    assert rows[3]["measured_motor_energy_j"] == pytest.approx(
        evaluate(record).measured.motor_energy_j, rel=1e-12
    )
    assert (
        rows[0]["true_mean_position_error_m"] != rows[2]["true_mean_position_error_m"]
    )  # lam changed the run


def test_a_killed_sweep_resumes_where_it_stopped_and_ends_the_same(tmp_path: Path) -> None:
    whole = _sweep(tmp_path / "whole", noise_scale="0.5,1,2")
    for index in whole.prepare():
        whole.run_cell(index, jobs=1, progress=None)
    broken = _sweep(tmp_path / "broken", noise_scale="0.5,1,2")
    pending = broken.prepare()
    broken.run_cell(pending[0], jobs=1, progress=None)
    (broken.out / "cells" / "00001.csv.part").write_text("half a cell")  # the cell in flight when killed
    again = _sweep(tmp_path / "broken", noise_scale="0.5,1,2")
    assert again.prepare() == [1, 2]
    for index in again.prepare():
        again.run_cell(index, jobs=1, progress=None)
    for index in range(3):
        assert again.cell_file(index).read_text() == whole.cell_file(index).read_text()


def test_another_grid_in_the_same_folder_is_refused(tmp_path: Path) -> None:
    _sweep(tmp_path, lam="0.95").prepare()
    with pytest.raises(SweepError, match="holds another sweep"):
        _sweep(tmp_path, lam="0.99").prepare()


def test_the_tidy_table_and_a_heat_map_are_written(tmp_path: Path) -> None:
    pyarrow = pytest.importorskip("pyarrow.parquet")
    sweep = _sweep(tmp_path, lam="0.95,1.0", method="rls,pursuit-rls")
    for index in sweep.prepare():
        sweep.run_cell(index, jobs=1, progress=None)
    files = write_table(sweep)
    assert [f.name for f in files] == ["sweep.csv", "sweep.parquet"]
    with files[0].open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 8
    table = pyarrow.read_table(files[1]).to_pylist()
    assert [r["seed"] for r in table] == [int(r["seed"]) for r in rows]
    assert table[0]["true_mean_position_error_m"] == pytest.approx(
        float(rows[0]["true_mean_position_error_m"])
    )
    assert (
        table[0]["true_cross_track_rms_m"] is None and table[1 * 2 + 0]["true_cross_track_rms_m"] is not None
    )
    image = heatmap(sweep, "true_mean_position_error_m", (Knob.LAM, Knob.METHOD), tmp_path / "map.png")
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_command_refuses_bad_input_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for arguments, message in (
        (["--grid", "lam=3"], "EstimatorSettings.lam must be in"),
        (["--grid", "lam=0.9", "--heatmap", "lam,delta"], "delta is not a knob of the grid"),
        (["--grid", "speed=1"], "unknown knob 'speed'"),
    ):
        assert main(["sweep", *arguments, "--out", str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
        assert not (tmp_path / "x").exists()
