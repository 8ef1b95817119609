"""The bench commands, end to end on the loopback fakes, as a user types them."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from rlsdrive.bench.compass import calibrate_compass, calibration_toml
from rlsdrive.bench.runs import bench_umbmark
from rlsdrive.bench.session import fake_bench, fake_config
from rlsdrive.calibration import UmbmarkSettings
from rlsdrive.cli import main
from rlsdrive.datatypes import Pose
from rlsdrive.fakes.bench import FakeBench


@pytest.fixture
def leg(tmp_path: Path) -> Path:
    file = tmp_path / "leg.toml"
    file.write_text('name = "leg"\nstart_heading = 0.0\nwaypoints = [[0.0, 0.0], [0.5, 0.0]]\n')
    return file


def test_bench_fake_runs_the_comparison_through_the_drivers(
    tmp_path: Path, leg: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["bench", "--fake", "--surfaces", "cement", "--methods", "open-loop,rls", "--path", str(leg)]
    assert main([*argv, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "through the X80Pro, Marvelmind and compass drivers" in printed
    assert "open-loop" in printed and "rls" in printed
    data = json.loads((out / "results.json").read_text())
    rows = {row["method"]: row for row in data["rows"]}
    assert set(rows) == {"open-loop", "rls"} and all(r["runs"] == 1 for r in rows.values())
    # The fake bench knows the truth: true errors are recorded beside the measured ones.
    assert rows["rls"]["true"]["final_position_error_m"]["mean"] < 0.1
    assert sorted(p.name for p in (out / "records").iterdir()) == [  # each record and its run's log
        "cement-open-loop-000.jsonl",
        "cement-open-loop-000.log",
        "cement-rls-000.jsonl",
        "cement-rls-000.log",
    ]
    log = (out / "records" / "cement-rls-000.log").read_text()
    assert "DEBUG rlsdrive.run.runner: run rls along leg" in log


def test_umbmark_squares_through_the_drivers() -> None:
    with fake_bench("cement", 0, signals=False) as session:
        settings = UmbmarkSettings(side=0.4, runs=1, linear_speed=0.4, angular_speed=math.pi / 2)
        record = bench_umbmark(session, settings)
    assert len(record.runs) == 2 and all(len(r.legs) == 4 for r in record.runs)
    # The simulated X80 under-turns on cement (its effective wheel separation is longer than nominal).
    assert record.result.e_b > 1.0
    assert 1.0 < record.result.leg_scale < 1.08  # its wheels are 3.6 % larger than nominal


def test_bench_check_on_the_fakes_and_with_nothing_there(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["bench", "check", "--fake", "--duration", "0.5"]) == 0
    printed = capsys.readouterr().out
    assert printed.count("ok     ") == 3
    assert "motor-sensor packets/s" in printed and "positions/s" in printed and "headings/s" in printed
    file = tmp_path / "bench.toml"
    file.write_text(
        '[robot]\nhost = "127.0.0.1"\nport = 9\nlink_timeout = 0.3\n'
        f'[positioning]\ndevice = "{tmp_path}/no-hedgehog"\n[compass]\ndevice = "{tmp_path}/no-bridge"\n'
    )
    assert main(["bench", "check", str(file), "--duration", "0.2"]) == 1
    captured = capsys.readouterr()
    assert captured.out.count("MISSING") == 3
    assert "bench check failed: X80Pro 127.0.0.1:9, Marvelmind" in captured.err


def test_bench_needs_fake_or_a_file(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench"]) == 2
    assert "compare --bench FILE" in capsys.readouterr().err


class Operator:
    """Stands in for stdin: each Enter comes after carrying the robot back to the start."""

    def __init__(self, fakes: FakeBench) -> None:
        self.fakes = fakes
        self.prompts = 0

    def readline(self) -> str:
        self.prompts += 1
        self.fakes.place(Pose(0.0, 0.0, 0.0))
        return "\n"


def test_run_and_compare_on_a_bench_file(
    tmp_path: Path, leg: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # A bench file pointed at the fakes: the same path as the lab's, minus the robot.
    with FakeBench("carpet", 1) as fakes:
        operator = Operator(fakes)
        monkeypatch.setattr("sys.stdin", operator)
        config = fake_config(fakes)
        file = tmp_path / "bench.toml"
        file.write_text(
            f'[robot]\nhost = "127.0.0.1"\nport = {config.robot.port}\n'
            f'[positioning]\ndevice = "{config.positioning.device}"\n'
            f'[compass]\ndevice = "{config.compass.device}"\n'
        )
        out = tmp_path / "run"
        argv = ["run", "--bench", str(file), "--method", "feedback", "--path", str(leg), "--out", str(out)]
        assert main(argv) == 0
        assert "feedback on the bench" in capsys.readouterr().out
        assert (out / "record.jsonl").read_text().rstrip().endswith('{"type":"end","reason":"completed"}')
        assert (out / "trajectory.png").stat().st_size > 0
        log = (out / "run.log").read_text()  # everything the library said during the run, -v or not
        assert " DEBUG rlsdrive.run.runner: run feedback along " in log
        argv = ["compare", "--bench", str(file), "--surfaces", "carpet", "--methods", "open-loop"]
        assert main([*argv, "--path", str(leg), "--out", str(tmp_path / "cmp")]) == 0
        assert json.loads((tmp_path / "cmp" / "results.json").read_text())["rows"][0]["runs"] == 1
    assert operator.prompts == 2  # asked to put the robot at the start before each run
    assert "Put the robot at the start pose" in capsys.readouterr().out
    assert main(["run", "--bench", str(tmp_path / "absent.toml")]) == 2
    assert "absent.toml: cannot read" in capsys.readouterr().err


def test_compass_calibration_finds_the_hard_iron(capsys: pytest.CaptureFixture[str]) -> None:
    with fake_bench("cement", 0, signals=False, compass_lines="M") as session:
        assert session.fake is not None
        calibration, samples = calibrate_compass(session, turns=1.1, rate=math.radians(120))
        truth = session.fake.hard_iron
    # However many samples a busy machine let through in the turn (about 60 at the fake's 20 Hz):
    # spread over the whole circle, they give the offsets.
    assert samples >= 8
    assert calibration.offset_x == pytest.approx(truth[0], abs=0.01)
    assert calibration.offset_y == pytest.approx(truth[1], abs=0.01)
    assert "offset_x = " in calibration_toml(calibration)


def test_compass_calibrate_refuses_a_bridge_without_raw_samples(tmp_path: Path) -> None:
    with fake_bench("cement", 0, signals=False) as session, pytest.raises(ValueError, match="at least 8"):
        calibrate_compass(session, turns=0.2, rate=math.radians(120))
