import json
import subprocess
import sys
from pathlib import Path

import pytest

from rlsdrive.cli import main
from rlsdrive.run.record import RunRecord


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["compare", "--surfaces", "carpet,mud"], "unknown surface 'mud'"),
        (["compare", "--methods", "rls,teleport"], "unknown method 'teleport'"),
        (["compare", "--runs", "0"], "--runs: must be at least 1"),
        (["compare", "--runs", "many"], "expected a whole number"),
        (["run", "--method", "fly"], "unknown method 'fly'"),
        (["paths", "show", "nowhere"], "unknown path 'nowhere'"),
        (["frobnicate"], "invalid choice"),
        (["compare", "--localization", "raw,kalman"], "must be one of raw, rest-average, ekf, got 'kalman'"),
        (["compare", "--localization", "raw,raw"], "each localization once"),
        (["run", "--localization", "raw,ekf"], "--localization: run takes one, got 2"),
        (["compare", "--arrival-tolerance", "-0.01"], "--arrival-tolerance"),
        (["compare", "--min-move-duration", "60"], "--min-move-duration"),
        (["compare", "--max-corrections", "11"], "--max-corrections: must be in [0, 10], got 11"),
    ],
)
def test_bad_input_gives_one_line_and_status_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("rlsdrive: error: ") and message in err


def test_malformed_path_file_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "p.csv"
    file.write_text("0,0\n0,0\n")
    assert main(["paths", "show", str(file)]) == 2
    err = capsys.readouterr().err
    assert "p.csv:2:" in err and "repeats" in err and err.count("\n") == 1


def test_the_installed_command_reports_bad_input_without_a_traceback() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "rlsdrive.cli", "compare", "--surfaces", "mud"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        "rlsdrive: error: argument --surfaces: unknown surface "
        "'mud'; choose from carpet, cement, plywood, ice, gravel, sand, mixed"
    ]


def test_paths_show_thesis(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["paths", "show", "thesis"]) == 0
    out = capsys.readouterr().out
    assert "15 waypoints, 7.000 m" in out
    assert " 14    0.000    3.000            180.0" in out
    assert out.count("rotation") == 14 and out.count("translation") == 14


