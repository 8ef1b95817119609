"""The documentation states the numbers the code has."""

from pathlib import Path

import pytest

from rlsdrive.sim.surface import Surface
from rlsdrive.sim.surface_presets import load_calibration, surfaces

ROOT = Path(__file__).parent.parent
SIMULATION = (ROOT / "docs" / "simulation.md").read_text()


@pytest.mark.parametrize("surface", ["carpet", "cement", "plywood"])
def test_simulation_doc_gives_the_stored_calibration(surface: str) -> None:
    entry = load_calibration()["surfaces"][surface]
    target, achieved = entry["target"], entry["achieved"]
    row = (
        f"| {surface} | {target['mean_position_error_m']:.3f} | {achieved['mean_position_error_m']:.4f} "
        f"| {target['mean_orientation_error_deg']:.2f} | {achieved['mean_orientation_error_deg']:.3f} |"
    )
    assert row in SIMULATION
    for value in entry["parameters"].values():
        assert f"**{value:.6g}**" in SIMULATION


def test_simulation_doc_lists_every_preset() -> None:
    header = next(line for line in SIMULATION.splitlines() if line.startswith("| parameter |"))
    uniform = [name for name, floor in surfaces().items() if isinstance(floor, Surface)]
    assert [c.strip() for c in header.strip("|").split("|")[1:]] == uniform
    for name in surfaces():
        assert f"`{name}`" in SIMULATION


def test_readme_shows_the_two_commands() -> None:
    readme = (ROOT / "README.md").read_text()
    assert "make demo" in readme and "make test" in readme


def test_the_readme_python_snippet_runs_and_writes_its_record(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    readme = (ROOT / "README.md").read_text()
    snippet = readme.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(snippet, "README.md", "exec"), {"__name__": "readme"})
    from rlsdrive import Method, RunRecord

    record = RunRecord.load(tmp_path / "run.jsonl")
    assert record.header.method == Method.RLS and record.end == "completed"
    assert len(record.waypoints) == len(record.header.path.waypoints)
    assert capsys.readouterr().out.count("\n") == 3  # the snippet's three prints
