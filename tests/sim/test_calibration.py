"""The floors reproduce the seed's open-loop row (the calibration's promise)."""

import json
from pathlib import Path

import pytest

from rlsdrive.sim.surface_presets import get_surface, load_calibration
from rlsdrive.studies.floor_calibration import (
    CALIBRATION_SEED,
    THESIS_OPEN_LOOP,
    open_loop_errors,
)


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_open_loop_errors_over_200_seeds_are_within_10_percent_of_the_seed(surface: str) -> None:
    position, orientation = open_loop_errors(get_surface(surface), 200, first_seed=0)
    target_position, target_orientation = THESIS_OPEN_LOOP[surface]
    assert position == pytest.approx(target_position, rel=0.10)
    assert orientation == pytest.approx(target_orientation, rel=0.10)


def test_presets_use_the_stored_calibration() -> None:
    stored = load_calibration()["surfaces"]
    for surface, entry in stored.items():
        for field, value in entry["parameters"].items():
            assert getattr(get_surface(surface), field) == pytest.approx(value)
    assert set(stored) == set(THESIS_OPEN_LOOP)


def test_stored_calibration_is_what_its_seeds_give() -> None:
    entry = load_calibration()["surfaces"]["carpet"]
    position, orientation = open_loop_errors(get_surface("carpet"), entry["seeds"], CALIBRATION_SEED)
    assert position == pytest.approx(entry["achieved"]["mean_position_error_m"], rel=1e-9)
    assert orientation == pytest.approx(entry["achieved"]["mean_orientation_error_deg"], rel=1e-9)


def test_calibration_fits_and_reports_what_its_rounded_knobs_give() -> None:
    from dataclasses import replace

    from rlsdrive.studies.floor_calibration import calibrate_floor

    result = calibrate_floor("carpet", seeds=4, jobs=1)
    assert set(result.parameters) == {"turn_resistance", "compression_stiffness"}
    assert 0.01 <= result.parameters["turn_resistance"] <= 2.0
    again = open_loop_errors(replace(get_surface("carpet"), **result.parameters), 4, CALIBRATION_SEED, jobs=1)
    assert (result.achieved_position_m, result.achieved_orientation_deg) == again
    assert abs(result.position_deviation) < 0.02
    assert abs(result.orientation_deviation) < 0.02


def test_calibrate_command_prints_target_and_achieved(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from rlsdrive.cli import main

    stored = load_calibration()
    target = tmp_path / "calibration.json"
    args = ["sim", "calibrate", "--surfaces", "cement", "--seeds", "3", "--jobs", "1", "--out", str(target)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "cement" in out and "0.221" in out and "4.81" in out
    written = json.loads(target.read_text())
    assert set(written["surfaces"]) == {"cement"}
    assert written["surfaces"]["cement"]["seeds"] == 3
    assert load_calibration() == stored  # the package's own file is written only with --into-package
    assert main(["sim", "calibrate", "--surfaces", "ice"]) == 2
