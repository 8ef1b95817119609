"""Every script in examples/ runs and prints what it promises."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script: Path, tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "mean error" in result.stdout


def test_custom_robot_example_shows_adaptation_pays() -> None:
    script = next(p for p in EXAMPLES if p.name == "custom_robot.py")
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True).stdout
    errors = {line.split()[0]: float(line.split()[3]) for line in out.splitlines()}
    assert errors["rls"] < 0.5 * errors["open-loop"]
