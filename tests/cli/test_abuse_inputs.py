"""Input files too big to keep in the corpus, made here: each refused in one line (exit 2) naming the field.

Integers of 5000 digits (past the 4300 Python reads), TOML nested deeper than
tomllib's recursion, a CSV field past the csv module's 131,072 characters, a
path file whose name holds a newline. The small ones (400 digits, a NUL in a
host, a newline in a path's name) are in `tests/cli/malformed/`.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rlsdrive.cli import main
from rlsdrive.paths import PathFileError, parse_path

LONG = "1" * 5000
DEEP = 5000

PATH_FILES = {
    "long-integer.toml": (
        f"waypoints = [[0, 0], [{LONG}, 0]]\n",
        "line 1, key waypoints: an integer of 5000 digits",
    ),
    "long-heading.toml": (
        f"waypoints = [[0, 0], [1, 0]]\nstart_heading_deg = {LONG}\n",
        "line 2, key start_heading_deg: an integer of 5000 digits",
    ),
    "deep.toml": ("waypoints = " + "[" * DEEP + "]" * DEEP + "\n", "invalid TOML: nested too deeply"),
    "deep-table.toml": (
        "waypoints = [[0, 0], [1, 0]]\nx = " + "{a = " * DEEP + "1" + "}" * DEEP + "\n",
        "invalid TOML: nested too deeply",
    ),
    "wide-field.csv": (
        '0,0\n"' + "1" * 140_000 + '",0\n',
        ":2: not a CSV line: field larger than field limit (131072)",
    ),
}


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and err.startswith("rlsdrive: error: "), err
    return err


@pytest.mark.parametrize("name", sorted(PATH_FILES))
def test_a_path_file_past_the_parsers_limits_is_refused_naming_where(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, words = PATH_FILES[name]
    file = tmp_path / name
    file.write_text(text)
    assert words in _refused(["paths", "show", str(file)], capsys)
    # The dashboard's upload reads the same bytes through the same function: its documented error.
    with pytest.raises(PathFileError, match=words.replace("(", r"\(").replace(")", r"\)")):
        parse_path(text.encode(), name)


def test_a_path_file_whose_name_holds_a_newline_is_refused_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "square\nfake.csv"
    file.write_text("0,0\n1,0\n")
    err = _refused(["paths", "show", str(file)], capsys)
    assert r"square\nfake.csv': a path file's name must be printable text" in err


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (
            f"[robot]\nport = {LONG}\n",
            "invalid TOML: line 2, key port: an integer of 5000 digits (at most 4300)",
        ),
        ("[robot]\nhost = " + "[" * DEEP + "]" * DEEP + "\n", "invalid TOML: nested too deeply"),
        ("[robot]\nhost = " + "{a = " * DEEP + "1" + "}" * DEEP + "\n", "invalid TOML: nested too deeply"),
    ],
)
def test_a_bench_file_past_the_parsers_limits_is_refused_naming_where(
    text: str, words: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "bench.toml"
    file.write_text(text)
    assert words in _refused(["bench", "check", str(file)], capsys)


def test_a_umbmark_result_with_a_5000_digit_parameter_is_refused_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = tmp_path / "umbmark.json"
    file.write_text(f'{{"params": {{"alpha": 1, "beta": {LONG}, "gamma": 1, "psi": 1}}}}')
    err = _refused(["export", "ros2-control", "--umbmark", str(file)], capsys)
    assert "KinematicParams.beta must be a number, got an integer of 5000 digits" in err


def test_a_record_with_a_5000_digit_number_is_refused_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lines = (Path(__file__).parent / "malformed" / "record-seed-negative.jsonl").read_text().splitlines()
    header = json.loads(lines[0]) | {"seed": 0}
    waypoint = lines[1].replace('"time":0.0', f'"time":{LONG}')
    assert waypoint != lines[1]
    file = tmp_path / "r.jsonl"
    file.write_text("\n".join([json.dumps(header), waypoint, *lines[2:]]) + "\n")
    err = _refused(["convert", str(file), "--mcap", str(tmp_path / "r.mcap")], capsys)
    assert (
        "r.jsonl:2: invalid record line: WaypointRecord.time must be a number in s, got an integer of 5000"
        in err
    )
    assert not (tmp_path / "r.mcap").exists()
