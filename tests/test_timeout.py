"""A hung test fails alone: the suite's pytest-timeout settings, shown on a child pytest."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path
from xml.etree import ElementTree

import pytest

PROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"

HANGS = textwrap.dedent(
    """
    import subprocess
    import sys
    import threading
    import time

    import pytest


    def test_sleeps():
        time.sleep(600)


    def test_waits_for_an_event_never_set():
        threading.Event().wait()


    def test_waits_for_a_child_that_never_ends():
        subprocess.run([sys.executable, "-c", "import time; time.sleep(600)"], check=True)


    @pytest.mark.timeout(0)  # no limit: this one cannot fail by being slow
    def test_runs_after_them():
        assert sum(range(4)) == 6
    """
)


def test_the_suite_runs_under_a_per_test_timeout(request: pytest.FixtureRequest) -> None:
    assert float(request.config.getini("timeout")) >= 60.0
    assert request.config.getini("timeout_method") == "signal"


def test_a_hung_test_fails_alone_and_the_run_goes_on(tmp_path: Path) -> None:
    (tmp_path / "test_hangs.py").write_text(HANGS)
    report = tmp_path / "report.xml"
    # The project's settings (its timeout method among them), with a limit of 2 s instead of 300.
    options = ["-c", str(PROJECT), "--rootdir", str(tmp_path), "-p", "no:cacheprovider", "-o", "timeout=2"]
    done = subprocess.run(
        [sys.executable, "-m", "pytest", *options, f"--junitxml={report}", "test_hangs.py"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 1, done.stdout[-2000:]
    cases = ElementTree.parse(report).getroot().iter("testcase")
    outcomes = {
        case.get("name"): [(part.tag, part.get("message", "")[:30]) for part in case] for case in cases
    }
    timed_out = [("failure", "Failed: Timeout (>2.0s) from p")]
    assert outcomes == {
        "test_sleeps": timed_out,
        "test_waits_for_an_event_never_set": timed_out,
        "test_waits_for_a_child_that_never_ends": timed_out,
        "test_runs_after_them": [],
    }
