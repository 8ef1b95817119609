"""`convert` against records a user could hand it: itself as the output, a flood of waypoint lines, times
MCAP cannot hold, and a long run whose trajectory points must be made once each."""

from __future__ import annotations

import dataclasses
import os
import re
from pathlib import Path

import pytest

import rlsdrive.report.mcap as mcap
from rlsdrive.cli import main
from rlsdrive.report.mcap import McapRangeError, write_mcap
from rlsdrive.run.record import RunRecord
from rlsdrive.run.simulate import simulate
from rlsdrive.sim.surface_presets import get_surface


@pytest.fixture(scope="module")
def record() -> RunRecord:
    return simulate("rls", get_surface("cement"), 7)[0]


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("rlsdrive: error: "), err
    return err


@pytest.mark.parametrize("how", ["same", "symlink", "hard link"])
def test_the_record_itself_as_the_mcap_output_is_refused_and_kept(
    how: str, record: RunRecord, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "r.jsonl"
    record.save(file)
    before = file.read_bytes()
    out = {"same": file, "symlink": tmp_path / "link.mcap", "hard link": tmp_path / "hard.mcap"}[how]
    if how == "symlink":
        out.symlink_to(file)
    elif how == "hard link":
        os.link(file, out)
    err = _refused(["convert", str(file), "--mcap", str(out)], capsys)
    assert f"--mcap {out}: is the record {file} itself" in err
    assert file.read_bytes() == before


def test_a_record_of_150000_repeated_waypoints_is_refused_at_the_second(
    record: RunRecord, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = list(record.to_lines())
    waypoint = next(line for line in lines if '"type":"waypoint","index":1,' in line)
    file = tmp_path / "flood.jsonl"
    file.write_text("\n".join([lines[0], *[waypoint] * 150_000, *lines[1:]]) + "\n")
    err = _refused(["convert", str(file), "--mcap", str(tmp_path / "flood.mcap")], capsys)
    assert "flood.jsonl:3: invalid record line: waypoint 1 is recorded twice (first on line 2)" in err
    assert not (tmp_path / "flood.mcap").exists()


@pytest.mark.parametrize(
    ("started_at", "words"),
    [
        ("0001-01-01T00:00:00+00:00", "started_at '0001-01-01T00:00:00+00:00' is outside"),
        ("0001-01-01T00:00:00", "started_at '0001-01-01T00:00:00' is outside"),
        ("9999-12-31T23:59:59+00:00", "started_at '9999-12-31T23:59:59+00:00' is outside"),
        ("1969-12-31T23:59:59+00:00", "started_at '1969-12-31T23:59:59+00:00' is outside"),
    ],
)
def test_a_start_mcap_cannot_hold_is_refused_before_anything_is_written(
    started_at: str, words: str, record: RunRecord, tmp_path: Path
) -> None:
    header = dataclasses.replace(record.header, started_at=started_at)
    with pytest.raises(McapRangeError, match=re.escape(words)):
        write_mcap(dataclasses.replace(record, header=header), tmp_path / "r.mcap")
    assert not (tmp_path / "r.mcap").exists()


@pytest.mark.parametrize(("time", "shown"), [(1e300, "1e+300"), (-1e12, "-1000000000000.0")])
def test_a_time_mcap_cannot_hold_is_refused_naming_it(
    time: float, shown: str, record: RunRecord, tmp_path: Path
) -> None:
    waypoints = (dataclasses.replace(record.waypoints[0], time=time), *record.waypoints[1:])
    with pytest.raises(McapRangeError, match=re.escape(f"waypoint 0's time, {shown} s after started_at")):
        write_mcap(dataclasses.replace(record, waypoints=waypoints), tmp_path / "r.mcap")
    assert not (tmp_path / "r.mcap").exists()


def test_each_trajectory_point_is_made_once(
    record: RunRecord, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every /scene message holds the trajectory so far; its points are made once each, not once per
    message (n segments made n^2 / 2 points: 52 s for a record of 4,480)."""
    made = [0]
    point3 = mcap.Point3

    def counted(**coordinates: float) -> object:
        made[0] += 1
        return point3(**coordinates)

    monkeypatch.setattr(mcap, "Point3", counted)
    write_mcap(record, tmp_path / "r.mcap")
    poses = len(record.waypoints) + len(record.segments)  # each measured once, and true once
    assert made[0] == len(record.header.path.waypoints) + 2 * poses
