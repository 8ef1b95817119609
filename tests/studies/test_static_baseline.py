"""The fair static baseline: UMBmark with its measured scale, calibrated here and driven there."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml

from rlsdrive.calibration.formulas import _true_params
from rlsdrive.cli import main
from rlsdrive.datatypes import X80PRO, Pose
from rlsdrive.run.build import start_params
from rlsdrive.run.methods import Method, Start
from rlsdrive.studies.comparison import compare
from rlsdrive.studies.umbmark import UmbmarkSettings, check_transfer, drive_squares
from tests.kinematic_robot import KinematicRobot


def test_the_squares_give_both_radii_and_the_turns_to_1e_6_on_an_exact_robot() -> None:
    # A robot with known radii (3 % larger on average, 0.4 % apart) and a 5 % turn deficit,
    # moving on exact arcs without noise: what the squares can observe, they recover.
    truth = _true_params(1.004, 1.05, 1.03)
    robot = KinematicRobot(params=truth)

    def reset(direction: str, index: int) -> None:
        robot.pose = Pose(0.0, 0.0, 0.0)

    record = drive_squares(robot, robot, reset, geometry=X80PRO, settings=UmbmarkSettings(runs=1))
    assert record.result.leg_scale == pytest.approx(1.03, abs=1e-6)
    assert record.scaled_params.as_tuple() == pytest.approx(truth.as_tuple(), abs=1e-6)
    # Borenstein and Feng's correction keeps the mean diameter: off by the scale on alpha and beta.
    assert record.result.params.alpha == pytest.approx(truth.alpha / 1.03, abs=1e-6)
    assert record.result.params.gamma == pytest.approx(truth.gamma, abs=1e-6)


def test_each_start_takes_its_own_correction_and_one_floor_can_calibrate_all() -> None:
    methods = [Method.UMBMARK, Method.UMBMARK_SCALED, Method.RLS_UMBMARK, Method.FEEDBACK]
    c = compare(["cement", "plywood"], methods, runs=1, seed=0, umbmark_floor="carpet", jobs=1)
    assert set(c.umbmark) == {"carpet"} and c.umbmark_floor == "carpet"
    carpet = c.umbmark["carpet"]
    assert carpet.scaled_params != carpet.result.params
    for floor in ("cement", "plywood"):
        start = {m: c.result(floor, m).records[0].header.initial_params for m in methods}
        assert start[Method.UMBMARK] == carpet.result.params
        assert start[Method.UMBMARK_SCALED] == start[Method.RLS_UMBMARK] == carpet.scaled_params
        assert start[Method.FEEDBACK].as_tuple() == (1.0, 1.0, 1.0, 1.0)
    assert c.to_json_dict()["umbmark_floor"] == "carpet"
    with pytest.raises(ValueError, match="needs a UMBmark calibration"):
        start_params(Start.UMBMARK_SCALED, None)


def test_the_transfer_check_tells_a_correction_that_holds_from_one_that_does_not() -> None:
    path_speeds = (0.5, math.pi)
    assert check_transfer("carpet", 0, *path_speeds).transfers
    plywood = check_transfer("plywood", 0, *path_speeds)
    assert not plywood.transfers and plywood.ratio > 1.5 and plywood.speed_dependent
    # Negative control: checked at its own speeds, any correction holds, exactly.
    same = check_transfer("plywood", 0, 0.2, math.pi / 4)
    assert same.ratio == pytest.approx(1.0) and same.transfers


def test_the_scaled_correction_goes_to_ros2_with_its_scale(tmp_path: Path) -> None:
    result = tmp_path / "u.json"
    assert main(["umbmark", "--surface", "cement", "--runs", "1", "--side", "1", "--json", str(result),
                 "--out", str(tmp_path / "out")]) == 0  # fmt: skip
    for flag, key in (([], "params"), (["--with-scale"], "scaled_params")):
        out = tmp_path / f"ddc{len(flag)}.yaml"
        assert main(["export", "ros2-control", "--umbmark", str(result), *flag, "--out", str(out)]) == 0
        multipliers = yaml.safe_load(out.read_text())["diff_drive_controller"]["ros__parameters"]
        wanted = json.loads(result.read_text())[key]
        assert multipliers["right_wheel_radius_multiplier"] == pytest.approx(wanted["alpha"], abs=1e-9)
        assert multipliers["left_wheel_radius_multiplier"] == pytest.approx(wanted["beta"], abs=1e-9)
