"""The MuJoCo plant's floors hold the thesis's open-loop row, on seeds the fit never saw.

The stored calibration (``rlsdrive/sim/mujoco/calibration.json``) was fitted
on 100 runs a trial from seed 1,000,000 (`rlsdrive sim calibrate --plant
mujoco`); here 40 runs from seed 0, the seeds `compare` uses, measured by the
same `open_loop_errors`, must give the thesis's mean errors within 10 % (fewer
runs than the fit: a test's time; the band is the brief's).
"""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from rlsdrive.sim.mujoco.floors import CALIBRATED_KNOBS, calibrated_knobs, mujoco_floor
from rlsdrive.sim.robot import PlantKind
from rlsdrive.sim.surface_presets import get_uniform_surface
from rlsdrive.studies.floor_calibration import THESIS_OPEN_LOOP, open_loop_errors

ROOT = Path(__file__).parent.parent.parent
DOC = (ROOT / "docs" / "simulation-mujoco.md").read_text(encoding="utf-8")
FLOORS = ("carpet", "cement", "plywood")


@pytest.mark.parametrize("floor", FLOORS)
def test_the_calibrated_floor_gives_the_thesis_open_loop_row(floor: str) -> None:
    position, orientation = open_loop_errors(get_uniform_surface(floor), 40, 0, plant=PlantKind.MUJOCO)
    target_position, target_orientation = THESIS_OPEN_LOOP[floor]
    assert position == pytest.approx(target_position, rel=0.10)
    assert orientation == pytest.approx(target_orientation, rel=0.10)


@pytest.mark.parametrize("floor", FLOORS)
def test_the_floors_use_the_stored_knobs_and_the_doc_gives_them(floor: str) -> None:
    knobs = calibrated_knobs()[floor]
    assert set(knobs) == set(CALIBRATED_KNOBS)
    surface = get_uniform_surface(floor)
    contact = mujoco_floor(surface, surface.rolling_resistance, 0.0855)
    assert contact.torsional == knobs["torsional_friction"]
    a = surface.tyre_asymmetry
    assert contact.rolling_right == pytest.approx(knobs["rolling_friction"] * (1.0 + a))
    assert contact.rolling_left == pytest.approx(knobs["rolling_friction"] * (1.0 - a))
    for value in knobs.values():
        assert f"**{value:.6g}**" in DOC
