import dataclasses
import math
from pathlib import Path

import pytest

from rlsdrive.run.record import RecordFormatError, RunRecord
from rlsdrive.run.simulate import simulate
from rlsdrive.sim.surface_presets import get_surface


@pytest.fixture(scope="module")
def record() -> RunRecord:
    return simulate("rls", get_surface("cement"), 7)[0]


def test_record_round_trips_through_json_lines(record: RunRecord, tmp_path: Path) -> None:
    file = tmp_path / "run.jsonl"
    record.save(file)
    again = RunRecord.load(file)
    assert again == record
    assert again.estimates == record.estimates


def test_record_file_has_a_header_and_one_line_per_event(record: RunRecord, tmp_path: Path) -> None:
    file = tmp_path / "run.jsonl"
    record.save(file)
    lines = file.read_text().splitlines()
    assert lines[0].startswith('{"type":"header","schema":1')
    assert len(lines) == 1 + len(record.waypoints) + len(record.segments) + 1
    assert lines[-1] == '{"type":"end","reason":"completed"}'


def test_broken_record_names_the_line(record: RunRecord, tmp_path: Path) -> None:
    lines = list(record.to_lines())
    lines[3] = lines[3].replace('"after"', '"aftr"')
    with pytest.raises(RecordFormatError, match=r"bad\.jsonl:4: invalid record line"):
        RunRecord.from_lines(lines, source="bad.jsonl")
    with pytest.raises(RecordFormatError, match="first line must be the header"):
        RunRecord.from_lines(lines[1:], source="bad.jsonl")
    with pytest.raises(RecordFormatError, match="schema"):
        RunRecord.from_lines([lines[0].replace('"schema":1', '"schema":9')], source="bad.jsonl")


def test_a_record_holds_no_number_json_cannot_carry(record: RunRecord) -> None:
    """Every float of a record is checked where it is made: a NaN time or metadata is refused (the
    writer would otherwise have nothing but null for it)."""
    waypoint, segment = record.waypoints[1], record.segments[0]
    with pytest.raises(ValueError, match=r"WaypointRecord\.time must be finite"):
        dataclasses.replace(waypoint, time=math.nan)
    with pytest.raises(ValueError, match=r"SegmentRecord\.t_end must be finite"):
        dataclasses.replace(segment, t_end=math.inf)
    with pytest.raises(ValueError, match=r"RunHeader\.metadata\.run\.gain must hold finite numbers"):
        dataclasses.replace(record.header, metadata={"run": {"gain": [1.0, math.nan]}})
    kept = dataclasses.replace(record.header, metadata={"run": {"gain": [1.0, 2.5]}, "note": "ok"})
    again = RunRecord.from_lines(list(dataclasses.replace(record, header=kept).to_lines()))
    assert again.header.metadata == {"run": {"gain": [1.0, 2.5]}, "note": "ok"}
