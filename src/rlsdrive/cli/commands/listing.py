"""What only shows: ``rlsdrive methods``, ``paths list``, ``paths show``, ``sim surfaces``."""

from __future__ import annotations

import argparse

from rlsdrive.cli.commands.common import print_lines
from rlsdrive.report.catalogue import methods_lines, paths_lines

__all__ = ["cmd_methods", "cmd_paths_list", "cmd_paths_show", "cmd_sim_surfaces"]


def cmd_methods(_: argparse.Namespace) -> int:
    print_lines(methods_lines())
    return 0


def cmd_paths_list(_: argparse.Namespace) -> int:
    print_lines(paths_lines())
    return 0


def cmd_paths_show(args: argparse.Namespace) -> int:
    from rlsdrive.report.console import path_lines
    from rlsdrive.settings import ExperimentConfig

    print_lines(path_lines(args.path, ExperimentConfig()))
    return 0


def cmd_sim_surfaces(_: argparse.Namespace) -> int:
    from rlsdrive.report.console import surfaces_lines
    from rlsdrive.sim.surface_presets import surfaces

    print_lines(surfaces_lines(surfaces()))
    return 0
