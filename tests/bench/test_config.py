"""The bench file: defaults, the documented example, and errors that name the key."""

from __future__ import annotations

import math
from pathlib import Path as FilePath

import pytest

from rlsdrive.bench.config import BenchConfig, BenchFileError, load_bench_config

EXAMPLE = FilePath(__file__).parents[2] / "docs" / "bench.example.toml"


def test_the_documented_example_gives_the_defaults() -> None:
    config = load_bench_config(EXAMPLE)
    defaults = BenchConfig()
    assert config.robot == defaults.robot
    assert config.positioning == defaults.positioning
    assert config.compass == defaults.compass
    assert config.safety == defaults.safety
    assert config.geometry.wheelbase == defaults.geometry.wheelbase
    assert config.geometry.max_wheel_speed == pytest.approx(defaults.geometry.max_wheel_speed, rel=1e-4)


def test_values_are_read(tmp_path: FilePath) -> None:
    file = tmp_path / "bench.toml"
    file.write_text(
        '[robot]\nhost = "10.0.0.5"\ninvert_left = true\n[compass]\ntransport = "i2c"\n'
        "offset_x = 1\ndeclination_deg = 2.5\n[safety]\nmax_age = 0.2\n[geometry]\nwheel_radius = 0.0855\n"
    )
    config = load_bench_config(file)
    assert (config.robot.host, config.robot.invert_left, config.robot.port) == ("10.0.0.5", True, 10001)
    assert config.compass.transport == "i2c"
    assert config.compass.calibration.offset_x == 1.0
    assert config.compass.calibration.declination == pytest.approx(math.radians(2.5))
    assert config.safety.max_age == 0.2
    assert config.geometry.wheel_radius == 0.0855
    assert config.source == str(file)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[robot]\nhots = 1\n", r"\[robot\] unknown key 'hots' \(known: host, port"),
        ('[robot]\nport = "x"\n', r"\[robot\] port must be int, got str 'x'"),
        ("[lidar]\n", r"unknown table \[lidar\]"),
        ("[safety]\nmax_age = -1.0\n", r"\[safety\] max_age must be > 0 s"),
        ('[compass]\ntransport = "can"\n', r"\[compass\] transport must be 'serial' or 'i2c'"),
        ("[robot\n", "invalid TOML"),
        ("robot = 3\n", r"\[robot\] must be a table"),
        ("[geometry]\nwheelbase = 0.0\n", r"\[geometry\] RobotGeometry.wheelbase"),
    ],
)
def test_bad_files_name_the_table_and_key(tmp_path: FilePath, text: str, message: str) -> None:
    file = tmp_path / "bench.toml"
    file.write_text(text)
    with pytest.raises(BenchFileError, match=message) as caught:
        load_bench_config(file)
    assert str(caught.value).startswith(str(file))


def test_a_missing_file_is_named(tmp_path: FilePath) -> None:
    with pytest.raises(BenchFileError, match=r"absent\.toml: cannot read"):
        load_bench_config(tmp_path / "absent.toml")
