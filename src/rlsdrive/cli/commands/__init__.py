"""The commands of ``rlsdrive``: each takes the parsed arguments, wires the pieces and prints.

Nothing is computed here: the studies compute, `rlsdrive.report` formats and
writes. Bad input raises `UsageError` (one line, exit status 2). One module per
command family; `common` holds what they share.
"""

from __future__ import annotations

from rlsdrive.cli.commands.bench import cmd_bench_check, cmd_compass_calibrate
from rlsdrive.cli.commands.calibration import cmd_export, cmd_sim_calibrate, cmd_umbmark
from rlsdrive.cli.commands.comparison import cmd_bench, cmd_compare
from rlsdrive.cli.commands.dashboard import cmd_dashboard
from rlsdrive.cli.commands.listing import cmd_paper, cmd_paths_show, cmd_sim_surfaces
from rlsdrive.cli.commands.run import cmd_convert, cmd_run
from rlsdrive.cli.commands.sweep import cmd_sweep

__all__ = [
    "cmd_bench",
    "cmd_bench_check",
    "cmd_compare",
    "cmd_compass_calibrate",
    "cmd_convert",
    "cmd_dashboard",
    "cmd_export",
    "cmd_paper",
    "cmd_paths_show",
    "cmd_run",
    "cmd_sim_calibrate",
    "cmd_sim_surfaces",
    "cmd_sweep",
    "cmd_umbmark",
]
