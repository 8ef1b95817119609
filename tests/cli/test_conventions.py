"""The command line's conventions: --version from the one version, -q/-v, the listing commands."""

from __future__ import annotations

import importlib.metadata
import logging
import subprocess
import sys

import pytest

from rlsdrive import __version__
from rlsdrive.cli import main
from rlsdrive.paths import builtin_paths
from rlsdrive.run.methods import PRESETS


def test_the_version_is_the_package_s_own_everywhere() -> None:
    done = subprocess.run([sys.executable, "-m", "rlsdrive", "--version"], capture_output=True, text=True)
    assert done.returncode == 0
    assert (
        done.stdout == f"rlsdrive {__version__}\n" == f"rlsdrive {importlib.metadata.version('rlsdrive')}\n"
    )


@pytest.mark.parametrize(
    ("argv", "level"),
    [
        (["paths", "list"], logging.INFO),
        (["-q", "paths", "list"], logging.WARNING),
        (["methods", "-q"], logging.WARNING),
        (["-v", "paths", "list"], logging.DEBUG),
    ],
)
def test_quiet_and_verbose_set_what_the_library_logs(argv: list[str], level: int) -> None:
    assert main(argv) == 0
    assert logging.getLogger("rlsdrive").level == level


def test_methods_lists_every_preset_with_its_parts(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["methods"]) == 0
    lines = capsys.readouterr().out.splitlines()[1 : 1 + len(PRESETS)]
    rows = {line.split()[0]: line.split()[1:4] for line in lines}
    assert rows == {name: [m.controller.name, m.estimator.name, str(m.start)] for name, m in PRESETS.items()}


def test_paths_list_names_every_built_in_path(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["paths", "list"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines()[1:-1]]
    assert [(r[0], int(r[1]), float(r[2])) for r in rows] == [
        (name, len(p.waypoints), round(p.length, 2)) for name, p in builtin_paths().items()
    ]


def test_every_command_s_help_has_a_description_and_examples(capsys: pytest.CaptureFixture[str]) -> None:
    from rlsdrive.cli.parser import build_parser

    parser = build_parser([])
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    for name, command in commands.items():
        text = command.format_help()
        assert command.description and text.count("\n  rlsdrive ") >= 2, name
        assert "examples:" in text, name


def test_sim_surfaces_gives_each_parameter_its_unit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim", "surfaces"]) == 0
    rows = {line.split()[0]: line.split()[1] for line in capsys.readouterr().out.splitlines()[1:12]}
    # the units Surface's docstring gives; the rest are pure numbers ("1")
    assert (rows["compression_stiffness"], rows["lateral_compliance"], rows["correlation_length"]) == (
        "N/m",
        "s",
        "m",
    )
    assert {u for name, u in rows.items() if name not in ("compression_stiffness", "lateral_compliance",
                                                          "correlation_length")} == {"1"}  # fmt: skip


def test_the_library_log_goes_to_the_stderr_of_the_moment(monkeypatch: pytest.MonkeyPatch) -> None:
    # A handler bound to the stderr of its creation breaks once that one is closed (a test's capture)
    import io
    import logging

    from rlsdrive.cli import _log_to_stderr

    _log_to_stderr(0)
    first = io.StringIO()
    monkeypatch.setattr(sys, "stderr", first)
    logging.getLogger("rlsdrive.test").info("one")
    assert first.getvalue() == "rlsdrive: one\n"
    first.close()
    second = io.StringIO()
    monkeypatch.setattr(sys, "stderr", second)
    logging.getLogger("rlsdrive.test").info("two")
    assert second.getvalue() == "rlsdrive: two\n"
