"""The bench file: defaults, the documented example, and errors that name the key."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from rlsdrive.bench.config import BenchConfig, BenchFileError, load_bench_config

EXAMPLE = Path(__file__).parents[2] / "docs" / "bench.example.toml"


def test_the_documented_example_gives_the_defaults() -> None:
    config = load_bench_config(EXAMPLE)
    defaults = BenchConfig()
    assert config.robot == defaults.robot
    assert config.positioning == defaults.positioning
    assert config.compass == defaults.compass
    assert config.safety == defaults.safety
    assert config.geometry.wheel_separation == defaults.geometry.wheel_separation
    assert config.geometry.max_wheel_speed == pytest.approx(defaults.geometry.max_wheel_speed, rel=1e-4)


def test_values_are_read(tmp_path: Path) -> None:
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
        (
            "[safety]\nmax_age = -1.0\n",
            r"\[safety\] SafetyConfig.max_age must be in \[0.01, 10\], got -1.0 s",
        ),
        ('[compass]\ntransport = "can"\n', r"\[compass\] CompassConfig.transport must be 'serial' or 'i2c'"),
        ("[robot]\nport = 99999\n", r"\[robot\] X80Settings.port must be in \[1, 65535\]"),
        ("[robot]\nlink_timeout = nan\n", r"\[robot\] X80Settings.link_timeout must be in"),
        ("[robot]\ncounts_per_rev = 0\n", r"\[robot\] X80Settings.counts_per_rev must be in \[1, "),
        ("[robot]\nsettle_timeout = -1.0\n", r"X80Settings.settle_timeout must be in \(0, 60\]"),
        ('[robot]\nhost = ""\n', r"X80Settings.host must name"),
        ("[positioning]\nmax_speed = nan\n", r"\[positioning\] PositioningConfig.max_speed must be in"),
        ("[positioning]\nbaudrate = 0\n", r"PositioningConfig.baudrate must be in \[300, "),
        ("[compass]\nheading_sign = nan\n", r"CompassConfig.heading_sign must be 1 or -1"),
        ("[compass]\nheading_sign = 0.5\n", r"CompassConfig.heading_sign must be 1 or -1"),
        ("[compass]\nscale_x = 0.0\n", r"CompassCalibration.scale_x must be in \[0.1, 10\]"),
        ("[compass]\ngain = 9\n", r"CompassConfig.gain must be one of"),
        ("[compass]\ni2c_address = 300\n", r"CompassConfig.i2c_address must be in"),
        ("[safety]\nlink_timeout = inf\n", r"SafetyConfig.link_timeout must be in"),
        ("[robot\n", "invalid TOML"),
        ("robot = 3\n", r"\[robot\] must be a table"),
        ("[geometry]\nwheel_separation = 0.0\n", r"\[geometry\] RobotGeometry.wheel_separation"),
    ],
)
def test_bad_files_name_the_table_and_key(tmp_path: Path, text: str, message: str) -> None:
    file = tmp_path / "bench.toml"
    file.write_text(text)
    with pytest.raises(BenchFileError, match=message) as caught:
        load_bench_config(file)
    assert str(caught.value).startswith(str(file))


def test_files_that_are_no_bench_file_are_refused(tmp_path: Path) -> None:
    binary = tmp_path / "latin1.toml"
    binary.write_bytes(b'[robot]\nhost = "caf\xe9"\n')
    with pytest.raises(BenchFileError, match=r"latin1\.toml: not UTF-8 text"):
        load_bench_config(binary)
    with pytest.raises(BenchFileError, match="not a regular file"):
        load_bench_config(tmp_path)
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    with pytest.raises(BenchFileError, match="not a regular file"):  # and does not hang on it
        load_bench_config(fifo)
    huge = tmp_path / "huge.toml"
    huge.write_text("# " + "x" * 100_000 + "\n")
    with pytest.raises(BenchFileError, match="larger than 65536 bytes"):
        load_bench_config(huge)


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(BenchFileError, match=r"absent\.toml: cannot read"):
        load_bench_config(tmp_path / "absent.toml")
