"""The docstrings' Examples run, and every name users meet first has one (issue 28).

Every ``>>>`` example in the package's docstrings is run (doctest); the names
``rlsdrive`` exports, the ports a user implements and the simulated robot each
carry at least one.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import rlsdrive
from rlsdrive import ports
from rlsdrive.sim import SimulatedRobot

MODULES = [
    m.name
    for m in pkgutil.walk_packages(rlsdrive.__path__, "rlsdrive.")
    if not m.name.endswith("__main__") and m.name != "rlsdrive.settings.table"
]

FIRST_MET = [
    *(
        getattr(rlsdrive, name) for name in rlsdrive.__all__ if name != "X80PRO"
    ),  # a constant: RobotGeometry's
    ports.DriveBase,
    ports.PoseSensor,
    ports.Clock,
    ports.Estimator,
    SimulatedRobot,
]


def _examples(obj: object) -> list[doctest.Example]:
    return [e for t in doctest.DocTestFinder(recurse=False).find(obj) for e in t.examples]


@pytest.mark.parametrize("module", MODULES)
def test_every_example_in_a_docstring_runs(module: str) -> None:
    found = doctest.DocTestFinder().find(importlib.import_module(module))
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    for test in found:
        runner.run(test)
    assert runner.failures == 0, f"{module}: {runner.failures} of {runner.tries} examples failed"


@pytest.mark.parametrize("obj", FIRST_MET, ids=lambda o: getattr(o, "__name__", repr(o)))
def test_each_name_a_user_meets_first_has_an_example(obj: object) -> None:
    assert _examples(obj)


def test_a_wrong_example_fails() -> None:
    # the control: an example whose output is wrong is counted as a failure
    def wrong() -> None:
        """>>> 1 + 1
        3
        """

    runner = doctest.DocTestRunner()
    for test in doctest.DocTestFinder().find(wrong, "wrong", globs={}):
        runner.run(test, out=lambda _: None)
    assert (runner.failures, runner.tries) == (1, 1)
