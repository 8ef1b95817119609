"""The floors reproduce the seed's open-loop row (the calibration's promise)."""

import pytest

from rlsdrive.experiments.floor_calibration import (
    CALIBRATION_SEED,
    SEED_OPEN_LOOP,
    open_loop_errors,
)
from rlsdrive.sim.models import get_surface, load_calibration


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_open_loop_errors_over_200_seeds_are_within_10_percent_of_the_seed(surface: str) -> None:
    position, orientation = open_loop_errors(get_surface(surface), 200, first_seed=0)
    target_position, target_orientation = SEED_OPEN_LOOP[surface]
    assert position == pytest.approx(target_position, rel=0.10)
    assert orientation == pytest.approx(target_orientation, rel=0.10)


def test_presets_use_the_stored_calibration() -> None:
    stored = load_calibration()["surfaces"]
    for surface, entry in stored.items():
        for field, value in entry["parameters"].items():
            assert getattr(get_surface(surface), field) == pytest.approx(value)
    assert set(stored) == set(SEED_OPEN_LOOP)


def test_stored_calibration_is_what_its_seeds_give() -> None:
    entry = load_calibration()["surfaces"]["carpet"]
    position, orientation = open_loop_errors(get_surface("carpet"), entry["seeds"], CALIBRATION_SEED)
    assert position == pytest.approx(entry["achieved"]["mean_position_error_m"], rel=1e-9)
    assert orientation == pytest.approx(entry["achieved"]["mean_orientation_error_deg"], rel=1e-9)