def test_compare_writes_everything(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, extra = tmp_path / "cmp", tmp_path / "elsewhere" / "r.json"
    argv = [
        "compare",
        "--surfaces",
        "cement",
        "--runs",
        "2",
        "--seed",
        "3",
        "--out",
        str(out),
        "--json",
        str(extra),
        "--jobs",
        "1",
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "cement: mean errors" in text and "cement: convergence" in text
    for name in ("report.md", "results.json", "results.csv", "results.xlsx"):
        assert (out / name).is_file()
    data = json.loads(extra.read_text())
    assert data == json.loads((out / "results.json").read_text())
    assert data["runs"] == 2 and data["seed"] == 3
    # the records, written in a process of their own while the rest was made: all of them, whole,
    # each named by the run it holds
    names = {f"cement_{row['method']}_seed{seed}.jsonl" for row in data["rows"] for seed in (3, 4)}
    assert {file.name for file in (out / "records").iterdir()} == names
    for file in (out / "records").iterdir():
        header = RunRecord.load(file).header
        assert file.name == f"{header.surface}_{header.method}_seed{header.seed}.jsonl"


def test_run_writes_record_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert (
        main(
            [
                "run",
                "--method",
                "rls",
                "--surface",
                "plywood",
                "--seed",
                "4",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "final estimate alpha=" in out
    for name in ("record.jsonl", "trajectory.png", "errors.png", "estimates.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_sim_surfaces_lists_the_presets(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "surfaces"]) == 0
    out = capsys.readouterr().out
    assert "turn_resistance" in out and "plywood" in out


def test_estimator_settings_are_checked(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--lam", "1.5", "--runs", "1"]) == 2
    assert "--lam: must be in [0.5, 1], got 1.5" in capsys.readouterr().err
    assert main(["run", "--speed-measure", "sideways"]) == 2
    assert "--speed-measure: must be one of signed, unsigned, arc, got 'sideways'" in capsys.readouterr().err


def test_settings_reach_the_record(tmp_path: Path) -> None:
    argv = [
        "run",
        "--surface",
        "cement",
        "--lam",
        "0.95",
        "--speed-measure",
        "unsigned",
        "--min-update-duration",
        "0.4",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 0
    from rlsdrive.run.record import RunRecord

    config = RunRecord.load(tmp_path / "record.jsonl").header.config
    assert (
        config.estimator.lam,
        str(config.estimator.speed_measure),
        config.estimator.min_update_duration,
    ) == (0.95, "unsigned", 0.4)


def test_a_diverged_run_is_reported_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Seed 0 on carpet diverges when every segment updates the estimator, as the thesis did.
    argv = [
        "run",
        "--surface",
        "carpet",
        "--seed",
        "0",
        "--min-update-duration",
        "0",
        "--no-guard",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("rlsdrive: the run was abandoned: refusing to drive") and err.count("\n") == 1


def test_a_stalled_tracker_is_reported_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Seed 0 of pursuit on sand stalls in a soft patch (docs/control.md, "On sand").
    argv = ["run", "--method", "pursuit", "--path", "figure-eight", "--surface", "sand", "--seed", "0"]
    assert main([*argv, "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rlsdrive: the run was abandoned: stalled: the robot moved less than")
    assert err.count("\n") == 1 and str(tmp_path / "record.jsonl") in err
    assert (tmp_path / "record.jsonl").read_text().strip()  # the journal keeps what it drove


def test_umbmark_then_ros2_export(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import yaml

    result = tmp_path / "u.json"
    argv = [
        "umbmark",
        "--surface",
        "cement",
        "--runs",
        "1",
        "--side",
        "2",
        "--out",
        str(tmp_path),
        "--json",
        str(result),
    ]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "E_d = " in out and "E_max,syst before" in out and "after correction" in out
    assert (tmp_path / "umbmark.png").stat().st_size > 0
    data = json.loads(result.read_text())
    assert set(data["errors_m"]) == {"cw", "ccw"} and "after" in data
    assert data["settings"]["correction"] == "exact" and "(exact)" in out
    assert data["leg_length_m"] == pytest.approx(2.0 * data["leg_scale"], rel=1e-2)
    assert set(data["first_order"]) == {"e_d", "e_b", "params"}
    yaml_file = tmp_path / "ddc.yaml"
    assert main(["export", "ros2-control", "--umbmark", str(result), "--out", str(yaml_file)]) == 0
    params = yaml.safe_load(yaml_file.read_text())["diff_drive_controller"]["ros__parameters"]
    assert params["wheel_separation_multiplier"] == pytest.approx(data["e_b"])
    assert params["left_wheel_radius_multiplier"] == pytest.approx(data["c_l"])
    assert params["right_wheel_radius_multiplier"] == pytest.approx(data["c_r"])
    assert "residual 0" in capsys.readouterr().err
    # diff_drive_controller refuses to load without its wheels' joint names
    assert params["right_wheel_names"] == ["right_wheel_joint"]
    assert params["left_wheel_names"] == ["left_wheel_joint"]
    assert (params["odom_frame_id"], params["base_frame_id"]) == ("odom", "base_link")
    argv = ["export", "ros2-control", "--umbmark", str(result), "--wheels", "wheel_r, wheel_l"]
    assert main([*argv, "--out", str(yaml_file)]) == 0
    named = yaml.safe_load(yaml_file.read_text())["diff_drive_controller"]["ros__parameters"]
    assert (named["right_wheel_names"], named["left_wheel_names"]) == (["wheel_r"], ["wheel_l"])


def test_umbmark_first_order(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = [
        "umbmark",
        "--runs",
        "1",
        "--side",
        "2",
        "--correction",
        "first-order",
        "--json",
        str(tmp_path / "u.json"),
    ]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    data = json.loads((tmp_path / "u.json").read_text())
    assert "(first-order)" in capsys.readouterr().out
    assert (data["e_d"], data["e_b"]) == (data["first_order"]["e_d"], data["first_order"]["e_b"])
    assert data["leg_scale"] == 1.0
    assert main(["umbmark", "--correction", "second-order"]) == 2
    assert "invalid choice: 'second-order'" in capsys.readouterr().err


def test_ros2_export_from_a_run_record(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import yaml

    assert main(["run", "--method", "rls", "--surface", "carpet", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["export", "ros2-control", "--record", str(tmp_path / "record.jsonl")]) == 0
    captured = capsys.readouterr()
    assert (
        "right_wheel_radius_multiplier"
        in yaml.safe_load(captured.out)["diff_drive_controller"]["ros__parameters"]
    )
    assert captured.err.startswith("residual ")


def test_ros2_export_needs_an_estimate(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--method", "open-loop", "--surface", "carpet", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["export", "ros2-control", "--record", str(tmp_path / "record.jsonl")]) == 2
    assert "has no RLS estimate" in capsys.readouterr().err
    assert main(["export", "ros2-control", "--umbmark", str(tmp_path / "absent.json")]) == 2


def test_runs_with_white_sensors_say_so_in_their_records(tmp_path: Path) -> None:
    from rlsdrive.run.record import RunRecord

    argv = ["compare", "--methods", "feedback", "--surfaces", "cement", "--runs", "2", "--sensors", "white"]
    assert main([*argv, "--out", str(tmp_path / "c")]) == 0
    record = RunRecord.load(next((tmp_path / "c" / "records").glob("*.jsonl")))
    assert record.header.metadata["sensors"]["position_noise"] == 0.02
    assert record.header.metadata["sensors"]["position_bias"] == 0.0
    assert main(["run", "--sensors", "white", "--out", str(tmp_path / "r")]) == 0
    assert RunRecord.load(tmp_path / "r" / "record.jsonl").header.metadata["sensors"]["heading_bias"] == 0.0


def test_the_reference_plant_gives_the_compiled_plants_results(tmp_path: Path) -> None:
    """`--plant reference` integrates with the Python plant: the same tables (results.json) as the
    compiled default, a UMBmark calibration included."""
    argv = ["compare", "--methods", "umbmark,rls", "--surfaces", "cement", "--runs", "2", "--no-records"]
    assert main([*argv, "--out", str(tmp_path / "compiled")]) == 0
    assert main([*argv, "--plant", "reference", "--out", str(tmp_path / "reference")]) == 0
    results = [
        json.loads((tmp_path / kind / "results.json").read_text()) for kind in ("compiled", "reference")
    ]
    for result in results:
        result.pop("header", None)
    assert results[0] == results[1]


def test_compare_over_several_localizations_reports_each_methods_best(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["compare", "--runs", "2", "--surfaces", "cement", "--methods", "feedback,ekf-joint"]
    argv += ["--localization", "raw,ekf", "--heading-hold", "--no-records", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    table = (tmp_path / "localization.md").read_text()
    assert "cement: localization" in out and "cement: localization" in table
    assert "(own filter)" in table  # ekf-joint localizes with its filter whatever the option
    assert "smooth error alone averages 0.0125 m" in table
    rows = json.loads((tmp_path / "results.json").read_text())["rows"]
    assert [r["method"] for r in rows] == ["feedback", "ekf-joint"]  # the files are the first localization's


def test_a_composition_no_preset_names_runs_from_its_parts(tmp_path: Path) -> None:
    argv = ["run", "--controller", "pursuit", "--estimator", "rls-increments", "--start", "umbmark-scaled"]
    assert main([*argv, "--surface", "cement", "--out", str(tmp_path / "parts")]) == 0
    record = RunRecord.load(tmp_path / "parts" / "record.jsonl")
    assert str(record.header.method) == "pursuit+rls-increments+umbmark-scaled"
    assert all(s.track for s in record.segments) and record.estimates  # it tracked, and it estimated
    header = json.loads((tmp_path / "parts" / "record.jsonl").read_text().splitlines()[0])
    assert header["composition"] == {
        "controller": "pursuit",
        "estimator": "rls-increments",
        "start": "umbmark-scaled",
        "localizer": "run",
    }
    # the same composition by its name: the same run, line for line but the start time
    named = ["run", "--method", "pursuit+rls-increments+umbmark-scaled", "--surface", "cement"]
    assert main([*named, "--out", str(tmp_path / "named")]) == 0
    lines = [(tmp_path / d / "record.jsonl").read_text().splitlines() for d in ("parts", "named")]
    assert [json.loads(line) for line in lines[0][1:]] == [json.loads(line) for line in lines[1][1:]]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--controller", "open-loop", "--estimator", "rls"], "controller open-loop plays a series planned"),
        (["--method", "rls", "--controller", "pursuit"], "--method or --controller: give the method one way"),
        (["--estimator", "kalman"], "argument --estimator: invalid choice: 'kalman'"),
    ],
)
def test_parts_that_do_not_compose_are_refused_in_one_line(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
